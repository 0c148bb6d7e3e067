#include "camera/nerf_transforms.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "camera/camera_pose.hpp"
#include "camera/colmap_camera_model.hpp"
#include "camera/json_file.hpp"
#include "core/errors.hpp"
#include "core/quoted.hpp"

namespace arapgs {

namespace {

// Intrinsic fields as a frame or the top level gives them; a frame's own fields win.
struct NerfIntrinsics {
  std::optional<double> fl_x, fl_y, cx, cy, w, h, angle_x, angle_y;
  std::optional<double> k1, k2, k3, k4, p1, p2;
  std::optional<std::string> model;
};

NerfIntrinsics read_intrinsics(const Json& obj, const std::string& where, const NerfIntrinsics& base) {
  NerfIntrinsics k = base;
  auto take = [&](std::optional<double>& slot, const char* key) {
    if (auto v = optional_number(obj, key, where)) slot = v;
  };
  take(k.fl_x, "fl_x"); take(k.fl_y, "fl_y"); take(k.cx, "cx"); take(k.cy, "cy");
  take(k.w, "w"); take(k.h, "h"); take(k.angle_x, "camera_angle_x"); take(k.angle_y, "camera_angle_y");
  take(k.k1, "k1"); take(k.k2, "k2"); take(k.k3, "k3"); take(k.k4, "k4"); take(k.p1, "p1"); take(k.p2, "p2");
  if (auto m = optional_string(obj, "camera_model", where)) k.model = m;
  return k;
}

int image_dimension(double v, const char* key, const std::string& where) {
  if (v != std::floor(v) || v <= 0 || v > (1 << 20))
    throw InputError(where + ": '" + key + "' must be a positive whole number of pixels, got " + std::to_string(v));
  return int(v);
}

void set_image_size(Camera& cam, const NerfIntrinsics& k, const std::string& image_path,
                    const ImageSizeReader& image_size, const std::string& where) {
  if (k.w && k.h) {
    cam.width = image_dimension(*k.w, "w", where);
    cam.height = image_dimension(*k.h, "h", where);
    return;
  }
  if (image_path.empty() || !image_size)
    throw InputError(where + ": no 'w'/'h' given and the image size cannot be read (" +
                     (image_path.empty() ? std::string("image file not found")
                                         : std::string("built without image support")) + ")");
  std::tie(cam.width, cam.height) = image_size(image_path);
}

void set_focal_lengths(Camera& cam, const NerfIntrinsics& k, const std::string& where) {
  auto from_angle = [&](double angle, int size, const char* key) {
    if (!(angle > 0 && angle < M_PI))
      throw InputError(where + ": '" + key + "' must be a field of view in radians in (0, pi), got " +
                       std::to_string(angle));
    return 0.5 * size / std::tan(0.5 * angle);
  };
  if (k.fl_x) cam.fx = *k.fl_x;
  else if (k.angle_x) cam.fx = from_angle(*k.angle_x, cam.width, "camera_angle_x");
  else throw InputError(where + ": no focal length: give 'fl_x' or 'camera_angle_x'");
  if (k.fl_y) cam.fy = *k.fl_y;
  else if (k.angle_y) cam.fy = from_angle(*k.angle_y, cam.height, "camera_angle_y");
  else cam.fy = cam.fx;
  cam.cx = k.cx.value_or(0.5 * cam.width);
  cam.cy = k.cy.value_or(0.5 * cam.height);
}

bool distorted(const NerfIntrinsics& k) {
  for (const auto& v : {k.k1, k.k2, k.k3, k.k4, k.p1, k.p2})
    if (v.value_or(0.0) != 0.0) return true;
  return false;
}

// Corner displacement of the ignored distortion (perspective models only).
double corner_pixels(const Camera& c, const NerfIntrinsics& k) {
  const std::vector<double> p{c.fx, c.fy, c.cx, c.cy, k.k1.value_or(0), k.k2.value_or(0), k.p1.value_or(0),
                              k.p2.value_or(0), k.k3.value_or(0), 0, 0, 0};
  return corner_distortion_pixels(*find_colmap_model("FULL_OPENCV"), p, c.width, c.height);
}

void check_model(const NerfIntrinsics& k, const std::string& where) {
  if (!k.model) return;
  const std::string& m = *k.model;
  if (m != "OPENCV" && m != "OPENCV_FISHEYE" && m != "PINHOLE" && m != "SIMPLE_PINHOLE" &&
      m != "SIMPLE_RADIAL" && m != "RADIAL")
    throw InputError(where + ": unsupported camera_model " + quote_bytes(m) +
                     " (supported: PINHOLE, SIMPLE_PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, OPENCV_FISHEYE)");
}

void set_pose(Camera& cam, const Json& frame, const std::string& where) {
  auto it = frame.find("transform_matrix");
  const int rows = (it != frame.end() && it->is_array() && it->size() == 3) ? 3 : 4;
  const Eigen::MatrixXd m = required_matrix(frame, "transform_matrix", rows, 4, where);
  if (rows == 4 && (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6)
    throw InputError(where + ": 'transform_matrix' last row must be 0 0 0 1");
  const Eigen::Matrix3d R_gl = m.block<3, 3>(0, 0);
  check_rotation(R_gl, where + ": 'transform_matrix'");
  // OpenGL camera axes (y up, -z forward) -> OpenCV (y down, +z forward).
  const Eigen::Matrix3d R_cv = R_gl * Eigen::Vector3d(1, -1, -1).asDiagonal();
  set_pose_from_camera_to_world(cam, R_cv, m.block<3, 1>(0, 3));
}

std::string distortion_warning(const std::string& path, int frames, const std::string& model, double px) {
  std::string w = path + ": " + std::to_string(frames) + " frame(s) have camera model " + model +
                  " with distortion: approximated by the pinhole part (fl_x, fl_y, cx, cy), distortion ignored";
  if (model == "OPENCV_FISHEYE")
    return w + " (a fisheye projection: the pinhole approximation is poor away from the image centre)";
  char buf[96];
  std::snprintf(buf, sizeof buf, " (it moves the image corners by up to %.2f px)", px);
  return w + buf;
}

}  // namespace

CameraSet read_nerf_transforms(const std::string& path, const std::string& images_dir,
                               const ImageSizeReader& image_size) {
  const Json root = read_json_file(path);
  if (!root.is_object()) throw InputError(path + ": expected a JSON object with 'frames'");
  auto frames = root.find("frames");
  if (frames == root.end() || !frames->is_array() || frames->empty())
    throw InputError(path + ": expected a non-empty 'frames' list");
  const NerfIntrinsics global = read_intrinsics(root, path, {});
  const std::string folder =
      images_dir.empty() ? std::filesystem::path(path).parent_path().string() : images_dir;
  CameraSet set;
  set.format = "nerf-transforms";
  set.source = path;
  int distorted_frames = 0;
  double worst_px = 0;
  std::string model_seen;
  for (size_t i = 0; i < frames->size(); ++i) {
    const Json& frame = (*frames)[i];
    const std::string where = path + ": frame " + std::to_string(i);
    if (!frame.is_object()) throw InputError(where + ": expected an object");
    const auto file_path = optional_string(frame, "file_path", where);
    if (!file_path) throw InputError(where + ": missing 'file_path'");
    const NerfIntrinsics k = read_intrinsics(frame, where, global);
    check_model(k, where);
    Camera cam;
    cam.name = *file_path;
    const std::string image = find_image_file(folder, *file_path);
    set_image_size(cam, k, image, image_size, where);
    set_focal_lengths(cam, k, where);
    check_intrinsics(cam, where);
    set_pose(cam, frame, where);
    if (distorted(k) || (k.model && *k.model == "OPENCV_FISHEYE")) {
      ++distorted_frames;
      model_seen = k.model.value_or("OPENCV");
      if (model_seen != "OPENCV_FISHEYE") worst_px = std::max(worst_px, corner_pixels(cam, k));
    }
    set.cameras.push_back(cam);
    set.image_paths.push_back(image);
  }
  if (distorted_frames) set.warnings.push_back(distortion_warning(path, distorted_frames, model_seen, worst_px));
  return set;
}

}  // namespace arapgs
