// How engine exceptions reach Python (core/errors.hpp has the mapping). Messages name
// files, and a file's name or the bytes a message quotes need not be UTF-8: pybind11's
// default translation decodes strictly and, when that fails, raises the exception with
// an empty message. Here every message is decoded with backslashreplace, so an
// undecodable byte shows as \xNN and no message arrives empty. Shared by _core, _image
// and _refine (each registers it for the exceptions it throws itself).
#pragma once

#include <pybind11/pybind11.h>

#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>

#include "core/errors.hpp"

namespace arapgs::py_bind {

inline void raise_with_message(PyObject* type, const char* what) {
  PyObject* message = PyUnicode_DecodeUTF8(what, static_cast<Py_ssize_t>(std::strlen(what)), "backslashreplace");
  if (!message) {
    PyErr_Clear();
    message = PyUnicode_FromString("(the message could not be decoded)");
  }
  PyErr_SetObject(type, message);
  Py_DECREF(message);
}

// The module's Python exception types (from py::register_exception), or nullptr
// where the module raises the base type (RuntimeError, OSError) instead. One per
// module: each compiled module has its own copy of this inline function's static.
struct ModuleErrorTypes {
  PyObject* solver_error = nullptr;
  PyObject* cancelled = nullptr;
  PyObject* output_error = nullptr;
};

inline ModuleErrorTypes& module_error_types() {
  static ModuleErrorTypes types;
  return types;
}

inline void register_error_translation(PyObject* solver_error, PyObject* cancelled, PyObject* output_error) {
  module_error_types() = ModuleErrorTypes{solver_error, cancelled, output_error};
  pybind11::register_local_exception_translator([](std::exception_ptr thrown) {
    const ModuleErrorTypes& t = module_error_types();
    PyObject* const solver_error = t.solver_error;
    PyObject* const cancelled = t.cancelled;
    PyObject* const output_error = t.output_error;
    try {
      if (thrown) std::rethrow_exception(thrown);
    } catch (const Cancelled& e) {
      raise_with_message(cancelled ? cancelled : PyExc_RuntimeError, e.what());
    } catch (const SolverError& e) {
      raise_with_message(solver_error ? solver_error : PyExc_RuntimeError, e.what());
    } catch (const OutputError& e) {
      raise_with_message(output_error ? output_error : PyExc_OSError, e.what());
    } catch (const std::invalid_argument& e) {  // InputError and the engine's other argument checks
      raise_with_message(PyExc_ValueError, e.what());
    } catch (const std::bad_alloc&) {
      // The readers turn their own allocation failures into a line naming the file
      // (formats/decode_budget.hpp); this is what is left.
      raise_with_message(PyExc_MemoryError, "out of memory in the ARAP-GS engine");
    }
  });
}

}  // namespace arapgs::py_bind
