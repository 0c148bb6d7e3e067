// The refinement's building blocks, one function each: masks, merge, view cycles, the loss and
// its gradients. The loop uses them in C++; they are bound so that each can be checked alone.
#include <pybind11/stl.h>

#include <cstring>

#include "bindings/image_arrays.hpp"
#include "camera/camera.hpp"
#include "core/errors.hpp"
#include "core/gaussian_scene.hpp"
#include "refine/bindings/bind_refine.hpp"
#include "refine/bindings/mask_arrays.hpp"
#include "refine/dataset_update.hpp"
#include "refine/refine_probes.hpp"
#include "refine/supervision_merge.hpp"
#include "refine/view_mask.hpp"

namespace arapgs::py_bind {

namespace {

py::dict gradients_dict(const AttributeGradients& g, py::ssize_t n) {
  auto arr = [n](const std::vector<float>& v) {
    const py::ssize_t w = n ? py::ssize_t(v.size()) / n : 0;
    py::array_t<float> a({n, w});
    if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), sizeof(float) * v.size());
    return a;
  };
  py::dict d;
  d["means"] = arr(g.means);
  d["log_scales"] = arr(g.log_scales);
  d["rotations"] = arr(g.rotations);
  d["opacity"] = arr(g.opacity).attr("reshape")(n);
  d["f_dc"] = arr(g.f_dc);
  d["f_rest"] = arr(g.f_rest);
  return d;
}

void bind_masks(py::module_& m) {
  m.def(
      "footprint_mask",
      [](const GaussianScene& scene, const std::vector<int64_t>& rows, const Camera& camera, float alpha_min,
         int threads) {
        RenderWorkspace ws;
        return array_from_mask(footprint_mask(scene, rows, camera, alpha_min, threads, ws));
      },
      py::arg("scene"), py::arg("rows"), py::arg("camera"), py::arg("alpha_min"), py::arg("threads") = 0,
      "(H, W) bool: where the Gaussians `rows`, rendered alone, reach alpha > alpha_min");
  m.def(
      "dilate_mask",
      [](const py::array& mask, int radius) {
        Mask mk = mask_from_array(mask, "mask");
        dilate_mask(mk, radius);
        return array_from_mask(mk);
      },
      py::arg("mask"), py::arg("radius"), "square dilation by `radius` pixels");
  m.def(
      "mask_rect", [](const py::array& mask, int margin) { return rect_tuple(mask_rect(mask_from_array(mask, "mask"), margin)); },
      py::arg("mask"), py::arg("margin"), "(x0, y0, x1, y1): tile-aligned box of the mask grown by margin; x1 = x0 if empty");
}

void bind_merge(py::module_& m) {
  m.def(
      "merge_supervision",
      [](const py::array& supervision, const py::array& gt, const py::array& mask, const py::array& sr, int sr_x0,
         int sr_y0, const std::array<int, 4>& rect) {
        Image sup = image_from_hwc_array(supervision, "supervision");
        const Image g = image_from_hwc_array(gt, "gt"), s = image_from_hwc_array(sr, "sr");
        const Mask mk = mask_from_array(mask, "mask");
        const PixelRect r = rect_from(rect);
        if (g.width != sup.width || g.height != sup.height || mk.width != sup.width || mk.height != sup.height)
          throw InputError("merge_supervision: supervision, gt and mask must have the same size");
        if (r.x0 < 0 || r.y0 < 0 || r.x1 > sup.width || r.y1 > sup.height || r.x0 < sr_x0 || r.y0 < sr_y0 ||
            r.x1 > sr_x0 + s.width || r.y1 > sr_y0 + s.height)
          throw InputError("merge_supervision: rect must lie inside the image and inside sr");
        merge_supervision(sup, g, mk, s, sr_x0, sr_y0, r);
        return array_from_image(sup);
      },
      py::arg("supervision"), py::arg("gt"), py::arg("mask"), py::arg("sr"), py::arg("sr_x0"), py::arg("sr_y0"),
      py::arg("rect"), "I_merge = M sr + (1 - M) gt over rect, written into a copy of `supervision`");
  m.def(
      "view_cycle",
      [](std::vector<int> views, uint64_t seed, int n, int draws) {
        ViewCycle cycle(std::move(views), seed);
        std::vector<std::vector<int>> out;
        for (int i = 0; i < draws; ++i) out.push_back(cycle.next(n));
        return out;
      },
      py::arg("views"), py::arg("seed"), py::arg("n"), py::arg("draws"), "the first `draws` picks of n views");
  m.def("downscaled_camera", &downscaled_camera, py::arg("camera"), py::arg("s"));
}

void bind_losses(py::module_& m) {
  // The GIL is released around libtorch: with torch's Python package loaded in the process, its
  // autograd engine refuses to run under the GIL.
  m.def(
      "ssim",
      [](const py::array& a, const py::array& b) {
        const Image x = image_from_hwc_array(a, "a"), y = image_from_hwc_array(b, "b");
        py::gil_scoped_release release;
        return ssim_value(x, y);
      },
      py::arg("a"), py::arg("b"));
  m.def(
      "photometric_loss",
      [](const py::array& render, const py::array& target, double lambda_dssim) {
        const Image r = image_from_hwc_array(render, "render"), t = image_from_hwc_array(target, "target");
        Image grad;
        double loss = 0;
        {
          py::gil_scoped_release release;
          loss = photometric_loss_value(r, t, lambda_dssim, &grad);
        }
        return py::make_tuple(loss, array_from_image(grad));
      },
      py::arg("render"), py::arg("target"), py::arg("lambda_dssim") = 0.2, "(loss, d loss / d render)");
  m.def(
      "refinement_loss_gradients",
      [](const GaussianScene& scene, const std::vector<int64_t>& rows, const Camera& camera, const py::array& target,
         std::optional<std::array<int, 4>> rect, double lambda_dssim, const std::array<float, 3>& background) {
        RenderOptions o;
        for (int c = 0; c < 3; ++c) o.background[c] = background[c];
        if (rect) o.use_rect = true, o.rect = rect_from(*rect);
        const Image t = image_from_hwc_array(target, "target");
        AttributeGradients g;
        double loss = 0;
        {
          py::gil_scoped_release release;
          loss = refinement_loss_gradients(scene, rows, camera, o, t, lambda_dssim, &g);
        }
        return py::make_tuple(loss, gradients_dict(g, py::ssize_t(rows.size())));
      },
      py::arg("scene"), py::arg("rows"), py::arg("camera"), py::arg("target"), py::arg("rect") = py::none(),
      py::arg("lambda_dssim") = 0.2, py::arg("background") = std::array<float, 3>{0, 0, 0},
      "(loss, gradients of the rows' attributes) of one refinement step, through the autograd function");
}

}  // namespace

void bind_refine_parts(py::module_& m) {
  bind_masks(m);
  bind_merge(m);
  bind_losses(m);
}

}  // namespace arapgs::py_bind
