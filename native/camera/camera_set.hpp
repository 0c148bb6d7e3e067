// The cameras of a dataset, as every loader returns them.
#pragma once

#include <string>
#include <vector>

#include "camera/camera.hpp"

namespace arapgs {

struct CameraSet {
  std::vector<Camera> cameras;
  // Absolute path of each camera's image (same order as `cameras`); empty
  // strings when the images were not looked up (CameraLoadOptions::images_dir).
  std::vector<std::string> image_paths;
  // Everything that was approximated or ignored, one line each (the CLI prints them).
  std::vector<std::string> warnings;
  std::string format;  // "colmap-text", "colmap-binary", "nerf-transforms", "3dgs-cameras"
  std::string source;  // the file or folder the cameras came from
};

}  // namespace arapgs
