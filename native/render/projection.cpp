#include "render/projection.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace arapgs {

ProjectionCamera make_projection_camera(const Camera& camera) {
  ProjectionCamera c;
  c.R = camera.R_wc;
  c.t = camera.t_wc;
  c.centre = camera.center();
  c.fx = camera.fx;
  c.fy = camera.fy;
  c.cx = camera.cx;
  c.cy = camera.cy;
  c.width = camera.width;
  c.height = camera.height;
  c.orthographic = camera.orthographic;
  c.view_axis = camera.view_axis().normalized();
  const double tan_half_x = 0.5 * camera.width / camera.fx;
  const double tan_half_y = 0.5 * camera.height / camera.fy;
  const double margin = raster::kFovClamp - 1.0;
  c.lim_x_pos = (camera.width - camera.cx) / camera.fx + margin * tan_half_x;
  c.lim_x_neg = camera.cx / camera.fx + margin * tan_half_x;
  c.lim_y_pos = (camera.height - camera.cy) / camera.fy + margin * tan_half_y;
  c.lim_y_neg = camera.cy / camera.fy + margin * tan_half_y;
  return c;
}

TileGrid make_tile_grid(int width, int height, const PixelRect& rect) {
  TileGrid g;
  g.tiles_x = (width + raster::kTile - 1) / raster::kTile;
  g.tiles_y = (height + raster::kTile - 1) / raster::kTile;
  g.rect = rect;
  g.tx0 = rect.x0 / raster::kTile;
  g.ty0 = rect.y0 / raster::kTile;
  g.tx1 = (rect.x1 + raster::kTile - 1) / raster::kTile;
  g.ty1 = (rect.y1 + raster::kTile - 1) / raster::kTile;
  return g;
}

Eigen::Vector3d view_direction(const Eigen::Vector3d& mean, const ProjectionCamera& cam) {
  return cam.orthographic ? cam.view_axis : (mean - cam.centre).normalized();
}

double sigmoid(double logit) { return 1.0 / (1.0 + std::exp(-float(logit))); }

GaussianParams gaussian_params(const SplatSource& s, int64_t r) {
  const int64_t i = s.row(r);
  GaussianParams p;
  const float* m = s.means + 3 * i;
  const float* ls = s.log_scales + 3 * i;
  const float* q = s.rotations + 4 * i;
  p.mean = {m[0], m[1], m[2]};
  p.log_scale = {ls[0], ls[1], ls[2]};
  p.quat = {q[0], q[1], q[2], q[3]};
  p.logit = s.opacity[i];
  p.f_dc = s.f_dc + 3 * i;
  p.rest_per_channel = s.rest_per_channel();
  p.f_rest = s.f_rest ? s.f_rest + 3 * p.rest_per_channel * i : nullptr;
  return p;
}

Eigen::Matrix3d quaternion_matrix(const Eigen::Vector4d& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Eigen::Matrix3d R;
  R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
       2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
       2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return R;
}

namespace {

// The Jacobian of (fx x/z, fy y/z) with x/z and y/z clamped to the camera's limits; of (fx x, fy y) for
// an orthographic camera, which is constant (nothing to clamp: no ray is oblique).
void projection_jacobian(const ProjectionCamera& cam, SplatGeometry& g) {
  if (cam.orthographic) {
    g.clamped_x = g.clamped_y = false;
    g.J << cam.fx, 0, 0,
           0, cam.fy, 0;
    return;
  }
  const double z = g.t.z();
  const double xz = g.t.x() / z, yz = g.t.y() / z;
  const double cxz = std::clamp(xz, -cam.lim_x_neg, cam.lim_x_pos);
  const double cyz = std::clamp(yz, -cam.lim_y_neg, cam.lim_y_pos);
  g.clamped_x = cxz != xz;
  g.clamped_y = cyz != yz;
  g.J << cam.fx / z, 0, -cam.fx * cxz / z,
         0, cam.fy / z, -cam.fy * cyz / z;
}

}  // namespace

bool project_geometry(const GaussianParams& p, const ProjectionCamera& cam, SplatGeometry& g) {
  g.t = cam.R * p.mean + cam.t;
  if (!(g.t.z() > raster::kNearZ) || !g.t.allFinite()) return false;
  g.quat_norm = p.quat.norm();
  if (!(g.quat_norm > 0) || !std::isfinite(g.quat_norm)) return false;
  g.q = p.quat / g.quat_norm;
  g.rotation = quaternion_matrix(g.q);
  // float exp of float inputs: relative error ~1e-7, a quarter of the cost of the double one
  g.scale = {std::exp(float(p.log_scale.x())), std::exp(float(p.log_scale.y())), std::exp(float(p.log_scale.z()))};
  const Eigen::Matrix3d M = cam.R * g.rotation * g.scale.asDiagonal();
  g.cov_cam = M * M.transpose();
  projection_jacobian(cam, g);
  g.cov2d = g.J * g.cov_cam * g.J.transpose();
  g.cov2d(0, 0) += raster::kDilation;
  g.cov2d(1, 1) += raster::kDilation;
  g.det = g.cov2d(0, 0) * g.cov2d(1, 1) - g.cov2d(0, 1) * g.cov2d(0, 1);
  if (!(g.det > 0) || !std::isfinite(g.det)) return false;
  g.conic << g.cov2d(1, 1) / g.det, -g.cov2d(0, 1) / g.det,
             -g.cov2d(0, 1) / g.det, g.cov2d(0, 0) / g.det;
  if (cam.orthographic)
    g.uv = {cam.fx * g.t.x() + cam.cx, cam.fy * g.t.y() + cam.cy};
  else
    g.uv = {cam.fx * g.t.x() / g.t.z() + cam.cx, cam.fy * g.t.y() / g.t.z() + cam.cy};
  return g.uv.allFinite() && std::isfinite(p.logit);
}

}  // namespace arapgs
