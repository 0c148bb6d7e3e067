#include "camera/orbit_cameras.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "camera/camera_pose.hpp"
#include "core/errors.hpp"

namespace arapgs {

namespace {

constexpr double kDeg = M_PI / 180.0;

void check_options(const OrbitOptions& o) {
  if (!o.center.allFinite()) throw InputError("orbit: center must be finite");
  if (!(o.radius > 0) || !std::isfinite(o.radius))
    throw InputError("orbit: radius must be positive, got " + std::to_string(o.radius));
  if (o.count < 1) throw InputError("orbit: count must be at least 1, got " + std::to_string(o.count));
  if (o.elevations_deg.empty()) throw InputError("orbit: give at least one elevation");
  for (double e : o.elevations_deg)
    if (!(std::abs(e) <= 90)) throw InputError("orbit: elevations must be in [-90, 90] degrees, got " + std::to_string(e));
  if (o.width <= 0 || o.height <= 0)
    throw InputError("orbit: image size must be positive, got " + std::to_string(o.width) + "x" + std::to_string(o.height));
  if (!(o.fov_x_deg > 0 && o.fov_x_deg < 180))
    throw InputError("orbit: fov_x_deg must be in (0, 180), got " + std::to_string(o.fov_x_deg));
  if (!o.up.allFinite() || o.up.norm() < 1e-12) throw InputError("orbit: up must be a finite non-zero vector");
  if (!std::isfinite(o.start_azimuth_deg)) throw InputError("orbit: start_azimuth_deg must be finite");
}

// The world axis least aligned with `up`, made orthogonal to it: azimuth 0.
Eigen::Vector3d azimuth_reference(const Eigen::Vector3d& up) {
  Eigen::Index axis;
  up.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
  return (e - e.dot(up) * up).normalized();
}

}  // namespace

Camera look_at_camera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up,
                      const Eigen::Vector3d& fallback_up, int width, int height, double fov_x_deg) {
  const Eigen::Vector3d z = (target - eye).normalized();  // forward
  Eigen::Vector3d image_up = up - up.dot(z) * z;
  if (image_up.norm() < 1e-9 * up.norm()) image_up = fallback_up - fallback_up.dot(z) * z;
  const Eigen::Vector3d y = -image_up.normalized();  // OpenCV y points down the image
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d R_c2w;
  R_c2w << x, y, z;
  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.fx = cam.fy = 0.5 * width / std::tan(0.5 * fov_x_deg * kDeg);
  cam.cx = 0.5 * width;
  cam.cy = 0.5 * height;
  set_pose_from_camera_to_world(cam, R_c2w, eye);
  return cam;
}

std::vector<Camera> orbit_cameras(const OrbitOptions& o) {
  check_options(o);
  const Eigen::Vector3d up = o.up.normalized();
  const Eigen::Vector3d e1 = azimuth_reference(up);
  const Eigen::Vector3d e2 = up.cross(e1);
  std::vector<Camera> cameras;
  for (size_t ring = 0; ring < o.elevations_deg.size(); ++ring) {
    const double el = o.elevations_deg[ring] * kDeg;
    for (int i = 0; i < o.count; ++i) {
      const double az = (o.start_azimuth_deg + 360.0 * i / o.count) * kDeg;
      const Eigen::Vector3d horizontal = std::cos(az) * e1 + std::sin(az) * e2;
      const Eigen::Vector3d eye = o.center + o.radius * (std::cos(el) * horizontal + std::sin(el) * up);
      // Looking straight down (or up) the image's up is the direction away from the centre.
      Camera cam = look_at_camera(eye, o.center, up, horizontal * (el > 0 ? 1 : -1), o.width, o.height, o.fov_x_deg);
      char name[48];
      std::snprintf(name, sizeof name, "orbit_%02zu_%03d", ring, i);
      cam.name = name;
      cameras.push_back(cam);
    }
  }
  return cameras;
}

Camera resized_camera(const Camera& c, int width, int height) {
  if (width <= 0 || height <= 0)
    throw InputError("resize: image size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
  Camera r = c;
  const double sx = double(width) / c.width, sy = double(height) / c.height;
  r.width = width;
  r.height = height;
  r.fx *= sx; r.cx *= sx;
  r.fy *= sy; r.cy *= sy;
  return r;
}

}  // namespace arapgs
