// Helpers to hand engine arrays to numpy without copies, and to take numpy
// arrays in with shape checks that name the argument.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "core/errors.hpp"

namespace arapgs::py_bind {

namespace py = pybind11;

// A writable numpy view of `data` that keeps `owner` alive.
template <class T>
py::array_t<T> view(py::handle owner, T* data, std::vector<py::ssize_t> shape) {
  return py::array_t<T>(shape, data, owner);
}

template <class T>
using CArray = py::array_t<T, py::array::c_style | py::array::forcecast>;

inline std::string shape_string(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  if (a.ndim() == 1) s += ",";
  return s + ")";
}

// Checks that `a` is (rows, cols) (cols <= 0: a vector of `rows`); rows < 0 accepts any count.
inline void check_shape(const py::array& a, const char* name, py::ssize_t rows, py::ssize_t cols) {
  const bool vec = cols <= 0;
  bool ok = a.ndim() == (vec ? 1 : 2) && (rows < 0 || a.shape(0) == rows) && (vec || a.shape(1) == cols);
  if (!ok) {
    std::string want = "(" + (rows < 0 ? std::string("N") : std::to_string(rows)) +
                       (vec ? std::string(",") : ", " + std::to_string(cols)) + ")";
    throw InputError(std::string(name) + ": expected an array of shape " + want + ", got " + shape_string(a));
  }
}

}  // namespace arapgs::py_bind
