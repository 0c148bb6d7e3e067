// The rasterizer: a Renderer holding a reusable workspace; forward and backward release the GIL.
#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <optional>

#include "bindings/bind.hpp"
#include "bindings/numpy_views.hpp"
#include "render/rasterizer.hpp"

namespace arapgs::py_bind {

namespace {

using Scene = GaussianScene;

void check_image_shape(const py::array& a, const char* name, py::ssize_t h, py::ssize_t w, py::ssize_t c) {
  const bool ok = c > 0 ? (a.ndim() == 3 && a.shape(0) == h && a.shape(1) == w && a.shape(2) == c)
                        : (a.ndim() == 2 && a.shape(0) == h && a.shape(1) == w);
  if (!ok)
    throw InputError(std::string(name) + ": expected an array of shape (" + std::to_string(h) + ", " +
                     std::to_string(w) + (c > 0 ? ", " + std::to_string(c) : std::string()) + "), got " +
                     shape_string(a));
}

// A renderer for one scene at a time; the scene and subset of the last forward stay referenced so the
// backward pass reads the same memory.
struct PyRenderer {
  RenderWorkspace ws;
  std::shared_ptr<Scene> scene;
  CArray<int64_t> subset;
  SplatSource source;
  PixelRect rect;

  py::dict forward(std::shared_ptr<Scene> s, const Camera& camera, std::array<float, 3> background,
                   std::optional<std::array<int, 4>> rect_xyxy, bool depth, int sh_degree,
                   std::optional<CArray<int64_t>> subset_rows, int threads) {
    RenderOptions o;
    for (int c = 0; c < 3; ++c) o.background[c] = background[c];
    o.use_rect = rect_xyxy.has_value();
    if (o.use_rect) o.rect = {(*rect_xyxy)[0], (*rect_xyxy)[1], (*rect_xyxy)[2], (*rect_xyxy)[3]};
    o.depth = depth;
    o.max_sh_degree = sh_degree;
    o.threads = threads;
    check_render_camera(camera);
    s->check_consistent("scene");
    if (subset_rows) check_shape(*subset_rows, "subset", -1, 0);
    const PixelRect r = render_rect(camera, o);
    const py::ssize_t h = r.height(), w = r.width();
    py::array_t<float> rgb({h, w, py::ssize_t(3)}), alpha({h, w});
    py::object depth_out = py::none();
    RenderTargets out{rgb.mutable_data(), alpha.mutable_data(), nullptr};
    if (depth) {
      py::array_t<float> d({h, w});
      out.depth = d.mutable_data();
      depth_out = d;
    }
    SplatSource src = subset_rows ? splat_source(*s, subset_rows->data(), subset_rows->shape(0)) : splat_source(*s);
    {
      py::gil_scoped_release release;
      render_forward(&src, 1, camera, o, ws, out);
    }
    scene = std::move(s);
    subset = subset_rows ? *subset_rows : CArray<int64_t>();
    source = src;
    rect = r;
    py::dict result;
    result["rgb"] = rgb;
    result["alpha"] = alpha;
    if (depth) result["depth"] = depth_out;
    return result;
  }

  py::dict backward(CArray<float> v_rgb, std::optional<CArray<float>> v_alpha) {
    if (!ws.has_forward) throw InputError("backward: call forward first");
    check_image_shape(v_rgb, "v_rgb", rect.height(), rect.width(), 3);
    if (v_alpha) check_image_shape(*v_alpha, "v_alpha", rect.height(), rect.width(), 0);
    const py::ssize_t n = source.count, m = 3 * source.rest_per_channel();
    py::array_t<float> means({n, py::ssize_t(3)}), log_scales({n, py::ssize_t(3)}), rotations({n, py::ssize_t(4)}),
        opacity({n}), f_dc({n, py::ssize_t(3)}), f_rest({n, m});
    SplatGradients g{means.mutable_data(), log_scales.mutable_data(), rotations.mutable_data(),
                     opacity.mutable_data(), f_dc.mutable_data(), f_rest.mutable_data()};
    const float* va = v_alpha ? v_alpha->data() : nullptr;
    {
      py::gil_scoped_release release;
      render_backward(ws, v_rgb.data(), va, &g, 1);
    }
    py::dict d;
    d["means"] = means;
    d["log_scales"] = log_scales;
    d["rotations"] = rotations;
    d["opacity"] = opacity;
    d["f_dc"] = f_dc;
    d["f_rest"] = f_rest;
    return d;
  }

  py::dict stats() const {
    py::dict d;
    d["gaussians"] = ws.stats.gaussians;
    d["visible"] = ws.stats.visible;
    d["tile_entries"] = ws.stats.tile_entries;
    d["evaluations"] = ws.stats.evaluations;
    d["tile_evaluations"] = ws.stats.tile_evaluations;
    d["backward_evaluations"] = ws.stats.backward_evaluations;
    d["threads"] = ws.threads;
    return d;
  }
};

}  // namespace

void bind_render(py::module_& m) {
  py::class_<PyRenderer>(m, "Renderer",
                         "CPU 3DGS rasterizer with a reusable workspace (see arap_gs.render for the documented API).")
      .def(py::init<>())
      .def("forward", &PyRenderer::forward, py::arg("scene"), py::arg("camera"),
           py::arg("background") = std::array<float, 3>{0, 0, 0}, py::arg("rect") = py::none(),
           py::arg("depth") = false, py::arg("sh_degree") = 3, py::arg("subset") = py::none(), py::arg("threads") = 0,
           "Renders; returns {'rgb': (h,w,3), 'alpha': (h,w)[, 'depth': (h,w)]} float32 over the rect.")
      .def("backward", &PyRenderer::backward, py::arg("v_rgb"), py::arg("v_alpha") = py::none(),
           "Gradients of the last forward: dict of arrays shaped like the scene's attributes "
           "(rows of `subset` when one was given).")
      .def_property_readonly("stats", &PyRenderer::stats, "Counters of the last forward/backward.");
}

}  // namespace arapgs::py_bind
