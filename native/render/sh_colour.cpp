#include "render/sh_colour.hpp"

#include "core/sh_basis.hpp"

namespace arapgs {

void sh_basis(const Eigen::Vector3d& d, int degree, double* b) {
  b[0] = sh::kC0;
  if (degree < 1) return;
  const sh::Direction t(d);
  sh::band1(t, b + 1);
  if (degree < 2) return;
  sh::band2(t, b + 4);
  if (degree < 3) return;
  sh::band3(t, b + 9);
}

void sh_basis_with_gradient(const Eigen::Vector3d& d, int degree, double* b, double (*g)[3]) {
  using sh::kC1, sh::kC2, sh::kC3;  // the polynomials below are the derivatives of those in core/sh_basis.hpp
  sh_basis(d, degree, b);
  const double x = d.x(), y = d.y(), z = d.z();
  auto set = [g](int k, double gx, double gy, double gz) {
    g[k][0] = gx;
    g[k][1] = gy;
    g[k][2] = gz;
  };
  set(0, 0, 0, 0);
  if (degree < 1) return;
  set(1, 0, -kC1, 0);
  set(2, 0, 0, kC1);
  set(3, -kC1, 0, 0);
  if (degree < 2) return;
  const double xx = x * x, yy = y * y, zz = z * z;
  set(4, kC2[0] * y, kC2[0] * x, 0);
  set(5, 0, kC2[1] * z, kC2[1] * y);
  set(6, -2 * kC2[2] * x, -2 * kC2[2] * y, 4 * kC2[2] * z);
  set(7, kC2[3] * z, 0, kC2[3] * x);
  set(8, 2 * kC2[4] * x, -2 * kC2[4] * y, 0);
  if (degree < 3) return;
  set(9, kC3[0] * 6 * x * y, kC3[0] * (3 * xx - 3 * yy), 0);
  set(10, kC3[1] * y * z, kC3[1] * x * z, kC3[1] * x * y);
  set(11, kC3[2] * (-2 * x * y), kC3[2] * (4 * zz - xx - 3 * yy), kC3[2] * 8 * y * z);
  set(12, kC3[3] * (-6 * x * z), kC3[3] * (-6 * y * z), kC3[3] * (6 * zz - 3 * xx - 3 * yy));
  set(13, kC3[4] * (4 * zz - 3 * xx - yy), kC3[4] * (-2 * x * y), kC3[4] * 8 * x * z);
  set(14, kC3[5] * 2 * x * z, kC3[5] * (-2 * y * z), kC3[5] * (xx - yy));
  set(15, kC3[6] * (3 * xx - 3 * yy), kC3[6] * (-6 * x * y), 0);
}

Eigen::Vector3d sh_colour_raw(const double* basis, int degree, const float* f_dc, const float* f_rest,
                              int rest_per_channel) {
  const int used = sh_coeff_count(degree) - 1;
  Eigen::Vector3d c;
  for (int ch = 0; ch < 3; ++ch) {
    double v = basis[0] * f_dc[ch];
    const float* rest = f_rest + ch * rest_per_channel;
    for (int k = 0; k < used; ++k) v += basis[k + 1] * rest[k];
    c[ch] = v;
  }
  return c;
}

}  // namespace arapgs
