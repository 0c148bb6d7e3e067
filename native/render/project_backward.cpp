#include "render/project_backward.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "render/projection.hpp"
#include "render/sh_colour.hpp"

namespace arapgs {

namespace {

using Eigen::Matrix2d;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::Vector4d;

// A splat's 2D gradient summed over its tiles, in the order of its tile rectangle.
struct Grad2D {
  double u = 0, v = 0;           // d/d(pixel centre)
  double A = 0, B = 0, C = 0;    // d/d(conic entries)
  double opacity = 0;
  Vector3d rgb = Vector3d::Zero();
};

Grad2D sum_entries(const RenderWorkspace& ws, int64_t row) {
  Grad2D g;
  const ProjectedSplat& s = ws.splats[row];
  const uint32_t rank = ws.bins.depth_rank[row];
  const SplatGrad2D* slot = ws.entry_grads.data() + ws.bins.entry_offset[row];
  for (int ty = s.tile_y0; ty < s.tile_y1; ++ty)
    for (int tx = s.tile_x0; tx < s.tile_x1; ++tx, ++slot) {
      if (rank >= ws.tile_visited_rank[local_tile(ws.grid, tx, ty)]) continue;  // behind every pixel's last splat
      g.u += slot->mean[0], g.v += slot->mean[1];
      g.A += slot->conic[0], g.B += slot->conic[1], g.C += slot->conic[2];
      g.opacity += slot->opacity;
      g.rgb += Vector3d(slot->rgb[0], slot->rgb[1], slot->rgb[2]);
    }
  return g;
}

// Gradients with respect to one Gaussian's parameters, in double.
struct ParamGrad {
  Vector3d mean = Vector3d::Zero();
  Vector3d log_scale = Vector3d::Zero();
  Vector4d quat = Vector4d::Zero();
  double logit = 0;
  double f_dc[3] = {0, 0, 0};
  double f_rest[3 * (kMaxShCoeffs - 1)];  // colour_backward writes the source's 3M entries
};

// Colour: SH coefficients and, through the view direction, the mean (a pinhole's only: an orthographic
// camera sees every Gaussian along its fixed axis, so the colour does not depend on the mean).
void colour_backward(const GaussianParams& p, const ProjectionCamera& cam, int degree, const Vector3d& v_rgb,
                     ParamGrad& out) {
  double basis[kMaxShCoeffs], d_basis[kMaxShCoeffs][3];
  const Vector3d ray = p.mean - cam.centre;
  const double len = ray.norm();
  const Vector3d dir = cam.orthographic ? cam.view_axis : Vector3d(ray / len);
  sh_basis_with_gradient(dir, degree, basis, d_basis);
  const Vector3d raw = sh_colour_raw(basis, degree, p.f_dc, p.f_rest, p.rest_per_channel);
  const int used = sh_coeff_count(degree);
  Vector3d v_dir = Vector3d::Zero();
  for (int ch = 0; ch < 3; ++ch) {
    const double v = raw[ch] + 0.5 < 0 ? 0.0 : v_rgb[ch];  // clamped at 0: no gradient
    out.f_dc[ch] = basis[0] * v;
    double* rest = out.f_rest + ch * p.rest_per_channel;
    for (int k = 1; k < used; ++k) rest[k - 1] = basis[k] * v;
    for (int k = used - 1; k < p.rest_per_channel; ++k) rest[k] = 0;  // bands above the render's degree
    for (int k = 1; k < used; ++k) {
      const double coef = p.f_rest[ch * p.rest_per_channel + k - 1] * v;
      v_dir += coef * Vector3d(d_basis[k][0], d_basis[k][1], d_basis[k][2]);
    }
  }
  if (!cam.orthographic) out.mean += (v_dir - dir * dir.dot(v_dir)) / len;
}

// d/dJ of the clamped Jacobian -> d/dt (true derivative: no gradient through x/z where it is clamped).
Vector3d jacobian_backward(const SplatGeometry& g, const ProjectionCamera& cam, const Eigen::Matrix<double, 2, 3>& vJ) {
  const double tx = g.t.x(), ty = g.t.y(), tz = g.t.z();
  const double cxz = -g.J(0, 2) * tz / cam.fx, cyz = -g.J(1, 2) * tz / cam.fy;  // clamped x/z, y/z
  const double dcx_dtx = g.clamped_x ? 0 : 1 / tz, dcx_dtz = g.clamped_x ? 0 : -tx / (tz * tz);
  const double dcy_dty = g.clamped_y ? 0 : 1 / tz, dcy_dtz = g.clamped_y ? 0 : -ty / (tz * tz);
  Vector3d v_t;
  v_t.x() = vJ(0, 2) * (-cam.fx / tz) * dcx_dtx;
  v_t.y() = vJ(1, 2) * (-cam.fy / tz) * dcy_dty;
  v_t.z() = vJ(0, 0) * (-cam.fx / (tz * tz)) + vJ(1, 1) * (-cam.fy / (tz * tz)) +
            vJ(0, 2) * (cam.fx * cxz / (tz * tz) - cam.fx / tz * dcx_dtz) +
            vJ(1, 2) * (cam.fy * cyz / (tz * tz) - cam.fy / tz * dcy_dtz);
  return v_t;
}

// d/d(unit quaternion) of sum(v_R .* R(q)), then through q / |q| to the stored quaternion.
Vector4d quaternion_backward(const SplatGeometry& g, const Matrix3d& v_R) {
  const double w = g.q[0], x = g.q[1], y = g.q[2], z = g.q[3];
  Matrix3d dw, dx, dy, dz;
  dw << 0, -z, y, z, 0, -x, -y, x, 0;
  dx << 0, y, z, y, -2 * x, -w, z, w, -2 * x;
  dy << -2 * y, x, w, x, 0, z, -w, z, -2 * y;
  dz << -2 * z, -w, x, w, -2 * z, y, x, y, 0;
  const Vector4d v_unit = 2.0 * Vector4d((v_R.array() * dw.array()).sum(), (v_R.array() * dx.array()).sum(),
                                         (v_R.array() * dy.array()).sum(), (v_R.array() * dz.array()).sum());
  return (v_unit - g.q * g.q.dot(v_unit)) / g.quat_norm;
}

// d/dt of the pixel centre: (fx x/z + cx, fy y/z + cy) for a pinhole, (fx x + cx, fy y + cy) orthographic.
Vector3d centre_backward(const SplatGeometry& g, const ProjectionCamera& cam, const Grad2D& v2) {
  if (cam.orthographic) return Vector3d(v2.u * cam.fx, v2.v * cam.fy, 0);
  const double tz = g.t.z();
  return Vector3d(v2.u * cam.fx / tz, v2.v * cam.fy / tz,
                  -v2.u * cam.fx * g.t.x() / (tz * tz) - v2.v * cam.fy * g.t.y() / (tz * tz));
}

// Geometry: pixel centre and conic -> mean, log-scales, quaternion.
void geometry_backward(const SplatGeometry& g, const ProjectionCamera& cam, const Grad2D& v2, ParamGrad& out) {
  Vector3d v_t = centre_backward(g, cam, v2);
  Matrix2d G;
  G << v2.A, 0.5 * v2.B, 0.5 * v2.B, v2.C;
  const Matrix2d V = -g.conic * G * g.conic;  // d/d(cov2d)
  const Matrix3d v_cov_cam = g.J.transpose() * V * g.J;
  if (!cam.orthographic) {  // an orthographic J is constant: no gradient through it
    const Eigen::Matrix<double, 2, 3> v_J = 2.0 * V * g.J * g.cov_cam;
    v_t += jacobian_backward(g, cam, v_J);
  }
  out.mean += cam.R.transpose() * v_t;
  const Matrix3d v_cov = cam.R.transpose() * v_cov_cam * cam.R;  // world covariance
  const Matrix3d M = g.rotation * g.scale.asDiagonal();
  const Matrix3d v_M = 2.0 * v_cov * M;
  const Matrix3d v_R = v_M * g.scale.asDiagonal();
  const Vector3d v_scale = (v_M.array() * g.rotation.array()).colwise().sum().transpose();
  out.log_scale = v_scale.cwiseProduct(g.scale);
  out.quat = quaternion_backward(g, v_R);
}

// A culled row: zero gradients.
void write_zero_row(int64_t r, int rest_width, const SplatGradients& out) {
  auto zero = [r](float* dst, int n) {
    if (dst) std::fill(dst + r * n, dst + (r + 1) * n, 0.f);
  };
  zero(out.v_means, 3);
  zero(out.v_log_scales, 3);
  zero(out.v_rotations, 4);
  zero(out.v_opacity, 1);
  zero(out.v_f_dc, 3);
  zero(out.v_f_rest, rest_width);
}

void write_row(const ParamGrad& g, int64_t r, int rest_width, const SplatGradients& out) {
  auto put = [r](float* dst, const double* src, int n) {
    if (dst)
      for (int i = 0; i < n; ++i) dst[r * n + i] = float(src[i]);
  };
  put(out.v_means, g.mean.data(), 3);
  put(out.v_log_scales, g.log_scale.data(), 3);
  put(out.v_rotations, g.quat.data(), 4);
  put(out.v_opacity, &g.logit, 1);
  put(out.v_f_dc, g.f_dc, 3);
  put(out.v_f_rest, g.f_rest, rest_width);
}

ParamGrad row_backward(const RenderWorkspace& ws, const SplatSource& src, int64_t r, int64_t row) {
  ParamGrad out;
  const GaussianParams p = gaussian_params(src, r);
  SplatGeometry g;
  project_geometry(p, ws.camera, g);  // succeeded in the forward pass: the row was binned
  const Grad2D v2 = sum_entries(ws, row);
  const double o = sigmoid(p.logit);
  out.logit = v2.opacity * o * (1 - o);
  colour_backward(p, ws.camera, std::min(src.sh_degree, ws.sh_degree_cap), v2.rgb, out);
  geometry_backward(g, ws.camera, v2, out);
  return out;
}

}  // namespace

void project_backward(const RenderWorkspace& ws, const SplatGradients* grads) {
  for (size_t s = 0; s < ws.set.sources.size(); ++s) {
    const SplatSource& src = ws.set.sources[s];
    const SplatGradients& out = grads[s];
    if (!out.any()) continue;
    const int64_t offset = ws.set.offsets[s];
    const int rest_width = 3 * src.rest_per_channel();
#pragma omp parallel for num_threads(ws.threads) schedule(dynamic, 256)
    for (int64_t r = 0; r < src.count; ++r) {
      const int64_t row = offset + r;
      if (ws.tiles_touched[row])
        write_row(row_backward(ws, src, r, row), r, rest_width, out);
      else
        write_zero_row(r, rest_width, out);
    }
  }
}

}  // namespace arapgs
