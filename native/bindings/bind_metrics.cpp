// Image metrics: PSNR, SSIM (+ gradient) and DAI.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings/bind.hpp"
#include "bindings/image_arrays.hpp"
#include "camera/camera.hpp"
#include "metrics/dai.hpp"
#include "metrics/psnr.hpp"
#include "metrics/ssim.hpp"

namespace arapgs::py_bind {

namespace {

using namespace pybind11::literals;

template <class E>
E parse_option(const std::string& value, const char* name, std::initializer_list<std::pair<const char*, E>> choices) {
  std::string names;
  for (const auto& [k, v] : choices) {
    if (value == k) return v;
    names += (names.empty() ? "'" : ", '") + std::string(k) + "'";
  }
  throw InputError(std::string("dai: ") + name + " must be one of " + names + ", got '" + value + "'");
}

DaiOptions dai_options(const std::vector<int>& gammas, const std::string& normalisation, const std::string& border,
                       const std::string& outside) {
  DaiOptions o;
  o.gammas = gammas;
  o.normalisation = parse_option<DaiNormalisation>(
      normalisation, "normalisation", {{"paper", DaiNormalisation::Paper}, {"reference", DaiNormalisation::Reference}});
  o.border = parse_option<DaiBorder>(border, "border",
                                     {{"clip", DaiBorder::Clip}, {"reflect", DaiBorder::Reflect},
                                      {"wrap", DaiBorder::Wrap}, {"reference", DaiBorder::Reference}});
  o.outside = parse_option<DaiOutside>(outside, "outside", {{"error", DaiOutside::Error}, {"skip", DaiOutside::Skip}});
  return o;
}

std::vector<Eigen::Vector2d> points2d(const py::array& any, const std::string& name) {
  CArray<double> a = CArray<double>::ensure(any);
  if (!a) throw InputError(name + ": expected an (n, 2) array of pixel coordinates");
  check_shape(a, name.c_str(), -1, 2);
  std::vector<Eigen::Vector2d> out(a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out[i] = {a.at(i, 0), a.at(i, 1)};
  return out;
}

py::dict dai_dict(const DaiResult& r, const std::vector<int>& gammas) {
  py::list skipped;
  for (const auto& s : r.skipped)
    skipped.append(py::dict("view"_a = s.view, "handle"_a = s.handle, "reason"_a = s.reason));
  return py::dict("dai"_a = r.dai, "gammas"_a = gammas, "per_gamma"_a = r.per_gamma, "per_view"_a = r.per_view,
                  "handles_used"_a = r.handles_used, "views_used"_a = r.views_used, "skipped"_a = skipped);
}

std::vector<Image> images_from_arrays(const std::vector<py::array>& arrays, const std::string& name) {
  std::vector<Image> images;
  for (size_t v = 0; v < arrays.size(); ++v)
    images.push_back(image_from_array(arrays[v], (name + "[" + std::to_string(v) + "]").c_str()));
  return images;
}

py::dict dai_py(const std::vector<py::array>& originals, const std::vector<py::array>& edited,
                const std::vector<py::array>& handles, const std::vector<py::array>& targets,
                const std::vector<int>& gammas, const std::string& normalisation, const std::string& border,
                const std::string& outside) {
  const size_t n = originals.size();
  if (edited.size() != n || handles.size() != n || targets.size() != n)
    throw InputError("dai: give one original render, edited render, handle list and target list per view (got " +
                     std::to_string(n) + ", " + std::to_string(edited.size()) + ", " + std::to_string(handles.size()) +
                     ", " + std::to_string(targets.size()) + ")");
  const std::vector<Image> a = images_from_arrays(originals, "originals"), b = images_from_arrays(edited, "edited");
  std::vector<DaiView> views(n);
  for (size_t v = 0; v < n; ++v) {
    views[v].original = &a[v];
    views[v].edited = &b[v];
    views[v].handles = points2d(handles[v], "handles[" + std::to_string(v) + "]");
    views[v].targets = points2d(targets[v], "targets[" + std::to_string(v) + "]");
  }
  const DaiOptions o = dai_options(gammas, normalisation, border, outside);
  return dai_dict(dai(views, o), o.gammas);
}

std::vector<Eigen::Vector3d> world_points(const CArray<double>& a, const char* name) {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw InputError(std::string("dai: with cameras, ") + name + " must be an (n, 3) array of world points, got shape " +
                     shape_string(a));
  std::vector<Eigen::Vector3d> out(a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out[i] = {a.at(i, 0), a.at(i, 1), a.at(i, 2)};
  return out;
}

// DAI of world-space handles and targets, projected into every view by the engine.
py::dict dai_world_points_py(const std::vector<py::array>& originals, const std::vector<py::array>& edited,
                             const std::vector<Camera>& cameras, const CArray<double>& handles,
                             const CArray<double>& targets, const std::vector<int>& gammas,
                             const std::string& normalisation, const std::string& border, const std::string& outside) {
  const std::vector<Eigen::Vector3d> handles_world = world_points(handles, "handles");
  const std::vector<Eigen::Vector3d> targets_world = world_points(targets, "targets");
  const std::vector<Image> a = images_from_arrays(originals, "originals"), b = images_from_arrays(edited, "edited");
  const std::vector<DaiView> views = project_dai_views(cameras, a, b, handles_world, targets_world);
  const DaiOptions o = dai_options(gammas, normalisation, border, outside);
  return dai_dict(dai(views, o), o.gammas);
}

// Two same-shaped float32 images, viewed without copying.
struct ImagePair {
  CArray<float> a, b;
  int height, width, channels;
};

ImagePair image_pair(const py::array& any_a, const py::array& any_b) {
  ImagePair p{CArray<float>::ensure(any_a), CArray<float>::ensure(any_b), 0, 0, 0};
  for (const auto* x : {&p.a, &p.b})
    if (!*x || (x->ndim() != 2 && x->ndim() != 3) || x->size() == 0)
      throw InputError("expected image arrays of shape (H, W) or (H, W, C)");
  if (p.a.ndim() != p.b.ndim() || !std::equal(p.a.shape(), p.a.shape() + p.a.ndim(), p.b.shape()))
    throw InputError("images differ in shape: " + shape_string(p.a) + " and " + shape_string(p.b));
  p.height = int(p.a.shape(0));
  p.width = int(p.a.shape(1));
  p.channels = p.a.ndim() == 3 ? int(p.a.shape(2)) : 1;
  return p;
}

}  // namespace

void bind_metrics(py::module_& m) {
  m.def(
      "mean_squared_error",
      [](const py::array& a, const py::array& b) {
        const ImagePair p = image_pair(a, b);
        return mean_squared_error(p.a.data(), p.b.data(), size_t(p.a.size()));
      },
      py::arg("a"), py::arg("b"));
  m.def(
      "psnr",
      [](const py::array& a, const py::array& b) {
        const ImagePair p = image_pair(a, b);
        return psnr_from_mse(mean_squared_error(p.a.data(), p.b.data(), size_t(p.a.size())));
      },
      py::arg("a"), py::arg("b"));
  m.def(
      "ssim",
      [](const py::array& a, const py::array& b) {
        const ImagePair p = image_pair(a, b);
        py::gil_scoped_release release;
        return ssim(p.a.data(), p.b.data(), p.width, p.height, p.channels);
      },
      py::arg("a"), py::arg("b"));
  m.def(
      "ssim_chw",
      [](const py::array& a, const py::array& b, bool backward) -> py::object {
        const ImagePair p = image_pair(a, b);  // (C, H, W): "height" is C, "width" is H, "channels" is W
        if (p.a.ndim() != 3) throw InputError("ssim_chw: expected (C, H, W) arrays");
        const int c = int(p.a.shape(0)), h = int(p.a.shape(1)), w = int(p.a.shape(2));
        SsimEvaluator evaluator(w, h, c);
        if (!backward) return py::float_(evaluator.forward(p.a.data(), p.b.data(), ImageLayout::CHW));
        py::array_t<float> grad({py::ssize_t(c), py::ssize_t(h), py::ssize_t(w)});
        const double value = evaluator.forward_backward(p.a.data(), p.b.data(), grad.mutable_data(), ImageLayout::CHW);
        return py::make_tuple(value, grad);
      },
      py::arg("a"), py::arg("b"), py::arg("backward") = false,
      "SSIM of (C, H, W) arrays through SsimEvaluator with the CHW layout (torch order).");
  m.def(
      "ssim_backward",
      [](const py::array& a, const py::array& b) {
        const ImagePair p = image_pair(a, b);
        py::array_t<float> grad({py::ssize_t(p.height), py::ssize_t(p.width), py::ssize_t(p.channels)});
        float* g = grad.mutable_data();
        double value;
        {
          py::gil_scoped_release release;
          value = ssim_backward(p.a.data(), p.b.data(), p.width, p.height, p.channels, g);
        }
        return py::make_tuple(value, grad);
      },
      py::arg("a"), py::arg("b"));
  m.def("dai", &dai_py, py::arg("originals"), py::arg("edited"), py::arg("handles"), py::arg("targets"),
        py::arg("gammas"), py::arg("normalisation"), py::arg("border"), py::arg("outside"));
  m.def("dai_world_points", &dai_world_points_py, py::arg("originals"), py::arg("edited"), py::arg("cameras"),
        py::arg("handles"), py::arg("targets"), py::arg("gammas"), py::arg("normalisation"), py::arg("border"),
        py::arg("outside"), "DAI of (n, 3) world handles and targets, projected through one camera per view.");
}

}  // namespace arapgs::py_bind
