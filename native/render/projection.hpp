// EWA projection of one 3D Gaussian to the image plane, as the standard 3DGS rasterizer does it,
// computed in double. The forward pass keeps only its float results (ProjectedSplat); the backward
// pass recomputes these intermediate values per visible Gaussian instead of storing them.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "camera/camera.hpp"
#include "render/render_options.hpp"
#include "render/splat_source.hpp"

namespace arapgs {

// A Camera with what the projection derives from it once per render.
struct ProjectionCamera {
  Eigen::Matrix3d R;       // world-to-camera rotation
  Eigen::Vector3d t;       // world-to-camera translation
  Eigen::Vector3d centre;  // camera centre, world
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // Orthographic: uv = (fx x + cx, fy y + cy), the Jacobian is the constant [[fx, 0, 0], [0, fy, 0]] (no
  // clamp), and every Gaussian's SH is evaluated along `view_axis` (all rays are parallel).
  bool orthographic = false;
  Eigen::Vector3d view_axis = Eigen::Vector3d::UnitZ();  // the camera's +z in world coordinates, unit
  // Pinhole only: x/z is clamped to [-lim_x_neg, lim_x_pos] before it enters the Jacobian (y/z
  // likewise): the graphdeco limit 1.3 tan(fov/2), generalised to an off-centre principal point as gsplat
  // does ((W - cx)/fx + 0.3 tan(fovx/2) on the right, cx/fx + 0.3 tan(fovx/2) on the left).
  double lim_x_neg = 0, lim_x_pos = 0, lim_y_neg = 0, lim_y_pos = 0;
  int width = 0, height = 0;
};

ProjectionCamera make_projection_camera(const Camera& camera);

// The tiles of one render: the grid covers the whole camera image (tile (0, 0) starts at pixel (0, 0)),
// so a sub-rectangle render composites exactly what the whole render does in those pixels.
struct TileGrid {
  int tiles_x = 0, tiles_y = 0;      // tiles of the whole image
  int tx0 = 0, ty0 = 0, tx1 = 0, ty1 = 0;  // the tiles rendered, half-open
  PixelRect rect;                    // the pixels rendered
  int columns() const { return tx1 - tx0; }
  int rows() const { return ty1 - ty0; }
  int count() const { return columns() * rows(); }
};

TileGrid make_tile_grid(int width, int height, const PixelRect& rect);

// One Gaussian's parameters, read from a source row.
struct GaussianParams {
  Eigen::Vector3d mean;
  Eigen::Vector3d log_scale;
  Eigen::Vector4d quat;  // w, x, y, z as stored
  double logit = 0;
  const float* f_dc = nullptr;    // (3,)
  const float* f_rest = nullptr;  // (3 * rest_per_channel,), may be null
  int rest_per_channel = 0;
};

GaussianParams gaussian_params(const SplatSource& source, int64_t r);

// Intermediate values of the projection of one Gaussian.
struct SplatGeometry {
  Eigen::Vector3d t;                // camera-space centre
  double quat_norm = 0;             // |q| of the stored quaternion
  Eigen::Vector4d q;                // normalised w, x, y, z
  Eigen::Matrix3d rotation;         // local-to-world rotation of q
  Eigen::Vector3d scale;            // exp(log_scale)
  Eigen::Matrix3d cov_cam;          // camera-space 3D covariance R (Rq S S Rq^T) R^T
  Eigen::Matrix<double, 2, 3> J;    // projection Jacobian at the clamped x/z, y/z (orthographic: constant)
  bool clamped_x = false, clamped_y = false;
  Eigen::Matrix2d cov2d;            // J cov_cam J^T + 0.3 I
  double det = 0;                   // det(cov2d)
  Eigen::Matrix2d conic;            // cov2d^-1
  Eigen::Vector2d uv;               // pixel coordinates of the centre (pixel centres at i + 0.5)
};

// Fills `g`; false when the Gaussian is culled (camera z <= 0.2, det <= 0, or a non-finite value). The
// near limit holds for orthographic cameras too: their z only orders the splats.
bool project_geometry(const GaussianParams& p, const ProjectionCamera& cam, SplatGeometry& g);

// The unit direction along which a Gaussian at `mean` is seen: from the camera centre to it for a
// pinhole, the camera's axis for an orthographic camera.
Eigen::Vector3d view_direction(const Eigen::Vector3d& mean, const ProjectionCamera& cam);

// Opacity of a logit (float exp: the logits are float).
double sigmoid(double logit);

// Rotation matrix of a unit quaternion (w, x, y, z).
Eigen::Matrix3d quaternion_matrix(const Eigen::Vector4d& q);

}  // namespace arapgs
