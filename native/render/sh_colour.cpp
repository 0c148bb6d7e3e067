#include "render/sh_colour.hpp"

namespace arapgs {

namespace {

constexpr double C0 = 0.28209479177387814;
constexpr double C1 = 0.4886025119029199;
constexpr double C2[5] = {1.0925484305920792, -1.0925484305920792, 0.31539156525252005, -1.0925484305920792,
                          0.5462742152960396};
constexpr double C3[7] = {-0.5900435899266435, 2.890611442640554,  -0.4570457994644658, 0.3731763325901154,
                          -0.4570457994644658, 1.445305721320277, -0.5900435899266435};

}  // namespace

void sh_basis(const Eigen::Vector3d& d, int degree, double* b) {
  const double x = d.x(), y = d.y(), z = d.z();
  b[0] = C0;
  if (degree < 1) return;
  b[1] = -C1 * y;
  b[2] = C1 * z;
  b[3] = -C1 * x;
  if (degree < 2) return;
  const double xx = x * x, yy = y * y, zz = z * z;
  b[4] = C2[0] * x * y;
  b[5] = C2[1] * y * z;
  b[6] = C2[2] * (2 * zz - xx - yy);
  b[7] = C2[3] * x * z;
  b[8] = C2[4] * (xx - yy);
  if (degree < 3) return;
  b[9] = C3[0] * y * (3 * xx - yy);
  b[10] = C3[1] * x * y * z;
  b[11] = C3[2] * y * (4 * zz - xx - yy);
  b[12] = C3[3] * z * (2 * zz - 3 * xx - 3 * yy);
  b[13] = C3[4] * x * (4 * zz - xx - yy);
  b[14] = C3[5] * z * (xx - yy);
  b[15] = C3[6] * x * (xx - 3 * yy);
}

void sh_basis_with_gradient(const Eigen::Vector3d& d, int degree, double* b, double (*g)[3]) {
  sh_basis(d, degree, b);
  const double x = d.x(), y = d.y(), z = d.z();
  auto set = [g](int k, double gx, double gy, double gz) {
    g[k][0] = gx;
    g[k][1] = gy;
    g[k][2] = gz;
  };
  set(0, 0, 0, 0);
  if (degree < 1) return;
  set(1, 0, -C1, 0);
  set(2, 0, 0, C1);
  set(3, -C1, 0, 0);
  if (degree < 2) return;
  const double xx = x * x, yy = y * y, zz = z * z;
  set(4, C2[0] * y, C2[0] * x, 0);
  set(5, 0, C2[1] * z, C2[1] * y);
  set(6, -2 * C2[2] * x, -2 * C2[2] * y, 4 * C2[2] * z);
  set(7, C2[3] * z, 0, C2[3] * x);
  set(8, 2 * C2[4] * x, -2 * C2[4] * y, 0);
  if (degree < 3) return;
  set(9, C3[0] * 6 * x * y, C3[0] * (3 * xx - 3 * yy), 0);
  set(10, C3[1] * y * z, C3[1] * x * z, C3[1] * x * y);
  set(11, C3[2] * (-2 * x * y), C3[2] * (4 * zz - xx - 3 * yy), C3[2] * 8 * y * z);
  set(12, C3[3] * (-6 * x * z), C3[3] * (-6 * y * z), C3[3] * (6 * zz - 3 * xx - 3 * yy));
  set(13, C3[4] * (4 * zz - 3 * xx - yy), C3[4] * (-2 * x * y), C3[4] * 8 * x * z);
  set(14, C3[5] * 2 * x * z, C3[5] * (-2 * y * z), C3[5] * (xx - yy));
  set(15, C3[6] * (3 * xx - 3 * yy), C3[6] * (-6 * x * y), 0);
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
