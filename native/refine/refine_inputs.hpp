// Checking the refinement's inputs, and what follows from them directly: which
// Gaussians moved, and the scene extent that scales the position learning rate.
#pragma once

#include <cstdint>
#include <vector>

#include "camera/camera.hpp"
#include "core/gaussian_scene.hpp"
#include "core/image.hpp"
#include "core/moved_gaussians.hpp"  // default_move_threshold, moved_rows: the rows refinement trains

namespace arapgs {

// Throws InputError naming the argument when the scenes are not row-aligned (same count and SH
// degree), there is no camera, a camera cannot be rendered from, or `images` (when not empty) is
// not one (height x width x 3) image per camera with finite values.
void check_refine_inputs(const GaussianScene& deformed, const GaussianScene& original,
                         const std::vector<Camera>& cameras, const std::vector<Image>& images);

// The complement of `rows` (sorted) in 0..count-1.
std::vector<int64_t> other_rows(const std::vector<int64_t>& rows, int64_t count);

// 3DGS's scene extent: 1.1 x the largest distance of a camera centre from the cameras' mean centre.
// With one camera (or coincident ones) that is 0; then `fallback` is returned. Orthographic cameras
// do not count: where one sits along its axis is arbitrary (anywhere behind the scene), so its centre
// says nothing about the scene's size; with no pinhole camera `fallback` is returned.
double camera_extent(const std::vector<Camera>& cameras, double fallback);

// Diagonal of the bounding box of the given rows' centres.
double rows_diagonal(const GaussianScene& scene, const std::vector<int64_t>& rows);

}  // namespace arapgs
