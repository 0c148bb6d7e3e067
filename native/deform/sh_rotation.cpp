#include "deform/sh_rotation.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <array>
#include <cmath>

namespace arapgs {

namespace {

constexpr double C1 = 0.4886025119029199;
constexpr double C2[5] = {1.0925484305920792, -1.0925484305920792, 0.31539156525252005, -1.0925484305920792,
                          0.5462742152960396};
constexpr double C3[7] = {-0.5900435899266435, 2.890611442640554, -0.4570457994644658, 0.3731763325901154,
                          -0.4570457994644658, 1.445305721320277, -0.5900435899266435};

void band2(const Eigen::Vector3d& d, double* y) {
  const double x = d.x(), yy = d.y(), z = d.z();
  y[0] = C2[0] * x * yy;
  y[1] = C2[1] * yy * z;
  y[2] = C2[2] * (2 * z * z - x * x - yy * yy);
  y[3] = C2[3] * x * z;
  y[4] = C2[4] * (x * x - yy * yy);
}

void band3(const Eigen::Vector3d& d, double* y) {
  const double x = d.x(), yy = d.y(), z = d.z();
  const double xx = x * x, y2 = yy * yy, zz = z * z;
  y[0] = C3[0] * yy * (3 * xx - y2);
  y[1] = C3[1] * x * yy * z;
  y[2] = C3[2] * yy * (4 * zz - xx - y2);
  y[3] = C3[3] * z * (2 * zz - 3 * xx - 3 * y2);
  y[4] = C3[4] * x * (4 * zz - xx - y2);
  y[5] = C3[5] * z * (xx - y2);
  y[6] = C3[6] * x * (xx - 3 * y2);
}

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

void sh_basis_rest(const Eigen::Vector3d& d, double out[15]) {
  out[0] = -C1 * d.y();
  out[1] = C1 * d.z();
  out[2] = -C1 * d.x();
  band2(d, out + 3);
  band3(d, out + 8);
}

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

}  // namespace arapgs
