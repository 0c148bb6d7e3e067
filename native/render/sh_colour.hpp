// View-dependent colour from spherical harmonics, degree 0..3, and its derivatives.
//
// Basis order and signs are those of the standard 3DGS renderer (docs/conventions.md): basis[0] = C0,
// basis[1..3] = -C1 y, C1 z, -C1 x, then bands 2 and 3 (core/sh_basis.hpp). The colour of channel c is
//   sum_k basis_k(d) coef(c, k) + 0.5, clamped at 0,
// with d the unit direction from the camera centre to the Gaussian, coef(c, 0) = f_dc[c] and
// coef(c, k) = f_rest[c*M + k - 1] (channel-major, M coefficients per channel beyond band 0).
#pragma once

#include <Eigen/Core>

namespace arapgs {

constexpr int kMaxShCoeffs = 16;

inline int sh_coeff_count(int degree) { return (degree + 1) * (degree + 1); }

// basis (sh_coeff_count(degree),) of the unit direction d.
void sh_basis(const Eigen::Vector3d& d, int degree, double* basis);

// basis as above and d_basis (sh_coeff_count(degree), 3): derivatives with respect to the components of d,
// treating them as independent (the caller projects through the normalisation).
void sh_basis_with_gradient(const Eigen::Vector3d& d, int degree, double* basis, double (*d_basis)[3]);

// Colour of one Gaussian before the +0.5 and clamp: sum_k basis_k coef(c, k), for c = 0..2.
// `f_rest` has `rest_per_channel` coefficients per channel (its own layout); bands up to `degree` are used.
Eigen::Vector3d sh_colour_raw(const double* basis, int degree, const float* f_dc, const float* f_rest,
                              int rest_per_channel);

}  // namespace arapgs
