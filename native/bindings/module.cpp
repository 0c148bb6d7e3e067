// The compiled module arap_gs._core: one bind_<area>() per engine area.
#include <pybind11/pybind11.h>

#include "bindings/bind.hpp"
#include "bindings/error_translation.hpp"
#include "core/errors.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "ARAP-GS native engine (see arap_gs for the documented Python API)";
  // Which build this is: the baseline _core or _core_avx2 (arap_gs/engine_choice.py).
#if defined(__AVX2__) && defined(__FMA__)
  m.attr("instruction_set") = "x86-64-v3";
#else
  m.attr("instruction_set") = "x86-64-v2";
#endif
  auto& solver_error = py::register_exception<arapgs::SolverError>(m, "SolverError", PyExc_RuntimeError);
  auto& cancelled = py::register_exception<arapgs::Cancelled>(m, "Cancelled", PyExc_RuntimeError);
  auto& output_error = py::register_exception<arapgs::OutputError>(m, "OutputError", PyExc_OSError);
  arapgs::py_bind::register_error_translation(solver_error.ptr(), cancelled.ptr(), output_error.ptr());
  arapgs::py_bind::bind_scene(m);
  arapgs::py_bind::bind_camera(m);
  arapgs::py_bind::bind_spatial(m);
  arapgs::py_bind::bind_deform(m);
  arapgs::py_bind::bind_camera_io(m);
  arapgs::py_bind::bind_metrics(m);
  arapgs::py_bind::bind_render(m);
  arapgs::py_bind::bind_blender_splats(m);
  arapgs::py_bind::bind_scene_file(m);
}
