#include "render/project_splats.hpp"

#include <algorithm>
#include <cmath>

#include "render/sh_colour.hpp"

namespace arapgs {

RenderSet make_render_set(const SplatSource* sources, int count) {
  RenderSet set;
  set.sources.assign(sources, sources + count);
  set.offsets.resize(count + 1);
  set.offsets[0] = 0;
  for (int s = 0; s < count; ++s) set.offsets[s + 1] = set.offsets[s] + sources[s].count;
  return set;
}

int splat_radius(const Eigen::Matrix2d& cov2d, double det) {
  const double mid = 0.5 * (cov2d(0, 0) + cov2d(1, 1));
  const double lambda_max = mid + std::sqrt(std::max(0.1, mid * mid - det));
  return int(std::ceil(raster::kExtentSigmas * std::sqrt(lambda_max)));
}

namespace {

// Tile range of a splat as graphdeco's getRect computes it (on the pixel-index centre), clipped to the
// render's tiles. False when empty.
bool splat_tile_rect(double mx, double my, int radius, const TileGrid& grid, ProjectedSplat& out) {
  const double T = raster::kTile;
  auto lo = [T](double v, int n) { return std::clamp(int(std::floor(v / T)), 0, n); };
  const int x0 = std::max(lo(mx - radius, grid.tiles_x), grid.tx0);
  const int y0 = std::max(lo(my - radius, grid.tiles_y), grid.ty0);
  const int x1 = std::min(lo(mx + radius + T - 1, grid.tiles_x), grid.tx1);
  const int y1 = std::min(lo(my + radius + T - 1, grid.tiles_y), grid.ty1);
  if (x1 <= x0 || y1 <= y0) return false;
  out.tile_x0 = int16_t(x0);
  out.tile_y0 = int16_t(y0);
  out.tile_x1 = int16_t(x1);
  out.tile_y1 = int16_t(y1);
  return true;
}

// The box outside which opacity * exp(power) < 1/255: the ellipse d^T conic d <= 2 ln(255 o) has half
// widths sqrt(2 ln(255 o) cov2d_xx), sqrt(... cov2d_yy). A small margin covers float rounding.
void alpha_extent(const SplatGeometry& g, double opacity, ProjectedSplat& out) {
  const double k2 = 2.0 * std::log(float(opacity / raster::kAlphaMin)) + 1e-3;  // a bound: float log suffices
  out.extent_x = float(std::sqrt(k2 * g.cov2d(0, 0)) * (1 + 1e-4) + 1e-3);
  out.extent_y = float(std::sqrt(k2 * g.cov2d(1, 1)) * (1 + 1e-4) + 1e-3);
}

void splat_colour(const GaussianParams& p, const ProjectionCamera& cam, int degree, ProjectedSplat& out) {
  double basis[kMaxShCoeffs];
  const Eigen::Vector3d dir = view_direction(p.mean, cam);
  sh_basis(dir, degree, basis);
  const Eigen::Vector3d c = sh_colour_raw(basis, degree, p.f_dc, p.f_rest, p.rest_per_channel);
  for (int ch = 0; ch < 3; ++ch) out.rgb[ch] = float(std::max(c[ch] + 0.5, 0.0));
}

// Projects one Gaussian; returns the number of tiles it touches (0: culled).
uint32_t project_one(const GaussianParams& p, const ProjectionCamera& cam, const TileGrid& grid, int degree,
                     ProjectedSplat& out) {
  SplatGeometry g;
  if (!project_geometry(p, cam, g)) return 0;
  const double opacity = sigmoid(p.logit);
  if (!(opacity >= raster::kAlphaMin)) return 0;  // alpha <= opacity < 1/255 everywhere: never drawn
  const double mx = g.uv.x() - 0.5, my = g.uv.y() - 0.5;
  if (!splat_tile_rect(mx, my, splat_radius(g.cov2d, g.det), grid, out)) return 0;
  out.mx = float(mx);
  out.my = float(my);
  out.conic_a = float(g.conic(0, 0));
  out.conic_b = float(g.conic(0, 1));
  out.conic_c = float(g.conic(1, 1));
  out.opacity = float(opacity);
  out.depth = float(g.t.z());
  alpha_extent(g, opacity, out);
  splat_colour(p, cam, degree, out);
  return uint32_t(out.tile_x1 - out.tile_x0) * uint32_t(out.tile_y1 - out.tile_y0);
}

}  // namespace

void project_splats(const RenderSet& set, const ProjectionCamera& cam, const TileGrid& grid, int sh_degree_cap,
                    int threads, ProjectedSplat* splats, uint32_t* tiles_touched) {
  for (size_t s = 0; s < set.sources.size(); ++s) {
    const SplatSource& src = set.sources[s];
    const int degree = std::min(src.sh_degree, sh_degree_cap);
    ProjectedSplat* out = splats + set.offsets[s];
    uint32_t* touched = tiles_touched + set.offsets[s];
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1024)
    for (int64_t r = 0; r < src.count; ++r) touched[r] = project_one(gaussian_params(src, r), cam, grid, degree, out[r]);
  }
}

}  // namespace arapgs
