// Rotating spherical-harmonic colour coefficients with their Gaussian.
//
// Colour is evaluated from the world-space view direction d, so a Gaussian
// rotated by R must satisfy colour'(R d) = colour(d). Band 1 (3DGS basis:
// -C1 y, C1 z, -C1 x) transforms as s' = P R P^T s. Bands 2 and 3 use exact
// sampling: with 2l+1 fixed directions d_j, A_jk = Y_k(d_j) and
// B_jk = Y_k(R^T d_j), s' = A^-1 B s (A^-1 precomputed once per band).
#pragma once

#include <Eigen/Core>

namespace arapgs {

// The 3DGS real SH basis of bands 1..3 (15 values, band-major, 3DGS signs)
// at the unit direction d.
void sh_basis_rest(const Eigen::Vector3d& d, double out[15]);

// Rotates the SH of one Gaussian in place: `coeffs` holds 3 channels of
// `per_channel` coefficients (channel-major, coeffs[c * per_channel + k]),
// per_channel = 3, 8 or 15 for degree 1, 2, 3 (0: nothing to do).
void rotate_sh(const Eigen::Matrix3d& R, int per_channel, float* coeffs);

}  // namespace arapgs
