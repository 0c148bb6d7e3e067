// The real spherical-harmonic basis of the 3DGS renderer, bands 0..3: its constants and polynomials.
//
// Order and signs are those of the graphdeco rasterizer (docs/conventions.md): band 0 is C0, band 1 is
// (-C1 y, C1 z, -C1 x), then bands 2 and 3 below. Both users evaluate it here, so that the colour of a
// Gaussian (render/sh_colour) and the rotation of its coefficients (deform/sh_rotation) can never
// disagree on the basis.
#pragma once

#include <Eigen/Core>

namespace arapgs::sh {

constexpr double kC0 = 0.28209479177387814;
constexpr double kC1 = 0.4886025119029199;
constexpr double kC2[5] = {1.0925484305920792, -1.0925484305920792, 0.31539156525252005, -1.0925484305920792,
                           0.5462742152960396};
constexpr double kC3[7] = {-0.5900435899266435, 2.890611442640554,  -0.4570457994644658, 0.3731763325901154,
                           -0.4570457994644658, 1.445305721320277, -0.5900435899266435};

// A direction's components and their squares. A caller evaluating several bands makes one and passes
// it to each, so the squares are computed once; that also fixes how the compiler may fuse them into
// the bands' sums (x86-64-v3 has FMA), which keeps a caller's values the same bit for bit however its
// bands are arranged.
struct Direction {
  double x, y, z, xx, yy, zz;
  explicit Direction(const Eigen::Vector3d& d)
      : x(d.x()), y(d.y()), z(d.z()), xx(d.x() * d.x()), yy(d.y() * d.y()), zz(d.z() * d.z()) {}
};

// Band 1 (3 values).
inline void band1(const Direction& d, double* b) {
  b[0] = -kC1 * d.y;
  b[1] = kC1 * d.z;
  b[2] = -kC1 * d.x;
}

// Band 2 (5 values).
inline void band2(const Direction& d, double* b) {
  b[0] = kC2[0] * d.x * d.y;
  b[1] = kC2[1] * d.y * d.z;
  b[2] = kC2[2] * (2 * d.zz - d.xx - d.yy);
  b[3] = kC2[3] * d.x * d.z;
  b[4] = kC2[4] * (d.xx - d.yy);
}

// Band 3 (7 values).
inline void band3(const Direction& d, double* b) {
  b[0] = kC3[0] * d.y * (3 * d.xx - d.yy);
  b[1] = kC3[1] * d.x * d.y * d.z;
  b[2] = kC3[2] * d.y * (4 * d.zz - d.xx - d.yy);
  b[3] = kC3[3] * d.z * (2 * d.zz - 3 * d.xx - 3 * d.yy);
  b[4] = kC3[4] * d.x * (4 * d.zz - d.xx - d.yy);
  b[5] = kC3[5] * d.z * (d.xx - d.yy);
  b[6] = kC3[6] * d.x * (d.xx - 3 * d.yy);
}

}  // namespace arapgs::sh
