// One registration function per topic of arap_gs._refine.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "core/image.hpp"

namespace arapgs::py_bind {

namespace py = pybind11;

void bind_priors(py::module_& m);
void bind_refinement(py::module_& m);
void bind_refine_parts(py::module_& m);

// (h, w, c) float32 array -> Image copy; throws InputError naming `what` for another shape.
Image image_from_array(const py::array& a, const char* what);
// Image -> new (h, w, c) float32 array.
py::array_t<float> array_from_image(const Image& img);

}  // namespace arapgs::py_bind
