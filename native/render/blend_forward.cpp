#include "render/blend_forward.hpp"

#include <algorithm>

#include "render/fast_exp.hpp"
#include "render/tile_pixels.hpp"

namespace arapgs {

namespace {

constexpr int kLanes = 8;  // one AVX2 vector of floats; a tile row is two

struct alignas(64) ForwardPixels {
  float T[raster::kTilePixels];
  float r[raster::kTilePixels], g[raster::kTilePixels], b[raster::kTilePixels];
  float z[raster::kTilePixels];
  int32_t last[raster::kTilePixels];
  int32_t done[raster::kTilePixels];
};

// Marks pixels outside the rect as finished; returns how many are left to composite.
int init_pixels(const TileGrid& grid, const TileFrame& f, ForwardPixels& P) {
  int alive = 0;
  for (int ly = 0; ly < raster::kTile; ++ly)
    for (int lx = 0; lx < raster::kTile; ++lx) {
      const int p = ly * raster::kTile + lx;
      P.T[p] = 1.f;
      P.r[p] = P.g[p] = P.b[p] = P.z[p] = 0.f;
      P.last[p] = 0;
      P.done[p] = !f.inside(grid, lx, ly);
      alive += !P.done[p];
    }
  return alive;
}

// Composites splat number `j` of the tile's list into 8 pixels of one row starting at local pixel `p`,
// whose image x coordinates are x0.. and whose dy is `dy`. Returns how many of them finished.
template <bool kDepth>
int composite_lanes(const ProjectedSplat& s, int j, int p, float x0, float dy, ForwardPixels& P) {
  int stopped = 0;
  const float a = s.conic_a, b = s.conic_b, c = s.conic_c, o = s.opacity;
  const float cdy = c * dy * dy;
#pragma omp simd reduction(+ : stopped)
  for (int i = 0; i < kLanes; ++i) {
    const float dx = (x0 + float(i)) - s.mx;
    const float power = -0.5f * (a * dx * dx + cdy) - b * dx * dy;
    const float alpha = std::min(raster::kAlphaMax, o * fast_exp(power));
    const float T = P.T[p + i];
    const float test_T = T * (1.f - alpha);
    const bool live = !P.done[p + i] && power <= 0.f && alpha >= raster::kAlphaMin;
    const bool stop = live && test_T < raster::kTransmittanceMin;
    const bool take = live && !stop;
    const float w = take ? alpha * T : 0.f;
    P.r[p + i] += w * s.rgb[0];
    P.g[p + i] += w * s.rgb[1];
    P.b[p + i] += w * s.rgb[2];
    if (kDepth) P.z[p + i] += w * s.depth;
    P.T[p + i] = take ? test_T : T;
    P.last[p + i] = take ? j + 1 : P.last[p + i];
    P.done[p + i] = stop ? 1 : P.done[p + i];
    stopped += stop ? 1 : 0;
  }
  return stopped;
}

constexpr int kBatch = 128;  // splats gathered at a time: a tile often finishes long before its list ends

// Composites render tile t's list front to back until every pixel is finished.
template <bool kDepth>
uint64_t composite_tile(const RenderWorkspace& ws, const TileFrame& f, int alive, ForwardPixels& P) {
  alignas(64) ProjectedSplat batch[kBatch];
  uint64_t evaluations = 0;
  const uint32_t begin = ws.bins.begin(f.t), end = ws.bins.end(f.t);
  for (uint32_t b0 = begin; b0 < end && alive > 0; b0 += kBatch) {
    const int n = int(std::min<uint32_t>(kBatch, end - b0));
    for (int i = 0; i < n; ++i) batch[i] = ws.splats[ws.bins.tile_splats[b0 + i]];
    for (int i = 0; i < n && alive > 0; ++i) {
      const ProjectedSplat& s = batch[i];
      const SplatSpan span = splat_span(s, f);
      if (span.empty()) continue;
      const int j = int(b0 - begin) + i;
      for (int ly = span.ly0; ly <= span.ly1; ++ly) {
        const float dy = float(f.y0 + ly) - s.my;
        for (int lx = span.lx0 / kLanes * kLanes; lx <= span.lx1; lx += kLanes) {
          alive -= composite_lanes<kDepth>(s, j, ly * raster::kTile + lx, float(f.x0 + lx), dy, P);
          evaluations += kLanes;
        }
      }
    }
  }
  return evaluations;
}

// Writes a finished tile: pixel state for the backward pass, and the rect's output pixels.
void store_tile(RenderWorkspace& ws, const TileFrame& f, const ForwardPixels& P, const RenderTargets& out) {
  const TileGrid& g = ws.grid;
  float* T = ws.pixels.final_T.data() + size_t(f.t) * raster::kTilePixels;
  uint32_t* last = ws.pixels.contributors.data() + size_t(f.t) * raster::kTilePixels;
  uint32_t max_last = 0;
  const size_t w = size_t(g.rect.width());
  for (int ly = 0; ly < raster::kTile; ++ly)
    for (int lx = 0; lx < raster::kTile; ++lx) {
      const int p = ly * raster::kTile + lx;
      T[p] = P.T[p];
      last[p] = uint32_t(P.last[p]);
      max_last = std::max(max_last, last[p]);
      if (!f.inside(g, lx, ly)) continue;
      const size_t o = size_t(f.y0 + ly - g.rect.y0) * w + size_t(f.x0 + lx - g.rect.x0);
      out.rgb[3 * o + 0] = P.r[p] + P.T[p] * ws.background[0];
      out.rgb[3 * o + 1] = P.g[p] + P.T[p] * ws.background[1];
      out.rgb[3 * o + 2] = P.b[p] + P.T[p] * ws.background[2];
      const float covered = 1.f - P.T[p];
      if (out.alpha) out.alpha[o] = covered;
      if (out.depth) out.depth[o] = covered > 0.f ? P.z[p] / covered : 0.f;
    }
  ws.pixels.tile_contributors[f.t] = max_last;
}

}  // namespace

void blend_forward(RenderWorkspace& ws, const RenderTargets& out) {
  const int tiles = ws.grid.count();
  ws.pixels.final_T.resize(size_t(tiles) * raster::kTilePixels);
  ws.pixels.contributors.resize(size_t(tiles) * raster::kTilePixels);
  ws.pixels.tile_contributors.resize(tiles);
  uint64_t evaluations = 0;
  const bool depth = out.depth != nullptr;
#pragma omp parallel num_threads(ws.threads) reduction(+ : evaluations)
  {
    ForwardPixels P;
#pragma omp for schedule(dynamic, 1)
    for (int t = 0; t < tiles; ++t) {
      const TileFrame f(ws.grid, t);
      const int alive = init_pixels(ws.grid, f, P);
      evaluations += depth ? composite_tile<true>(ws, f, alive, P) : composite_tile<false>(ws, f, alive, P);
      store_tile(ws, f, P, out);
    }
  }
  ws.stats.evaluations = evaluations;
}

}  // namespace arapgs
