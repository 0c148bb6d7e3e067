// The rasterizer: a Renderer holding a reusable workspace; forward and backward release the GIL.
#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "bindings/bind.hpp"
#include "bindings/numpy_views.hpp"
#include "render/rasterizer.hpp"

namespace arapgs::py_bind {

namespace {

using namespace pybind11::literals;
using Scene = GaussianScene;

void check_image_shape(const py::array& a, const char* name, py::ssize_t h, py::ssize_t w, py::ssize_t c) {
  const bool ok = c > 0 ? (a.ndim() == 3 && a.shape(0) == h && a.shape(1) == w && a.shape(2) == c)
                        : (a.ndim() == 2 && a.shape(0) == h && a.shape(1) == w);
  if (!ok)
    throw InputError(std::string(name) + ": expected an array of shape (" + std::to_string(h) + ", " +
                     std::to_string(w) + (c > 0 ? ", " + std::to_string(c) : std::string()) + "), got " +
                     shape_string(a));
}

// out[key] when `out` (a dict from an earlier call) is given, checked to be a writable C-contiguous float32
// array of `shape`; else a new array. Reusing arrays spares the slow first touch of fresh memory.
py::array_t<float> output_array(const py::object& out, const char* key, std::vector<py::ssize_t> shape) {
  if (out.is_none()) return py::array_t<float>(shape);
  const py::dict d = out.cast<py::dict>();
  if (!d.contains(key)) throw InputError(std::string("out: has no '") + key + "' array");
  const py::object item = d[key];
  py::array a = py::array::ensure(item);
  bool ok = a && a.dtype().is(py::dtype::of<float>()) && (a.flags() & py::array::c_style) && a.writeable() &&
            a.ndim() == py::ssize_t(shape.size());
  for (size_t i = 0; ok && i < shape.size(); ++i) ok = a.shape(i) == shape[i];
  if (!ok) {
    std::string want = "(";
    for (size_t i = 0; i < shape.size(); ++i) want += (i ? ", " : "") + std::to_string(shape[i]);
    throw InputError(std::string("out['") + key + "']: expected a writable C-contiguous float32 array of shape " +
                     want + (shape.size() == 1 ? ",)" : ")"));
  }
  return py::array_t<float>(a);
}

// The stages RenderStats times, each with its wall-clock and its CPU seconds.
struct StageTimes {
  const char* name;
  double RenderStats::*wall;
  double RenderStats::*cpu;
};
constexpr StageTimes kStageTimes[] = {
    {"project", &RenderStats::project_s, &RenderStats::project_cpu_s},
    {"bin", &RenderStats::bin_s, &RenderStats::bin_cpu_s},
    {"blend", &RenderStats::blend_s, &RenderStats::blend_cpu_s},
    {"blend_backward", &RenderStats::blend_backward_s, &RenderStats::blend_backward_cpu_s},
    {"project_backward", &RenderStats::project_backward_s, &RenderStats::project_backward_cpu_s},
};

// {stage: seconds} of one clock (`which`: &StageTimes::wall or &StageTimes::cpu).
py::dict stage_seconds(const RenderStats& stats, double RenderStats::*StageTimes::*which) {
  py::dict d;
  for (const StageTimes& stage : kStageTimes) d[stage.name] = stats.*(stage.*which);
  return d;
}

// The arrays a call writes: each is out[key] when `out` is given (see output_array), else a new array,
// and is returned under its key in `taken`, in the order taken.
struct OutputArrays {
  py::object out;
  py::dict taken;

  explicit OutputArrays(py::object out_arrays) : out(std::move(out_arrays)) {}

  float* take(const char* key, std::vector<py::ssize_t> shape) {
    py::array_t<float> a = output_array(out, key, std::move(shape));
    taken[key] = a;
    return a.mutable_data();
  }
};

// Holds the workspace while a call computes (with the GIL released): a second thread using the same
// Renderer gets an error instead of a corrupted workspace.
struct BusyGuard {
  std::unique_lock<std::mutex> lock;
  explicit BusyGuard(std::mutex& m) : lock(m, std::try_to_lock) {
    if (!lock.owns_lock())
      throw std::runtime_error("Renderer: busy with a render in another thread; use one Renderer per thread");
  }
};

// A renderer for one scene at a time; the scene and subset of the last forward stay referenced so the
// backward pass reads the same memory.
struct PyRenderer {
  std::mutex busy;
  RenderWorkspace ws;
  std::shared_ptr<Scene> scene;
  CArray<int64_t> subset;
  SplatSource source;
  PixelRect rect;

  py::dict forward(std::shared_ptr<Scene> s, const Camera& camera, std::array<float, 3> background,
                   std::optional<std::array<int, 4>> rect_xyxy, bool depth, int sh_degree,
                   std::optional<CArray<int64_t>> subset_rows, int threads, py::object out_arrays) {
    BusyGuard guard(busy);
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
    OutputArrays arrays(out_arrays);
    RenderTargets out{arrays.take("rgb", {h, w, 3}), arrays.take("alpha", {h, w}),
                      depth ? arrays.take("depth", {h, w}) : nullptr};
    SplatSource src = subset_rows ? splat_source(*s, subset_rows->data(), subset_rows->shape(0)) : splat_source(*s);
    {
      py::gil_scoped_release release;
      render_forward(&src, 1, camera, o, ws, out);
    }
    scene = std::move(s);
    subset = subset_rows ? *subset_rows : CArray<int64_t>();
    source = src;
    rect = r;
    return arrays.taken;
  }

  py::dict backward(CArray<float> v_rgb, std::optional<CArray<float>> v_alpha, py::object out_arrays) {
    BusyGuard guard(busy);
    if (!ws.has_forward) throw InputError("backward: call forward first");
    check_image_shape(v_rgb, "v_rgb", rect.height(), rect.width(), 3);
    if (v_alpha) check_image_shape(*v_alpha, "v_alpha", rect.height(), rect.width(), 0);
    const py::ssize_t n = source.count, m = 3 * source.rest_per_channel();
    OutputArrays arrays(out_arrays);
    SplatGradients g{arrays.take("means", {n, 3}),   arrays.take("log_scales", {n, 3}), arrays.take("rotations", {n, 4}),
                     arrays.take("opacity", {n}),    arrays.take("f_dc", {n, 3}),       arrays.take("f_rest", {n, m})};
    const float* va = v_alpha ? v_alpha->data() : nullptr;
    {
      py::gil_scoped_release release;
      render_backward(ws, v_rgb.data(), va, &g, 1);
    }
    return arrays.taken;
  }

  py::dict stats() const {
    const RenderStats& st = ws.stats;
    py::dict d("gaussians"_a = st.gaussians, "visible"_a = st.visible, "tile_entries"_a = st.tile_entries,
               "evaluations"_a = st.evaluations, "tile_evaluations"_a = st.tile_evaluations,
               "backward_evaluations"_a = st.backward_evaluations, "threads"_a = ws.threads);
    d["seconds"] = stage_seconds(st, &StageTimes::wall);
    d["cpu_seconds"] = stage_seconds(st, &StageTimes::cpu);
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
           py::arg("out") = py::none(),
           "Renders; returns {'rgb': (h,w,3), 'alpha': (h,w)[, 'depth': (h,w)]} float32 over the rect "
           "(into the arrays of `out`, a dict from an earlier call, when given).")
      .def("backward", &PyRenderer::backward, py::arg("v_rgb"), py::arg("v_alpha") = py::none(),
           py::arg("out") = py::none(),
           "Gradients of the last forward: dict of arrays shaped like the scene's attributes "
           "(rows of `subset` when one was given).")
      .def_property_readonly("stats", &PyRenderer::stats, "Counters of the last forward/backward.");
}

}  // namespace arapgs::py_bind
