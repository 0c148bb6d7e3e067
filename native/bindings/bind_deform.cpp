// Deformation: the Deformer, the ARAP solver on explicit graphs, SH rotation, scene transforms, recipes.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>

#include "bindings/bind.hpp"
#include "bindings/numpy_views.hpp"
#include "bindings/python_callback.hpp"
#include "deform/arap_solver.hpp"
#include "deform/deformer.hpp"
#include "deform/node_graph.hpp"
#include "deform/recipe.hpp"
#include "deform/scene_transform.hpp"
#include "deform/sh_rotation.hpp"
#include "deform/track.hpp"

namespace arapgs::py_bind {

namespace {

using namespace pybind11::literals;

Vec3List to_vec3_list(const CArray<double>& a, const char* name) {
  check_shape(a, name, -1, 3);
  Vec3List out(static_cast<size_t>(a.shape(0)));
  std::memcpy(out.data(), a.data(), out.size() * sizeof(Eigen::Vector3d));
  return out;
}

py::array_t<double> from_vec3_list(const Vec3List& v) {
  py::array_t<double> a({py::ssize_t(v.size()), py::ssize_t(3)});
  std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(Eigen::Vector3d));
  return a;
}

py::array_t<double> from_matrices(const std::vector<Eigen::Matrix3d>& R) {
  py::array_t<double> a({py::ssize_t(R.size()), py::ssize_t(3), py::ssize_t(3)});
  auto out = a.mutable_unchecked<3>();
  for (size_t i = 0; i < R.size(); ++i)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out(i, r, c) = R[i](r, c);
  return a;
}

ProgressCallback wrap_progress(py::object fn) {
  if (fn.is_none()) return {};
  return [fn](const std::string& stage, double fraction) { return python_asks_to_stop(fn, stage, fraction); };
}

py::dict stats_to_dict(const ArapSolveStats& s) {
  return py::dict("initial_energy"_a = s.initial_energy, "energy"_a = s.energy, "iterations"_a = s.iterations,
                  "converged"_a = s.converged, "seconds"_a = s.seconds);
}

RotationFit rotation_fit_from(const std::string& s) {
  if (s == "svd") return RotationFit::Svd;
  if (s == "iterative") return RotationFit::Iterative;
  throw InputError("rotation_fit must be 'svd' or 'iterative', got '" + s + "'");
}

ArapStart start_from(const std::string& s) {
  if (s == "rest") return ArapStart::Rest;
  if (s == "harmonic") return ArapStart::Harmonic;
  if (s == "previous") return ArapStart::Current;
  throw InputError("start must be 'rest', 'harmonic' or 'previous', got '" + s + "'");
}

void bind_arap_solver(py::module_& m) {
  py::class_<ArapSolver>(m, "ArapSolver", "ARAP on an explicit weighted graph (positions in double).")
      .def(py::init([](CArray<double> rest, CArray<int64_t> edges, CArray<double> weights) {
             Vec3List r = to_vec3_list(rest, "rest");
             check_shape(edges, "edges", -1, 2);
             check_shape(weights, "weights", edges.shape(0), 0);
             std::vector<std::array<int, 2>> e(static_cast<size_t>(edges.shape(0)));
             auto ev = edges.unchecked<2>();
             for (size_t i = 0; i < e.size(); ++i) e[i] = {int(ev(i, 0)), int(ev(i, 1))};
             std::vector<double> w(weights.data(), weights.data() + weights.shape(0));
             const int n = static_cast<int>(r.size());
             return std::make_unique<ArapSolver>(std::move(r), graph_from_edges(n, e, w));
           }),
           py::arg("rest"), py::arg("edges"), py::arg("weights"))
      .def_static(
          "knn_graph",
          [](CArray<double> rest, int k, const std::string& weights) {
            Vec3List r = to_vec3_list(rest, "rest");
            if (weights != "uniform" && weights != "gaussian")
              throw InputError("weights must be 'uniform' or 'gaussian', got '" + weights + "'");
            NodeGraph g = build_knn_graph(r, k, weights == "uniform" ? EdgeWeights::Uniform : EdgeWeights::Gaussian);
            return std::make_unique<ArapSolver>(std::move(r), std::move(g));
          },
          py::arg("rest"), py::arg("k") = 32, py::arg("weights") = "gaussian")
      .def_property_readonly("node_count", &ArapSolver::node_count)
      .def_property_readonly("edges", [](const ArapSolver& s) {
        const EdgeList list = undirected_edges(s.graph());
        return py::make_tuple(py::cast(list.edges), py::cast(list.weights));
      }, "(edges as list of (i, j) with i < j, weights)")
      .def("set_fixed", [](ArapSolver& s, std::vector<int> nodes) {
             py::gil_scoped_release release;
             return s.set_fixed(nodes);
           }, py::arg("nodes"), "Fixes these nodes; returns True when it (re)factorised.")
      .def("solve",
           [](ArapSolver& s, CArray<double> targets, int iterations, double tolerance, const std::string& fit,
              const std::string& start) {
             Vec3List t = to_vec3_list(targets, "targets");
             ArapOptions o;
             o.max_iterations = iterations;
             o.tolerance = tolerance;
             o.rotation_fit = rotation_fit_from(fit);
             const ArapStart st = start_from(start);
             ArapSolveStats stats;
             {
               py::gil_scoped_release release;
               stats = s.solve(t, o, st);
             }
             return stats_to_dict(stats);
           },
           py::arg("targets"), py::arg("iterations") = 16, py::arg("tolerance") = 1e-4,
           py::arg("rotation_fit") = "iterative", py::arg("start") = "harmonic")
      .def_property_readonly("positions", [](const ArapSolver& s) { return from_vec3_list(s.positions()); })
      .def_property_readonly("rotations", [](const ArapSolver& s) { return from_matrices(s.rotations()); })
      .def("energy", &ArapSolver::energy, "E at the current positions and rotations")
      .def("energy_of", [](const ArapSolver& s, CArray<double> p) { return s.energy_of(to_vec3_list(p, "positions")); },
           py::arg("positions"), "E of given positions with optimal rotations");
}

// A recipe crosses into the engine once: parse_recipe turns its JSON into a Recipe, which the Deformer
// takes as it is.
void bind_recipe(py::module_& m) {
  py::class_<EditRecipe>(m, "Recipe", "A parsed and validated edit recipe (see arap_gs.deformation).")
      .def("to_json", &recipe_to_json, "The recipe with every field spelled out (rotations as quaternions).");
  m.def("parse_recipe", &parse_recipe, py::arg("recipe_json"), py::arg("source") = "recipe",
        "Parses and validates a recipe; an error starts with `source` and names the key.");
}

// A track (deform/track.hpp) is parsed once; each frame's recipe is handed out parsed.
void bind_track(py::module_& m) {
  py::class_<EditTrack>(m, "Track", "A parsed and validated animation track (see arap_gs.animation).")
      .def_property_readonly("scene_sha256", [](const EditTrack& t) { return t.scene_sha256; })
      .def_property_readonly("scene_count", [](const EditTrack& t) -> py::object {
        return t.scene_count < 0 ? py::object(py::none()) : py::object(py::int_(t.scene_count));
      })
      .def_property_readonly("frames", [](const EditTrack& t) {
        std::vector<int64_t> frames;
        for (const TrackFrame& f : t.frames) frames.push_back(f.frame);
        return frames;
      }, "frame numbers in the file's order")
      .def_property_readonly("handle_names", [](const EditTrack& t) { return t.handle_names; })
      .def_property_readonly("edit", [](const EditTrack& t) { return t.edit; }, "the edit: handles at rest")
      .def("frame_recipe", [](const EditTrack& t, size_t index) { return frame_recipe(t, index); },
           py::arg("index"), "The recipe of frames[index] (the position in the file, not the frame number).");
  m.def("parse_track", &parse_track, py::arg("track_json"), py::arg("source") = "track",
        "Parses and validates a track; an error starts with `source` and says which frame and handle.");
}

void bind_deformer(py::module_& m) {
  py::class_<Deformer>(m, "Deformer")
      .def(py::init([](std::shared_ptr<GaussianScene> scene, EditRecipe recipe, py::object progress) {
             ProgressCallback cb = wrap_progress(progress);
             py::gil_scoped_release release;
             return std::make_unique<Deformer>(scene, std::move(recipe), std::move(cb));
           }),
           py::arg("scene"), py::arg("recipe"), py::arg("progress") = py::none())
      .def("solve",
           [](Deformer& d, py::object handles_json, bool warm_start) {
             // None: the recipe's handles; a Recipe: its handles (a track's frame); else a JSON array.
             std::vector<Handle> hs = handles_json.is_none() ? d.recipe().handles
                                      : py::isinstance<EditRecipe>(handles_json)
                                          ? handles_json.cast<const EditRecipe&>().handles
                                          : parse_handles(handles_json.cast<std::string>());
             py::gil_scoped_release release;
             return d.solve(hs, warm_start);
           },
           py::arg("handles_json") = py::none(), py::arg("warm_start") = true)
      .def("apply",
           [](Deformer& d, GaussianScene& out, const std::string& part) {
             const ApplyPart p = part == "all"         ? ApplyPart::All
                                 : part == "pose"      ? ApplyPart::Pose
                                 : part == "positions" ? ApplyPart::Positions
                                                       : throw InputError("apply: part must be 'all', 'pose' or "
                                                                          "'positions', got '" + part + "'");
             py::gil_scoped_release release;
             d.apply(out, p);
           },
           py::arg("out"), py::arg("part") = "all")
      .def("transform_points",
           [](const Deformer& d, py::array_t<double, py::array::c_style | py::array::forcecast> points) {
             if (points.ndim() != 2 || points.shape(1) != 3)
               throw InputError("transform_points: points must be an (n, 3) array, got shape " +
                                shape_string(points));
             const int64_t n = points.shape(0);
             for (int64_t i = 0; i < 3 * n; ++i)
               if (!std::isfinite(points.data()[i]))
                 throw InputError("transform_points: points row " + std::to_string(i / 3) + " is NaN or Inf");
             py::array_t<double> out({py::ssize_t(n), py::ssize_t(3)});
             double* o = out.mutable_data();
             {
               py::gil_scoped_release release;
               d.transform_points(points.data(), n, o);
             }
             return out;
           },
           py::arg("points"))
      .def("report", &Deformer::report)
      .def_property_readonly("node_indices", [](const Deformer& d) {
        return py::array_t<int64_t>(py::ssize_t(d.node_indices().size()), d.node_indices().data());
      })
      .def_property_readonly("region_indices", [](const Deformer& d) {
        return py::array_t<int64_t>(py::ssize_t(d.region_indices().size()), d.region_indices().data());
      })
      .def_property_readonly("node_rest", [](const Deformer& d) { return from_vec3_list(d.node_rest()); })
      .def_property_readonly("node_positions", [](const Deformer& d) { return from_vec3_list(d.node_positions()); })
      .def_property_readonly("node_rotations", [](const Deformer& d) { return from_matrices(d.node_rotations()); })
      .def_property_readonly("displacement", [](const Deformer& d) {
        return py::array_t<float>(py::ssize_t(d.displacement().size()), d.displacement().data());
      });
}

}  // namespace

void bind_deform(py::module_& m) {
  bind_arap_solver(m);
  bind_recipe(m);
  bind_track(m);
  bind_deformer(m);
  m.def(
      "rotate_sh",
      [](CArray<float> coeffs, CArray<double> R) {
        check_shape(coeffs, "coeffs", -1, coeffs.ndim() == 2 ? coeffs.shape(1) : 9);
        const py::ssize_t n = coeffs.shape(0), w = coeffs.shape(1);
        if (w != 9 && w != 24 && w != 45)
          throw InputError("coeffs: expected 9, 24 or 45 columns (SH degree 1-3, channel-major), got " + std::to_string(w));
        const bool per_row = R.ndim() == 3;
        if (!(R.ndim() == 2 && R.shape(0) == 3 && R.shape(1) == 3) &&
            !(per_row && R.shape(0) == n && R.shape(1) == 3 && R.shape(2) == 3))
          throw InputError("R: expected a (3,3) rotation or (N,3,3) rotations, got " + shape_string(R));
        py::array_t<float> out({n, w});
        float* rows = out.mutable_data();
        std::memcpy(rows, coeffs.data(), sizeof(float) * n * w);
        {
          py::gil_scoped_release release;
          rotate_sh_rows(n, static_cast<int>(w / 3), R.data(), !per_row, rows);
        }
        return out;
      },
      py::arg("coeffs"), py::arg("R"),
      "Rotates SH bands 1..3 (N, 3M channel-major) so that colour'(R d) = colour(d).");
  m.def(
      "transform_scene",
      [](GaussianScene& s, const Eigen::Matrix4d& M) {
        py::gil_scoped_release release;
        transform_scene(s, M);
      },
      py::arg("scene"), py::arg("matrix"), "Applies a 4x4 affine transform in place (positions, rotations, scales, SH).");
}

}  // namespace arapgs::py_bind
