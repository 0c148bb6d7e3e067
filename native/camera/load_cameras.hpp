// Loading the cameras of a dataset in any supported format.
#pragma once

#include <string>

#include "camera/camera_set.hpp"
#include "camera/image_lookup.hpp"

namespace arapgs {

struct CameraLoadOptions {
  // Folder of the images; "" = the format's usual place: for COLMAP
  // <model>/../../images or <model>/../images, otherwise the camera file's folder.
  std::string images_dir;
  // Throw InputError when an image is missing, or (with image_size) when its
  // size differs from its camera's.
  bool require_images = false;
  // Reads an image's size from its header (see image_lookup.hpp); optional.
  ImageSizeReader image_size;
};

// The format of `path`: "colmap" (a sparse model folder, a dataset folder with
// sparse/0, or one of the model's files), "nerf-transforms" (transforms.json, a
// folder holding one), "3dgs-cameras" (cameras.json, a folder holding one).
// Also returns in `resolved` the model folder or JSON file to read.
// Throws InputError when it is none of these.
std::string detect_camera_format(const std::string& path, std::string* resolved = nullptr);

// Detects the format and loads the cameras; see CameraSet for the result.
CameraSet load_cameras(const std::string& path, const CameraLoadOptions& options = {});

}  // namespace arapgs
