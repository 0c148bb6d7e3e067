#include "deform/node_affine.hpp"

#include <Eigen/LU>

#include "deform/arap_solver.hpp"

namespace arapgs {

NodeAffineFit::NodeAffineFit(const ArapSolver& solver, double relative_regularisation) {
  const NodeGraph& g = solver.graph();
  const Vec3List& p = solver.rest();
  const int n = solver.node_count();
  inverse_.resize(n);
  lambda_.resize(n);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
    for (int e = g.offsets[i]; e < g.offsets[i + 1]; ++e) {
      const Eigen::Vector3d d = p[i] - p[g.neighbors[e]];
      B.noalias() += g.weights[e] * d * d.transpose();
    }
    const double lambda = relative_regularisation * B.trace() / 3.0 + 1e-300;
    lambda_[i] = lambda;
    inverse_[i] = (B + lambda * Eigen::Matrix3d::Identity()).inverse();
  }
}

void NodeAffineFit::fit(const ArapSolver& solver, std::vector<NodeMotion>& motions) const {
  const NodeGraph& g = solver.graph();
  const Vec3List& p = solver.rest();
  const Vec3List& q = solver.positions();
  const int n = solver.node_count();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix3d A = lambda_[i] * solver.rotations()[i];
    for (int e = g.offsets[i]; e < g.offsets[i + 1]; ++e) {
      const int j = g.neighbors[e];
      A.noalias() += g.weights[e] * (q[i] - q[j]) * (p[i] - p[j]).transpose();
    }
    motions[i].linear = A * inverse_[i];
  }
}

}  // namespace arapgs
