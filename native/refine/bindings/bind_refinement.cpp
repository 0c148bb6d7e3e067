// refine(): the appearance refinement, with settings from a dict and a Python progress callback.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <cmath>

#include "camera/camera.hpp"
#include "core/errors.hpp"
#include "core/gaussian_scene.hpp"
#include "refine/bindings/bind_refine.hpp"
#include "refine/refine.hpp"

namespace arapgs::py_bind {

namespace {

template <class T>
void take(const py::dict& d, const char* key, T& field) {
  if (d.contains(key)) field = d[key].cast<T>();
}

RefineSettings settings_from_dict(const py::dict& d) {
  static const char* known[] = {"iterations", "update_every", "views_per_update", "initial_update", "move_threshold",
                                "mask_alpha", "mask_dilation", "context", "prior_resolution", "lambda_dssim", "lr_position_init",
                                "lr_position_final", "lr_f_dc", "lr_f_rest", "lr_opacity", "lr_scaling",
                                "lr_rotation", "scene_extent", "seed", "background", "eval_every", "threads"};
  for (auto item : d) {
    const std::string key = py::str(item.first);
    if (std::find_if(std::begin(known), std::end(known), [&](const char* k) { return key == k; }) == std::end(known))
      throw InputError("settings: unknown setting '" + key + "'");
  }
  RefineSettings s;
  take(d, "iterations", s.iterations);
  take(d, "update_every", s.update_every);
  take(d, "views_per_update", s.views_per_update);
  take(d, "initial_update", s.initial_update);
  take(d, "move_threshold", s.move_threshold);
  take(d, "mask_alpha", s.mask_alpha);
  take(d, "mask_dilation", s.mask_dilation);
  take(d, "context", s.context);
  if (d.contains("prior_resolution")) {
    const std::string mode = py::str(d["prior_resolution"]);
    if (mode != "full" && mode != "reduced")
      throw InputError("prior_resolution: must be 'full' or 'reduced', got '" + mode + "'");
    s.prior_full_resolution = mode == "full";
  }
  take(d, "lambda_dssim", s.lambda_dssim);
  take(d, "lr_position_init", s.lr_position_init);
  take(d, "lr_position_final", s.lr_position_final);
  take(d, "lr_f_dc", s.lr_f_dc);
  take(d, "lr_f_rest", s.lr_f_rest);
  take(d, "lr_opacity", s.lr_opacity);
  take(d, "lr_scaling", s.lr_scaling);
  take(d, "lr_rotation", s.lr_rotation);
  take(d, "scene_extent", s.scene_extent);
  take(d, "seed", s.seed);
  take(d, "eval_every", s.eval_every);
  take(d, "threads", s.threads);
  if (d.contains("background")) {
    const auto bg = d["background"].cast<std::array<float, 3>>();
    for (int c = 0; c < 3; ++c) s.background[c] = bg[c];
  }
  return s;
}

py::object finite_or_none(double v) { return std::isnan(v) ? py::object(py::none()) : py::object(py::float_(v)); }

py::dict report_to_dict(const RefineReport& r) {
  py::dict d;
  d["prior"] = r.prior;
  d["iterations_planned"] = r.iterations_planned;
  d["iterations_run"] = r.iterations_run;
  d["cancelled"] = r.cancelled;
  d["gaussians"] = r.gaussians;
  d["optimised_gaussians"] = r.optimised_gaussians;
  d["move_threshold"] = r.move_threshold;
  d["scene_extent"] = r.scene_extent;
  d["views"] = r.views;
  d["views_used"] = r.views_used;
  d["mask_dilation"] = r.mask_dilation;
  d["threads"] = r.threads;
  d["updates"] = r.updates;
  d["loss"] = r.loss;
  py::list evals;
  for (const auto& e : r.evaluations) {
    py::dict x;
    x["iteration"] = e.iteration;
    x["psnr_masked"] = finite_or_none(e.psnr_masked);
    x["psnr_unmasked"] = finite_or_none(e.psnr_unmasked);
    evals.append(x);
  }
  d["evaluations"] = evals;
  d["seconds"] = r.seconds;
  return d;
}

py::list views_to_list(const std::vector<RefineView>& views) {
  py::list out;
  for (const auto& v : views) {
    py::dict d;
    d["camera"] = v.camera;
    d["gt"] = array_from_image(v.gt);
    d["supervision"] = array_from_image(v.supervision);
    py::array_t<bool> mask({py::ssize_t(v.mask.height), py::ssize_t(v.mask.width)});
    std::copy(v.mask.data.begin(), v.mask.data.end(), mask.mutable_data());
    d["mask"] = mask;
    d["rect"] = py::make_tuple(v.rect.x0, v.rect.y0, v.rect.x1, v.rect.y1);
    out.append(d);
  }
  return out;
}

// Wraps a Python callable(iteration, iterations, loss, seconds_left) -> bool; pending signals
// (Ctrl-C) are raised from it, which stops the run with the scene unchanged. Without a callable
// the signals are still checked after every iteration.
RefineProgressFn progress_from(const py::object& callback) {
  if (callback.is_none())
    return [](const RefineProgress&) {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      return false;
    };
  return [callback](const RefineProgress& p) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    return py::bool_(callback(p.iteration, p.iterations, p.loss, p.seconds_left)).cast<bool>();
  };
}

}  // namespace

void bind_refinement(py::module_& m) {
  set_refine_threads(0);  // libtorch may have chosen 1 thread on this machine; see refine.hpp
  m.def("set_threads", &set_refine_threads, py::arg("threads") = 0,
        "Sets the threads of libtorch and of refinement renders (0: OMP_NUM_THREADS or the available CPUs).");
  m.def(
      "refine",
      [](GaussianScene& scene, const GaussianScene& original, const std::vector<Camera>& cameras,
         const std::optional<std::vector<py::array>>& images, const ImagePrior& prior, const py::dict& settings,
         const py::object& progress, bool keep_images) {
        std::vector<Image> gt;
        if (images)
          for (size_t i = 0; i < images->size(); ++i)
            gt.push_back(image_from_array((*images)[i], ("images[" + std::to_string(i) + "]").c_str()));
        const RefineSettings s = settings_from_dict(settings);
        const RefineProgressFn fn = progress_from(progress);
        RefineReport report;
        std::vector<RefineView> views;
        {
          py::gil_scoped_release release;
          report = refine_appearance(scene, original, cameras, gt, prior, s, fn, keep_images ? &views : nullptr);
        }
        py::dict d = report_to_dict(report);
        if (keep_images) d["images"] = views_to_list(views);
        return d;
      },
      py::arg("scene"), py::arg("original"), py::arg("cameras"), py::arg("images"), py::arg("prior"),
      py::arg("settings"), py::arg("progress") = py::none(), py::arg("keep_images") = false,
      "Refines the moved Gaussians of `scene` in place; returns the report dict (see arap_gs.refine).");
}

}  // namespace arapgs::py_bind
