// COLMAP camera models and their pinhole part.
//
// Only the pinhole projection is modelled downstream; a model with distortion is
// replaced by its focal length(s) and principal point, and the loader says so.
#pragma once

#include <string>
#include <vector>

namespace arapgs {

struct ColmapCameraModel {
  int id;               // COLMAP model id (cameras.bin)
  const char* name;     // COLMAP model name (cameras.txt)
  int num_params;
  bool one_focal;       // params start with f, cx, cy (else fx, fy, cx, cy)
  bool fisheye;         // not a perspective projection at all
  const char* params;   // parameter names, for messages
};

// The model with this name / id, or nullptr.
const ColmapCameraModel* find_colmap_model(const std::string& name);
const ColmapCameraModel* find_colmap_model(int id);
std::string known_colmap_models();  // "SIMPLE_PINHOLE, PINHOLE, ..." for error messages

struct PinholeIntrinsics {
  double fx, fy, cx, cy;
};
// The pinhole part of `params` (params.size() == model.num_params).
PinholeIntrinsics pinhole_part(const ColmapCameraModel& model, const std::vector<double>& params);

// True when the model has distortion parameters that are not all zero.
bool has_distortion(const ColmapCameraModel& model, const std::vector<double>& params);

// Pixel displacement that the ignored distortion causes at the farthest image
// corner, for the perspective models with radial/tangential terms (SIMPLE_RADIAL,
// RADIAL, OPENCV, FULL_OPENCV); -1 where it is not computed (fisheye, FOV, ...).
double corner_distortion_pixels(const ColmapCameraModel& model, const std::vector<double>& params,
                                int width, int height);

}  // namespace arapgs
