#include "camera/gs_cameras_json.hpp"

#include <cmath>

#include "camera/camera_pose.hpp"
#include "camera/json_file.hpp"
#include "core/errors.hpp"

namespace arapgs {

namespace {

int pixels(const Json& entry, const char* key, const std::string& where) {
  const double v = required_number(entry, key, where);
  if (v != std::floor(v) || v <= 0 || v > (1 << 20))
    throw InputError(where + ": '" + key + "' must be a positive whole number of pixels, got " + std::to_string(v));
  return int(v);
}

Camera camera_from_entry(const Json& entry, const std::string& where) {
  if (!entry.is_object()) throw InputError(where + ": expected an object");
  Camera cam;
  cam.width = pixels(entry, "width", where);
  cam.height = pixels(entry, "height", where);
  cam.fx = required_number(entry, "fx", where);
  cam.fy = required_number(entry, "fy", where);
  cam.cx = 0.5 * cam.width;
  cam.cy = 0.5 * cam.height;
  check_intrinsics(cam, where);
  const Eigen::Matrix3d R_c2w = required_matrix(entry, "rotation", 3, 3, where);
  check_rotation(R_c2w, where + ": 'rotation'");
  const Eigen::Vector3d center = required_matrix(entry, "position", 1, 3, where).transpose();
  set_pose_from_camera_to_world(cam, R_c2w, center);
  if (auto name = optional_string(entry, "img_name", where)) cam.name = *name;
  return cam;
}

}  // namespace

CameraSet read_3dgs_cameras_json(const std::string& path) {
  const Json root = read_json_file(path);
  if (!root.is_array() || root.empty())
    throw InputError(path + ": expected a non-empty list of cameras (3DGS cameras.json)");
  CameraSet set;
  set.format = "3dgs-cameras";
  set.source = path;
  for (size_t i = 0; i < root.size(); ++i)
    set.cameras.push_back(camera_from_entry(root[i], path + ": camera " + std::to_string(i)));
  set.image_paths.assign(set.cameras.size(), std::string());
  return set;
}

}  // namespace arapgs
