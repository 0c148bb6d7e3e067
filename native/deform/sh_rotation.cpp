#include "deform/sh_rotation.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <array>
#include <cmath>

#include "core/sh_basis.hpp"

namespace arapgs {

namespace {

// The bands the samplers evaluate, at one direction each.
void band2(const Eigen::Vector3d& d, double* y) { sh::band2(sh::Direction(d), y); }
void band3(const Eigen::Vector3d& d, double* y) { sh::band3(sh::Direction(d), y); }

// Fixed sample directions per band and the inverse of their basis matrix.
template <int N>
struct BandSampler {
  std::array<Eigen::Vector3d, N> dirs;
  Eigen::Matrix<double, N, N> a_inv;
};

template <int N, class Basis>
Eigen::Matrix<double, N, N> basis_matrix(Basis basis, const std::array<Eigen::Vector3d, N>& dirs) {
  Eigen::Matrix<double, N, N> A;
  for (int j = 0; j < N; ++j) {
    double y[N];
    basis(dirs[j], y);
    for (int k = 0; k < N; ++k) A(j, k) = y[k];
  }
  return A;
}

// Picks, among deterministic pseudo-random direction sets, the one whose basis
// matrix is best conditioned (symmetric sets can be singular for a band).
template <int N, class Basis>
BandSampler<N> make_sampler(Basis basis, uint64_t seed) {
  BandSampler<N> best;
  double best_cond = INFINITY;
  uint64_t state = seed;
  auto uniform = [&state]() {  // SplitMix64 -> [0, 1)
    uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  for (int trial = 0; trial < 200; ++trial) {
    std::array<Eigen::Vector3d, N> dirs;
    for (int j = 0; j < N; ++j) {
      const double z = 2 * uniform() - 1, phi = 2 * M_PI * uniform(), r = std::sqrt(std::max(0.0, 1 - z * z));
      dirs[j] = Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
    }
    const Eigen::Matrix<double, N, N> A = basis_matrix<N>(basis, dirs);
    const auto sv = Eigen::JacobiSVD<Eigen::Matrix<double, N, N>>(A).singularValues();
    const double cond = sv[0] / sv[N - 1];
    if (cond < best_cond) {
      best_cond = cond;
      best.dirs = dirs;
      best.a_inv = A.inverse();
    }
  }
  return best;
}

const BandSampler<5>& sampler2() {
  static const BandSampler<5> s = make_sampler<5>(band2, 1);
  return s;
}
const BandSampler<7>& sampler3() {
  static const BandSampler<7> s = make_sampler<7>(band3, 2);
  return s;
}

// s'_c = A^-1 (B s_c) for the three channels of one band: B s_c is the
// original band evaluated at the rotated sample directions R^T d_j.
template <int N, class Basis>
void rotate_band(const BandSampler<N>& smp, Basis basis, const Eigen::Matrix3d& R, int per_channel, int offset,
                 float* coeffs) {
  double t[3][N], s[3][N];
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < N; ++k) s[c][k] = coeffs[c * per_channel + offset + k];
  for (int j = 0; j < N; ++j) {
    double y[N];
    basis(R.transpose() * smp.dirs[j], y);
    for (int c = 0; c < 3; ++c) {
      double acc = 0;
      for (int k = 0; k < N; ++k) acc += y[k] * s[c][k];
      t[c][j] = acc;
    }
  }
  for (int c = 0; c < 3; ++c) {
    float* out = coeffs + c * per_channel + offset;
    for (int k = 0; k < N; ++k) {
      double acc = 0;
      for (int j = 0; j < N; ++j) acc += smp.a_inv(k, j) * t[c][j];
      out[k] = static_cast<float>(acc);
    }
  }
}

}  // namespace

void rotate_sh(const Eigen::Matrix3d& R, int per_channel, float* coeffs) {
  if (per_channel <= 0) return;
  // Band 1: the basis is (-y, z, -x) up to C1, i.e. s = P v with P a signed permutation.
  Eigen::Matrix3d P;
  P << 0, -1, 0, 0, 0, 1, -1, 0, 0;
  const Eigen::Matrix3d M1 = P * R * P.transpose();
  for (int c = 0; c < 3; ++c) {
    float* s = coeffs + c * per_channel;
    const Eigen::Vector3d v(s[0], s[1], s[2]);
    const Eigen::Vector3d r = M1 * v;
    s[0] = static_cast<float>(r[0]);
    s[1] = static_cast<float>(r[1]);
    s[2] = static_cast<float>(r[2]);
  }
  if (per_channel >= 8) rotate_band<5>(sampler2(), band2, R, per_channel, 3, coeffs);
  if (per_channel >= 15) rotate_band<7>(sampler3(), band3, R, per_channel, 8, coeffs);
}

void rotate_sh_rows(int64_t count, int per_channel, const double* rotations, bool one_rotation, float* coeffs) {
  const int64_t width = 3 * int64_t(per_channel);
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < count; ++i) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(rotations + (one_rotation ? 0 : 9 * i));
    rotate_sh(R, per_channel, coeffs + i * width);
  }
}

}  // namespace arapgs
