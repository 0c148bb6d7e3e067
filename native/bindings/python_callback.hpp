// Calling a Python callable from engine code, which runs with the GIL released: the progress
// callbacks of the deformation (_core) and the refinement (_refine).
#pragma once

#include <pybind11/pybind11.h>

namespace arapgs::py_bind {

// fn(args...) under the GIL, its result read as Python truth: true when a progress callback asks the
// engine to stop. An exception raised by fn propagates to the engine's caller.
template <class... Args>
bool python_asks_to_stop(const pybind11::object& fn, const Args&... args) {
  pybind11::gil_scoped_acquire gil;
  return pybind11::bool_(fn(args...)).cast<bool>();
}

}  // namespace arapgs::py_bind
