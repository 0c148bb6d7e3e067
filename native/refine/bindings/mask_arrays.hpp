// Conversions between numpy and the refinement's masks and pixel rects, for the _refine bindings.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>

#include "core/errors.hpp"
#include "refine/view_mask.hpp"
#include "render/render_options.hpp"

namespace arapgs::py_bind {

namespace py = pybind11;

// (H, W) array (nonzero: set) -> Mask of 0 and 1.
inline Mask mask_from_array(const py::array& in, const char* what) {
  auto a = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(in);
  if (!a || a.ndim() != 2) throw InputError(std::string(what) + ": expected an (H, W) mask");
  Mask m;
  m.height = int(a.shape(0));
  m.width = int(a.shape(1));
  m.data.resize(size_t(m.width) * m.height);
  for (size_t i = 0; i < m.data.size(); ++i) m.data[i] = a.data()[i] != 0;
  return m;
}

// Mask -> (H, W) bool array (a copy; a Mask holds only 0 and 1, which are bool's bytes).
inline py::array_t<bool> array_from_mask(const Mask& m) {
  py::array_t<bool> a({py::ssize_t(m.height), py::ssize_t(m.width)});
  std::memcpy(a.mutable_data(), m.data.data(), m.data.size());
  return a;
}

// PixelRect <-> (x0, y0, x1, y1).
inline py::tuple rect_tuple(const PixelRect& r) { return py::make_tuple(r.x0, r.y0, r.x1, r.y1); }
inline PixelRect rect_from(const std::array<int, 4>& r) { return PixelRect{r[0], r[1], r[2], r[3]}; }

}  // namespace arapgs::py_bind
