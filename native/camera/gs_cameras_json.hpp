// The `cameras.json` that 3DGS training writes next to its point clouds.
//
// A list of {id, img_name, width, height, position, rotation, fx, fy}: position
// is the camera centre in world coordinates, rotation the 3x3 camera-to-world
// rotation (rows of the nested list are matrix rows) in OpenCV axes. The file
// has no principal point: 3DGS uses the image centre, and so does this loader.
#pragma once

#include <string>

#include "camera/camera_set.hpp"

namespace arapgs {

// Camera::name is img_name (3DGS stores it without extension); image_paths are left empty.
CameraSet read_3dgs_cameras_json(const std::string& path);

}  // namespace arapgs
