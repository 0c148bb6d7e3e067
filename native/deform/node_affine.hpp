// Per-node linear maps for the affine interpolation mode.
//
// F_i = (sum_j w_ij e'_ij e_ij^T + lambda_i R_i)(sum_j w_ij e_ij e_ij^T + lambda_i I)^-1,
// the least-squares map of node i's edges regularised toward its ARAP rotation
// R_i, so that directions the neighbourhood does not span (the normal of a
// flat patch) keep the rotation instead of collapsing.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "deform/interpolation.hpp"

namespace arapgs {

class ArapSolver;

class NodeAffineFit {
 public:
  // Precomputes the regularised inverses from the rest configuration.
  explicit NodeAffineFit(const ArapSolver& solver, double relative_regularisation = 1e-2);

  // Sets motions[i].linear from the solver's current positions and rotations.
  void fit(const ArapSolver& solver, std::vector<NodeMotion>& motions) const;

 private:
  std::vector<Eigen::Matrix3d> inverse_;  // (B_i + lambda_i I)^-1
  std::vector<double> lambda_;
};

}  // namespace arapgs
