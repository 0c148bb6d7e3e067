#include "render/rasterizer.hpp"

#include <omp.h>

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "render/blend_backward.hpp"
#include "render/project_backward.hpp"
#include "render/project_splats.hpp"

namespace arapgs {

namespace {

std::string num(double v) { return std::to_string(v); }

void check_options(const Camera& camera, const RenderOptions& o) {
  for (float b : o.background)
    if (!std::isfinite(b)) throw InputError("background: colour components must be finite");
  if (o.max_sh_degree < 0 || o.max_sh_degree > 3)
    throw InputError("sh_degree: must be 0..3, got " + std::to_string(o.max_sh_degree));
  if (o.threads < 0) throw InputError("threads: must be >= 0, got " + std::to_string(o.threads));
  if (!o.use_rect) return;
  const PixelRect& r = o.rect;
  if (r.x0 < 0 || r.y0 < 0 || r.x1 > camera.width || r.y1 > camera.height || r.x0 >= r.x1 || r.y0 >= r.y1)
    throw InputError("rect: (" + std::to_string(r.x0) + ", " + std::to_string(r.y0) + ", " + std::to_string(r.x1) +
                     ", " + std::to_string(r.y1) + ") is not a non-empty [x0, x1) x [y0, y1) inside the " +
                     std::to_string(camera.width) + "x" + std::to_string(camera.height) + " image");
}

void check_sources(const SplatSource* sources, int count) {
  if (count < 0 || (count > 0 && !sources)) throw InputError("sources: missing");
  int64_t total = 0;
  for (int s = 0; s < count; ++s) {
    check_splat_source(sources[s], "sources[" + std::to_string(s) + "]");
    total += sources[s].count;
  }
  if (total >= (int64_t(1) << 32)) throw InputError("sources: more than 2^32 - 1 Gaussians in one render");
}

RenderStats count_stats(const RenderWorkspace& ws) {
  RenderStats st;
  st.gaussians = ws.set.size();
  for (int64_t r = 0; r < st.gaussians; ++r) st.visible += ws.tiles_touched[r] != 0;
  st.tile_entries = ws.bins.entries;
  st.tile_evaluations = ws.bins.entries * uint64_t(raster::kTilePixels);
  return st;
}

}  // namespace

void check_render_camera(const Camera& c) {
  if (c.width <= 0 || c.height <= 0 || c.width > raster::kMaxImageSide || c.height > raster::kMaxImageSide)
    throw InputError("camera: image size must be 1.." + std::to_string(raster::kMaxImageSide) + " per side, got " +
                     std::to_string(c.width) + "x" + std::to_string(c.height));
  if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.fx) || !std::isfinite(c.fy))
    throw InputError("camera: fx and fy must be positive and finite, got fx=" + num(c.fx) + " fy=" + num(c.fy));
  if (!std::isfinite(c.cx) || !std::isfinite(c.cy))
    throw InputError("camera: cx and cy must be finite, got cx=" + num(c.cx) + " cy=" + num(c.cy));
  if (!c.R_wc.allFinite() || !c.t_wc.allFinite()) throw InputError("camera: the pose has non-finite entries");
  const double off = (c.R_wc.transpose() * c.R_wc - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-4 || c.R_wc.determinant() < 0)
    throw InputError("camera: R_wc is not a rotation (|R^T R - I| = " + num(off) +
                     ", det = " + num(c.R_wc.determinant()) + ")");
}

PixelRect render_rect(const Camera& camera, const RenderOptions& options) {
  return options.use_rect ? options.rect : PixelRect{0, 0, camera.width, camera.height};
}

void render_forward(const SplatSource* sources, int source_count, const Camera& camera,
                    const RenderOptions& options, RenderWorkspace& ws, const RenderTargets& out) {
  check_render_camera(camera);
  check_options(camera, options);
  check_sources(sources, source_count);
  if (!out.rgb) throw InputError("rgb: an output buffer is required");
  ws.has_forward = false;
  ws.set = make_render_set(sources, source_count);
  ws.camera = make_projection_camera(camera);
  ws.grid = make_tile_grid(camera.width, camera.height, render_rect(camera, options));
  for (int c = 0; c < 3; ++c) ws.background[c] = options.background[c];
  ws.sh_degree_cap = options.max_sh_degree;
  ws.threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  const int64_t rows = ws.set.size();
  ws.splats.resize(rows);
  ws.tiles_touched.resize(rows);
  project_splats(ws.set, ws.camera, ws.grid, ws.sh_degree_cap, ws.threads, ws.splats.data(), ws.tiles_touched.data());
  bin_splats(ws.splats.data(), ws.tiles_touched.data(), rows, ws.grid, ws.threads, ws.bins);
  ws.stats = count_stats(ws);
  blend_forward(ws, out);
  ws.has_forward = true;
}

RenderImages render_forward(const GaussianScene& scene, const Camera& camera, const RenderOptions& options,
                            RenderWorkspace& ws) {
  check_render_camera(camera);
  const PixelRect r = render_rect(camera, options);
  RenderImages im;
  im.rgb = Image(r.width(), r.height(), 3);
  im.alpha = Image(r.width(), r.height(), 1);
  if (options.depth) im.depth = Image(r.width(), r.height(), 1);
  const SplatSource src = splat_source(scene);
  render_forward(&src, 1, camera, options, ws,
                 {im.rgb.data.data(), im.alpha.data.data(), options.depth ? im.depth.data.data() : nullptr});
  return im;
}

void render_backward(RenderWorkspace& ws, const float* v_rgb, const float* v_alpha, const SplatGradients* grads,
                     int grads_count) {
  if (!ws.has_forward) throw InputError("render_backward: the workspace holds no forward render");
  if (!v_rgb) throw InputError("v_rgb: the gradient of the image is required");
  if (grads_count != int(ws.set.sources.size()) || (grads_count > 0 && !grads))
    throw InputError("grads: expected one SplatGradients per source (" + std::to_string(ws.set.sources.size()) +
                     "), got " + std::to_string(grads_count));
  blend_backward(ws, v_rgb, v_alpha);
  project_backward(ws, grads);
}

}  // namespace arapgs
