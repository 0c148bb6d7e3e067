#include "camera/camera_pose.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "core/errors.hpp"

namespace arapgs {

void check_rotation(const Eigen::Matrix3d& R, const std::string& where, double tolerance) {
  if (!R.allFinite()) throw InputError(where + ": rotation has non-finite entries");
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = R.determinant();
  if (off > tolerance || std::abs(det - 1.0) > 3 * tolerance) {
    std::ostringstream s;
    s << where << ": not a rotation matrix (max |R^T R - I| = " << off << ", det = " << det
      << "); scaled or mirrored camera poses are not supported";
    throw InputError(s.str());
  }
}

void set_pose_from_camera_to_world(Camera& camera, const Eigen::Matrix3d& R_c2w,
                                   const Eigen::Vector3d& center) {
  camera.R_wc = R_c2w.transpose();
  camera.t_wc = -camera.R_wc * center;
}

Eigen::Matrix3d rotation_from_wxyz(const Eigen::Vector4d& q, const std::string& where) {
  const double n = q.norm();
  if (!std::isfinite(n) || n < 1e-12)
    throw InputError(where + ": quaternion must be finite and non-zero");
  return Eigen::Quaterniond(q[0] / n, q[1] / n, q[2] / n, q[3] / n).toRotationMatrix();
}

void check_intrinsics(const Camera& c, const std::string& where) {
  std::ostringstream s;
  if (c.width <= 0 || c.height <= 0)
    s << "image size must be positive, got " << c.width << "x" << c.height;
  else if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.fx) || !std::isfinite(c.fy))
    s << "focal lengths must be positive and finite, got fx=" << c.fx << " fy=" << c.fy;
  else if (!std::isfinite(c.cx) || !std::isfinite(c.cy))
    s << "principal point must be finite, got cx=" << c.cx << " cy=" << c.cy;
  if (!s.str().empty()) throw InputError(where + ": " + s.str());
}

}  // namespace arapgs
