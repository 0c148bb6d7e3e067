// The compiled module arap_gs._refine (libtorch): image priors and the
// appearance refinement. Separate from arap_gs._core so that the deformation
// path never loads libtorch.
#include <pybind11/pybind11.h>

#include "bindings/error_translation.hpp"
#include "refine/bindings/bind_refine.hpp"

PYBIND11_MODULE(_refine, m) {
  m.doc() = "ARAP-GS appearance refinement (libtorch); see arap_gs.refine for the documented API";
  arapgs::py_bind::register_error_translation(nullptr, nullptr, nullptr);
  arapgs::py_bind::bind_priors(m);
  arapgs::py_bind::bind_refinement(m);
  arapgs::py_bind::bind_refine_parts(m);
  arapgs::py_bind::bind_fit(m);
}
