#include "refine/view_mask.hpp"

#include <algorithm>

#include "core/image.hpp"
#include "render/rasterizer.hpp"

namespace arapgs {

int64_t Mask::count() const {
  int64_t n = 0;
  for (uint8_t v : data) n += v;
  return n;
}

Mask footprint_mask(const GaussianScene& scene, const std::vector<int64_t>& rows, const Camera& camera,
                    float alpha_min, int threads, RenderWorkspace& ws) {
  Mask m;
  m.width = camera.width;
  m.height = camera.height;
  m.data.assign(size_t(m.width) * m.height, 0);
  if (rows.empty()) return m;
  const SplatSource src = splat_source(scene, rows.data(), int64_t(rows.size()));
  RenderOptions options;
  options.threads = threads;
  options.max_sh_degree = 0;  // colour does not matter here
  Image rgb(m.width, m.height, 3);
  Array<float> alpha(m.data.size());
  render_forward(&src, 1, camera, options, ws, {rgb.data.data(), alpha.data(), nullptr});
  for (size_t i = 0; i < alpha.size(); ++i) m.data[i] = alpha[i] > alpha_min;
  return m;
}

void mask_union(Mask& a, const Mask& b) {
  for (size_t i = 0; i < a.data.size(); ++i) a.data[i] |= b.data[i];
}

namespace {

// One pass of a running-window maximum of half-width r along lines of `n` values `stride` apart.
void dilate_lines(uint8_t* data, int lines, int n, size_t line_step, size_t stride, int r, std::vector<uint8_t>& tmp) {
  tmp.resize(n);
  for (int l = 0; l < lines; ++l) {
    uint8_t* p = data + l * line_step;
    for (int i = 0; i < n; ++i) tmp[i] = p[i * stride];
    int last_set = -1 - 2 * r;  // position of the last set pixel seen at or before i + r
    for (int i = -r; i < n; ++i) {
      const int ahead = i + r;
      if (ahead < n && tmp[ahead]) last_set = ahead;
      if (i >= 0) p[i * stride] = last_set >= i - r;
    }
  }
}

}  // namespace

void dilate_mask(Mask& mask, int radius) {
  if (radius <= 0 || mask.data.empty()) return;
  std::vector<uint8_t> tmp;
  dilate_lines(mask.data.data(), mask.height, mask.width, size_t(mask.width), 1, radius, tmp);   // rows
  dilate_lines(mask.data.data(), mask.width, mask.height, 1, size_t(mask.width), radius, tmp);   // columns
}

PixelRect mask_rect(const Mask& mask, int margin) {
  int x0 = mask.width, y0 = mask.height, x1 = 0, y1 = 0;
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x)
      if (mask.data[size_t(y) * mask.width + x]) {
        x0 = std::min(x0, x), x1 = std::max(x1, x + 1);
        y0 = std::min(y0, y), y1 = std::max(y1, y + 1);
      }
  if (x1 <= x0) return PixelRect{};
  const int t = raster::kTile;
  auto down = [t](int v) { return std::max(0, v) / t * t; };
  auto up = [t](int v, int limit) { return std::min(limit, (v + t - 1) / t * t); };
  return PixelRect{down(x0 - margin), down(y0 - margin), up(x1 + margin, mask.width), up(y1 + margin, mask.height)};
}

}  // namespace arapgs
