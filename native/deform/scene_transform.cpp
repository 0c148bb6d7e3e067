#include "deform/scene_transform.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <cstring>

#include "core/errors.hpp"
#include "deform/gaussian_transform.hpp"

namespace arapgs {

namespace {
// A = s R with s > 0 and R a rotation, to round-off.
bool is_similarity(const Eigen::Matrix3d& A, double& s, Eigen::Matrix3d& R) {
  s = std::cbrt(A.determinant());
  if (!(s > 0)) return false;
  R = A / s;
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9;
}
}  // namespace

void transform_scene(GaussianScene& scene, const Eigen::Matrix4d& M) {
  if (!M.allFinite()) throw InputError("transform: matrix must be finite");
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12)
    throw InputError("transform: the last row must be [0, 0, 0, 1] (no projective part)");
  const Eigen::Matrix3d A = M.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = M.topRightCorner<3, 1>();
  const double det = A.determinant();
  if (!(std::abs(det) > 1e-300)) throw InputError("transform: the linear part is singular");
  if (det < 0) throw InputError("transform: the linear part mirrors (negative determinant), which SH cannot follow");
  double s = 1;
  Eigen::Matrix3d R;
  const bool similar = is_similarity(A, s, R);
  Eigen::Matrix3d RA = R;
  if (!similar) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    RA = svd.matrixU() * svd.matrixV().transpose();  // det > 0, so proper
  }
  const Eigen::Quaterniond qR(similar ? R : RA);
  const float log_s = static_cast<float>(std::log(s));
  const int per_channel = scene.sh_rest_per_channel();
#pragma omp parallel for schedule(static)
  for (int64_t g = 0; g < scene.count; ++g) {
    float* p = &scene.means[3 * g];
    const Eigen::Vector3d pn = A * Eigen::Vector3d(p[0], p[1], p[2]) + t;
    for (int a = 0; a < 3; ++a) p[a] = static_cast<float>(pn[a]);
    float q_in[4], ls_in[3];
    std::memcpy(q_in, &scene.rotations[4 * g], sizeof q_in);
    std::memcpy(ls_in, &scene.log_scales[3 * g], sizeof ls_in);
    float* sh = per_channel ? &scene.f_rest[size_t(g) * 3 * per_channel] : nullptr;
    if (similar) {
      rotate_gaussian(qR, R, q_in, &scene.rotations[4 * g], sh, per_channel);
      for (int a = 0; a < 3; ++a) scene.log_scales[3 * g + a] = ls_in[a] + log_s;
    } else {
      transform_gaussian_linear(A, RA, q_in, ls_in, &scene.rotations[4 * g], &scene.log_scales[3 * g], sh,
                                per_channel);
    }
    if (scene.has_normals) {
      float* nrm = &scene.normals[3 * g];
      const Eigen::Vector3d nn = RA * Eigen::Vector3d(nrm[0], nrm[1], nrm[2]);
      for (int a = 0; a < 3; ++a) nrm[a] = static_cast<float>(nn[a]);
    }
  }
}

}  // namespace arapgs
