// NeRF / instant-ngp / nerfstudio `transforms.json`.
//
// Each frame has `file_path` and a camera-to-world `transform_matrix` (4x4 or
// 3x4) in OpenGL camera axes (x right, y up, looking along -z); the camera y and
// z axes are flipped to get OpenCV axes. Intrinsics come from the frame or the
// file's top level: fl_x, fl_y, cx, cy, w, h, or camera_angle_x / camera_angle_y
// (full field of view in radians). Missing cx, cy default to the image centre,
// missing fl_y to fl_x. Distortion (k1..k4, p1, p2) is ignored, with a warning.
#pragma once

#include <string>

#include "camera/camera_set.hpp"
#include "camera/image_lookup.hpp"

namespace arapgs {

// `images_dir`: where file_path is resolved ("" = the file's folder). `image_size`
// is used only when a frame gives no w/h (as in the Blender NeRF scenes); without
// it such a file is an error. image_paths are filled where the image exists.
CameraSet read_nerf_transforms(const std::string& path, const std::string& images_dir,
                               const ImageSizeReader& image_size);

}  // namespace arapgs
