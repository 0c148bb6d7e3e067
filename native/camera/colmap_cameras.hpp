// Pinhole cameras from a COLMAP model.
#pragma once

#include "camera/camera_set.hpp"
#include "camera/colmap_model.hpp"

namespace arapgs {

// One Camera per registered image, in the file's order; Camera::name is the
// image NAME. Distorted models become their pinhole part, with one warning per
// COLMAP camera that has non-zero distortion. image_paths are left empty.
CameraSet cameras_from_colmap(const ColmapModel& model);

}  // namespace arapgs
