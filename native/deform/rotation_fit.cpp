#include "deform/rotation_fit.hpp"

#include <Eigen/SVD>
#include <cmath>

namespace arapgs {

Eigen::Matrix3d fit_rotation_svd(const Eigen::Matrix3d& S) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d V = svd.matrixV();
  Eigen::Matrix3d R = V * U.transpose();
  if (R.determinant() < 0) {
    U.col(2) = -U.col(2);  // singular values are sorted: column 2 is the smallest
    R = V * U.transpose();
  }
  return R;
}

void fit_rotation_iterative(const Eigen::Matrix3d& S, Eigen::Quaterniond& q, int max_iterations,
                            double angle_tolerance) {
  const Eigen::Matrix3d A = S.transpose();
  const double scale = A.cwiseAbs().maxCoeff();
  if (!(scale > 0)) return;  // no information: keep the current rotation
  for (int it = 0; it < max_iterations; ++it) {
    const Eigen::Matrix3d R = q.toRotationMatrix();
    const Eigen::Vector3d num = R.col(0).cross(A.col(0)) + R.col(1).cross(A.col(1)) + R.col(2).cross(A.col(2));
    const double den = std::abs(R.col(0).dot(A.col(0)) + R.col(1).dot(A.col(1)) + R.col(2).dot(A.col(2)));
    const Eigen::Vector3d omega = num / (den + 1e-9 * scale);
    const double angle = omega.norm();
    if (angle < angle_tolerance) break;
    q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega / angle)) * q;
    q.normalize();
  }
}

}  // namespace arapgs
