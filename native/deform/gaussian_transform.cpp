#include "deform/gaussian_transform.hpp"

#include <Eigen/SVD>
#include <cmath>

#include "deform/rotation_fit.hpp"
#include "deform/sh_rotation.hpp"

namespace arapgs {

namespace {
Eigen::Quaterniond load_quaternion(const float q[4]) { return Eigen::Quaterniond(q[0], q[1], q[2], q[3]); }
void store_quaternion(const Eigen::Quaterniond& q, float out[4]) {
  out[0] = static_cast<float>(q.w());
  out[1] = static_cast<float>(q.x());
  out[2] = static_cast<float>(q.y());
  out[3] = static_cast<float>(q.z());
}
}  // namespace

void rotate_gaussian(const Eigen::Quaterniond& qR, const Eigen::Matrix3d& R, const float q_in[4], float q_out[4],
                     float* sh, int per_channel) {
  store_quaternion(qR * load_quaternion(q_in), q_out);
  rotate_sh(R, per_channel, sh);
}

Eigen::Quaterniond rotation_part(const Eigen::Matrix3d& F, const Eigen::Quaterniond& hint) {
  Eigen::Quaterniond q = hint;
  fit_rotation_iterative(F.transpose(), q, 30, 1e-12);  // maximises tr(R^T F)
  return q;
}

void transform_gaussian_linear(const Eigen::Matrix3d& F, const Eigen::Matrix3d& R_F, const float q_in[4],
                               const float ls_in[3], float q_out[4], float ls_out[3], float* sh, int per_channel) {
  const Eigen::Quaterniond q = load_quaternion(q_in);
  const double norm = q.norm();
  const Eigen::Matrix3d Rq = norm > 0 ? q.normalized().toRotationMatrix() : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d s(std::exp(double(ls_in[0])), std::exp(double(ls_in[1])), std::exp(double(ls_in[2])));
  // F Rq S = U Sigma V^T  =>  Sigma' = U Sigma^2 U^T: new axes U, new scales Sigma.
  const Eigen::Matrix3d M = F * Rq * s.asDiagonal();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU);
  const Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Vector3d sigma = svd.singularValues();
  // Match each rotated old axis to the closest unused new axis, with its sign.
  const Eigen::Matrix3d A = R_F * Rq;
  Eigen::Matrix3d axes;
  Eigen::Vector3d scales;
  bool used[3] = {false, false, false};
  for (int k = 0; k < 3; ++k) {
    int best = -1;
    double best_dot = -1;
    for (int c = 0; c < 3; ++c) {
      if (used[c]) continue;
      const double d = std::abs(A.col(k).dot(U.col(c)));
      if (d > best_dot) { best_dot = d; best = c; }
    }
    used[best] = true;
    axes.col(k) = A.col(k).dot(U.col(best)) >= 0 ? U.col(best) : Eigen::Vector3d(-U.col(best));
    scales[k] = sigma[best];
  }
  if (axes.determinant() < 0) axes.col(2) = -axes.col(2);
  Eigen::Quaterniond qn(axes);
  const Eigen::Quaterniond expected = Eigen::Quaterniond(R_F) * q;
  if (qn.coeffs().dot(expected.coeffs()) < 0) qn.coeffs() = -qn.coeffs();  // stay in the old hemisphere
  qn.coeffs() *= norm;
  store_quaternion(qn, q_out);
  for (int k = 0; k < 3; ++k) ls_out[k] = static_cast<float>(std::log(std::max(scales[k], 1e-30)));
  rotate_sh(R_F, per_channel, sh);
}

}  // namespace arapgs
