// Rotating spherical-harmonic colour coefficients with their Gaussian.
//
// Colour is evaluated from the world-space view direction d, so a Gaussian
// rotated by R must satisfy colour'(R d) = colour(d). Band 1 (3DGS basis:
// -C1 y, C1 z, -C1 x) transforms as s' = P R P^T s. Bands 2 and 3 use exact
// sampling: with 2l+1 fixed directions d_j, A_jk = Y_k(d_j) and
// B_jk = Y_k(R^T d_j), s' = A^-1 B s (A^-1 precomputed once per band); Y_k is the
// basis of core/sh_basis.hpp, the one the renderer evaluates.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace arapgs {

// Rotates the SH of one Gaussian in place: `coeffs` holds 3 channels of
// `per_channel` coefficients (channel-major, coeffs[c * per_channel + k]),
// per_channel = 3, 8 or 15 for degree 1, 2, 3 (0: nothing to do).
void rotate_sh(const Eigen::Matrix3d& R, int per_channel, float* coeffs);

// Rotates the SH of `count` Gaussians in place: row i of `coeffs` (3 * per_channel coefficients, laid
// out as above) by `rotations[i]`, or every row by `rotations[0]` when `one_rotation`; each rotation is
// 9 doubles, row-major. Rows are independent, so they are split across OpenMP threads.
void rotate_sh_rows(int64_t count, int per_channel, const double* rotations, bool one_rotation, float* coeffs);

}  // namespace arapgs
