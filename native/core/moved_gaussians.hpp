// Which Gaussians an edit moved: the one rule refinement trains on and the Python API reports
// (arap_gs.moved_mask), so both always select the same rows.
#pragma once

#include <cstdint>
#include <vector>

#include "core/gaussian_scene.hpp"

namespace arapgs {

// The default threshold: 1e-3 of the diagonal of the original scene's bounding box (0 when empty).
double default_move_threshold(const GaussianScene& original);

// Rows whose centre moved by more than `threshold` (scene units, computed in double), ascending.
// A negative threshold means the default.
std::vector<int64_t> moved_rows(const GaussianScene& original, const GaussianScene& deformed, double threshold);

}  // namespace arapgs
