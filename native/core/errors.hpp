// Exception types of the engine. The Python bindings map them as follows:
//   std::invalid_argument (and InputError)  -> ValueError   (bad input: file, argument)
//   SolverError                             -> arap_gs.SolverError (a solve that cannot proceed)
//   OutputError                             -> OSError
//   Cancelled                               -> arap_gs.Cancelled
#pragma once

#include <stdexcept>
#include <string>

namespace arapgs {

// Bad input: a file or an argument. The message names which and why.
struct InputError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// A numerical step failed; the message says what the user can do about it.
struct SolverError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Writing an output failed (disk full, no permission, ...).
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A progress callback asked to stop.
struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("operation cancelled") {}
};

}  // namespace arapgs
