// Image metrics: PSNR, SSIM (+ gradient) and DAI.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings/bind.hpp"
#include "bindings/image_arrays.hpp"
#include "metrics/dai.hpp"
#include "metrics/psnr.hpp"
#include "metrics/ssim.hpp"

namespace arapgs::py_bind {

namespace {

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
    skipped.append(py::dict(py::arg("view") = s.view, py::arg("handle") = s.handle, py::arg("reason") = s.reason));
  py::dict d;
  d["dai"] = r.dai;
  d["gammas"] = gammas;
  d["per_gamma"] = r.per_gamma;
  d["per_view"] = r.per_view;
  d["handles_used"] = r.handles_used;
  d["views_used"] = r.views_used;
  d["skipped"] = skipped;
  return d;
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
  std::vector<Image> a, b;
  std::vector<DaiView> views(n);
  for (size_t v = 0; v < n; ++v) {
    a.push_back(image_from_array(originals[v], ("originals[" + std::to_string(v) + "]").c_str()));
    b.push_back(image_from_array(edited[v], ("edited[" + std::to_string(v) + "]").c_str()));
    views[v].handles = points2d(handles[v], "handles[" + std::to_string(v) + "]");
    views[v].targets = points2d(targets[v], "targets[" + std::to_string(v) + "]");
  }
  for (size_t v = 0; v < n; ++v) views[v].original = &a[v], views[v].edited = &b[v];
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
}

}  // namespace arapgs::py_bind
