// Gaussians with NaN or Inf values: every reader fails on them, naming the file
// and the attributes, or drops them when asked to.
#pragma once

#include <cstdint>
#include <string>

#include "core/gaussian_scene.hpp"

namespace arapgs {

// Flags Gaussians with NaN/Inf in any standard attribute. Without `drop` throws
// InputError naming `path`, the count and the attributes; with it removes those
// rows and returns how many.
int64_t handle_nonfinite_rows(GaussianScene& scene, bool drop, const std::string& path);

}  // namespace arapgs
