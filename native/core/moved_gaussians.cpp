#include "core/moved_gaussians.hpp"

#include <Eigen/Core>

namespace arapgs {

namespace {

Eigen::Vector3d mean_of(const GaussianScene& s, int64_t i) {
  return {s.means[3 * i], s.means[3 * i + 1], s.means[3 * i + 2]};
}

}  // namespace

double default_move_threshold(const GaussianScene& original) {
  if (original.count == 0) return 0;
  Eigen::Vector3d lo = mean_of(original, 0), hi = lo;
  for (int64_t i = 0; i < original.count; ++i) {
    const Eigen::Vector3d p = mean_of(original, i);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return 1e-3 * (hi - lo).norm();
}

std::vector<int64_t> moved_rows(const GaussianScene& original, const GaussianScene& deformed, double threshold) {
  if (threshold < 0) threshold = default_move_threshold(original);
  std::vector<int64_t> rows;
  for (int64_t i = 0; i < original.count; ++i)
    if ((mean_of(deformed, i) - mean_of(original, i)).norm() > threshold) rows.push_back(i);
  return rows;
}

}  // namespace arapgs
