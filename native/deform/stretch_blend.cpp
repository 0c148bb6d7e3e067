#include "deform/stretch_blend.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace arapgs {

double stretch_amount(const Eigen::Matrix3d& S) {
  const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S, Eigen::EigenvaluesOnly).eigenvalues();
  double amount = 0;
  for (int k = 0; k < 3; ++k) {
    if (!(lambda[k] > 0)) return std::numeric_limits<double>::infinity();
    amount = std::max(amount, std::abs(std::log(lambda[k])));
  }
  return amount;
}

namespace {
double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// One smoothing pass: S_i <- (S_i + mean_j S_j) / 2, the neighbours' mean weighted by the graph's
// edge weights (a node without neighbours keeps its S_i). Jacobi order: every node reads `S`,
// writes `next`, so the result does not depend on the thread count.
void average_over_neighbours(const NodeGraph& g, const std::vector<Eigen::Matrix3d>& S,
                             std::vector<Eigen::Matrix3d>& next) {
  const int n = static_cast<int>(S.size());
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    double total = 0;
    Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
    for (int e = g.offsets[i]; e < g.offsets[i + 1]; ++e) {
      total += g.weights[e];
      mean += g.weights[e] * S[g.neighbors[e]];
    }
    next[i] = total > 0 ? Eigen::Matrix3d(0.5 * (S[i] + mean / total)) : S[i];
  }
}

}  // namespace

void adapt_node_stretch(std::vector<NodeMotion>& motions, const NodeGraph& graph, const StretchRange& range) {
  const int64_t n = static_cast<int64_t>(motions.size());
  const double width = std::max(range.high - range.low, 1e-12);
  std::vector<Eigen::Matrix3d> stretch(motions.size());
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    const Eigen::Matrix3d RtF = motions[i].rotation.transpose() * motions[i].linear;
    stretch[i] = 0.5 * (RtF + RtF.transpose());
  }
  std::vector<Eigen::Matrix3d> scratch(motions.size());
  for (int p = 0; p < range.passes; ++p) {
    average_over_neighbours(graph, stretch, scratch);
    stretch.swap(scratch);
  }
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    NodeMotion& m = motions[i];
    const Eigen::Matrix3d& S = stretch[i];
    const double amount = stretch_amount(S);
    // A fold (an eigenvalue <= 0) is no stretch to follow: the node stays rigid.
    const double alpha = std::isfinite(amount) ? smoothstep((amount - range.low) / width) : 0.0;
    if (alpha <= 0) {
      m.stretch.setIdentity();
      m.stretched = false;
      m.linear = m.rotation;
      continue;
    }
    m.stretch = Eigen::Matrix3d::Identity() + alpha * (S - Eigen::Matrix3d::Identity());
    m.linear = m.rotation * m.stretch;
    m.stretched = true;
  }
}

}  // namespace arapgs
