// The ARAP local step: the rotation that best maps rest edges onto current edges.
//
// Given S = sum_j w_j e_j e'_j^T (e rest edges, e' current edges), the
// rotation minimising sum_j w_j |e'_j - R e_j|^2 is R = V U^T for
// S = U Sigma V^T, with the reflection case fixed so that det R = +1.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace arapgs {

enum class RotationFit {
  Svd,        // exact, via a 3x3 SVD
  Iterative,  // Mueller et al. 2016, warm-started; always proper, faster
};

// Exact optimum via SVD; negates the singular vector of the smallest singular
// value when V U^T would be a reflection.
Eigen::Matrix3d fit_rotation_svd(const Eigen::Matrix3d& S);

// Mueller, Bender, Chentanez, Macklin 2016, "A Robust Method to Extract the
// Rotational Part of Deformations": maximises tr(R^T A) with A = S^T starting
// from `q` (updated in place). Stops after `max_iterations` or when the
// update angle falls below `angle_tolerance` radians.
void fit_rotation_iterative(const Eigen::Matrix3d& S, Eigen::Quaterniond& q, int max_iterations = 20,
                            double angle_tolerance = 1e-12);

}  // namespace arapgs
