#include "formats/spz_axes.hpp"

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "deform/sh_rotation.hpp"

namespace arapgs::spz {
namespace {

// Each real SH basis function's degree in x, y and z modulo 2 (core/sh_basis.hpp's
// polynomials), bands 1-3 in the scene's order.
constexpr uint8_t kParity[15][3] = {
    {0, 1, 0}, {0, 0, 1}, {1, 0, 0},                                   // band 1: y, z, x
    {1, 1, 0}, {0, 1, 1}, {0, 0, 0}, {1, 0, 1}, {0, 0, 0},             // band 2
    {0, 1, 0}, {1, 1, 1}, {0, 1, 0}, {0, 0, 1}, {1, 0, 0}, {0, 0, 1}, {1, 0, 0},  // band 3
};

const char* const kNames[17] = {"UNSPECIFIED", "LDB", "RDB", "LUB", "RUB", "LDF", "RDF", "LUF", "RUF",
                                "LFD",         "RFD", "LFU", "RFU", "LBD", "RBD", "LBU", "RBU"};

// The reference's per-axis flip between two systems of the same family: the bits of
// (system - 1) say left/right (bit 0), the second axis (bit 1), the third (bit 2).
AxisChange flip_between(uint32_t from, uint32_t to) {
  AxisChange c;
  const uint32_t a = from - 1, b = to - 1;
  for (int i = 0; i < 3; ++i) c.flip[i] = (((a >> i) & 1u) == ((b >> i) & 1u)) ? 1.0f : -1.0f;
  return c;
}

}  // namespace

const char* coordinate_system_name(uint32_t system) { return system <= 16 ? kNames[system] : "?"; }

AxisChange change_to_rdf(uint32_t system) {
  if (system == 0) system = kRUB;  // the reference resolves "unspecified" to RUB
  if (system <= 8) return flip_between(system, kRDF);
  // Rotated family: the flip of the matching standard system, then the turn.
  AxisChange c = flip_between(system - 8, kRDF);
  c.turn = true;
  return c;
}

AxisChange change_rdf_to_rub() { return flip_between(kRDF, kRUB); }

float sh_flip_sign(int k, const float flip[3]) {
  float s = 1.0f;
  for (int a = 0; a < 3; ++a)
    if (kParity[k][a]) s *= flip[a];
  return s;
}

void change_axes(GaussianScene& scene, const AxisChange& change) {
  if (change.identity()) return;
  const int64_t n = scene.count;
  const float* f = change.flip;
  const float qf[3] = {f[1] * f[2], f[0] * f[2], f[0] * f[1]};
  const int m = scene.sh_rest_per_channel();
  float sign[15];
  for (int k = 0; k < m; ++k) sign[k] = sh_flip_sign(k, f);
  const float s = std::sqrt(0.5f);
  float* means = scene.means.data();
  float* rot = scene.rotations.data();
  float* rest = scene.f_rest.data();
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    float* p = means + i * 3;
    float x = p[0] * f[0], y = p[1] * f[1], z = p[2] * f[2];
    if (change.turn) {
      const float t = y;
      y = z;
      z = -t;
    }
    p[0] = x, p[1] = y, p[2] = z;
    float* q = rot + i * 4;  // w, x, y, z
    float qw = q[0], qx = q[1] * qf[0], qy = q[2] * qf[1], qz = q[3] * qf[2];
    if (change.turn) {
      // Left-multiplied by the quaternion of the turn (-90 degrees about x): (s, -s, 0, 0).
      const float w2 = s * (qw + qx), x2 = s * (qx - qw), y2 = s * (qy + qz), z2 = s * (qz - qy);
      qw = w2, qx = x2, qy = y2, qz = z2;
    }
    q[0] = qw, q[1] = qx, q[2] = qy, q[3] = qz;
    float* r = rest + i * 3 * m;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < m; ++k) r[c * m + k] *= sign[k];
  }
  if (change.turn && m > 0) {
    const double turn[9] = {1, 0, 0, 0, 0, 1, 0, -1, 0};  // row-major: (x, y, z) -> (x, z, -y)
    rotate_sh_rows(n, m, turn, true, rest);
  }
}

}  // namespace arapgs::spz
