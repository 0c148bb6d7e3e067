#include "render/blend_forward.hpp"

#include <algorithm>
#include <cmath>

#include "render/splat_alpha.hpp"
#include "render/tile_pixels.hpp"

namespace arapgs {

namespace {

using simd::f8;
using simd::i8;
constexpr int kLanes = simd::kLanes;  // a tile row is two vectors
constexpr int N = raster::kTilePixels;

// A pixel whose compositing has finished (it stopped, or lies outside the rect) keeps its
// transmittance with the sign flipped: T > 0 means "still compositing".
struct alignas(64) ForwardPixels {
  float T[N];
  float r[N], g[N], b[N];
  float z[N];
  int32_t last[N];
};

void init_pixels(const TileGrid& grid, const TileFrame& f, ForwardPixels& P) {
  for (int ly = 0; ly < raster::kTile; ++ly)
    for (int lx = 0; lx < raster::kTile; ++lx) {
      const int p = ly * raster::kTile + lx;
      P.T[p] = f.inside(grid, lx, ly) ? 1.f : -1.f;
      P.r[p] = P.g[p] = P.b[p] = P.z[p] = 0.f;
      P.last[p] = 0;
    }
}

bool all_finished(const ForwardPixels& P) {
  i8 alive{};
  for (int p = 0; p < N; p += kLanes) alive |= simd::load(P.T + p) > 0.f;
  return !simd::any(alive);
}

// Composites a splat into 8 pixels of one row starting at local pixel `p`, whose image x coordinates
// are x0.. and whose offset from the centre row is dy.
template <bool kDepth>
void composite_lanes(const SplatLanes& s, int p, float x0, float dy, ForwardPixels& P) {
  using namespace simd;
  const LaneAlpha e = lane_alpha(s, x0, dy);
  const f8 alpha = e.alpha;
  const f8 T = load(P.T + p);
  const f8 test_T = T * (1.f - alpha);
  const i8 live = (T > 0.f) & e.drawn;
  const i8 stop = live & (test_T < raster::kTransmittanceMin);
  const i8 take = live & ~stop;
  const f8 w = take ? alpha * T : broadcast(0.f);
  store(P.r + p, load(P.r + p) + w * s.r);
  store(P.g + p, load(P.g + p) + w * s.g);
  store(P.b + p, load(P.b + p) + w * s.bl);
  if (kDepth) store(P.z + p, load(P.z + p) + w * s.z);
  store(P.T + p, take ? test_T : (stop ? -T : T));
  store(P.last + p, take ? s.index : load(P.last + p));
}

// Composites one splat into the rows and 8-pixel halves of the tile its alpha box covers, skipping
// halves whose pixels have all finished. Returns the 8-pixel groups evaluated times 8.
template <bool kDepth>
uint64_t composite_splat(const ProjectedSplat& s, int j, const TileFrame& f, ForwardPixels& P) {
  const SplatSpan span = splat_span(s, f);
  if (span.empty()) return 0;
  const SplatLanes lanes = splat_lanes(s, j);
  const int lx0 = span.lx0 / kLanes * kLanes;
  uint64_t evaluations = 0;
  for (int ly = span.ly0; ly <= span.ly1; ++ly) {
    const float dy = float(f.y0 + ly) - s.my;
    for (int lx = lx0; lx <= span.lx1; lx += kLanes) {
      const int p = ly * raster::kTile + lx;
      if (!simd::any(simd::load(P.T + p) > 0.f)) continue;
      composite_lanes<kDepth>(lanes, p, float(f.x0 + lx), dy, P);
      evaluations += kLanes;
    }
  }
  return evaluations;
}

constexpr int kBatch = 64;       // splats gathered at a time: a tile often finishes long before its list ends
constexpr int kCheckEvery = 16;  // splats between tests of whether every pixel has finished

// Composites render tile t's list front to back until every pixel is finished.
template <bool kDepth>
uint64_t composite_tile(const RenderWorkspace& ws, const TileFrame& f, ForwardPixels& P) {
  alignas(64) ProjectedSplat batch[kBatch];
  uint64_t evaluations = 0;
  const uint32_t begin = ws.bins.begin(f.t), end = ws.bins.end(f.t);
  for (uint32_t b0 = begin; b0 < end; b0 += kBatch) {
    if (all_finished(P)) break;
    const int n = int(std::min<uint32_t>(kBatch, end - b0));
    for (int i = 0; i < n; ++i) batch[i] = ws.splats[ws.bins.tile_splats[b0 + i]];
    for (int i = 0; i < n; ++i) {
      if (i % kCheckEvery == kCheckEvery - 1 && all_finished(P)) break;
      evaluations += composite_splat<kDepth>(batch[i], int(b0 - begin) + i, f, P);
    }
  }
  return evaluations;
}

// Writes a finished tile: pixel state for the backward pass, and the rect's output pixels.
void store_tile(RenderWorkspace& ws, const TileFrame& f, const ForwardPixels& P, const RenderTargets& out) {
  const TileGrid& g = ws.grid;
  float* final_T = ws.pixels.final_T.data() + size_t(f.t) * N;
  uint32_t* last = ws.pixels.contributors.data() + size_t(f.t) * N;
  uint32_t max_last = 0;
  const size_t w = size_t(g.rect.width());
  for (int ly = 0; ly < raster::kTile; ++ly)
    for (int lx = 0; lx < raster::kTile; ++lx) {
      const int p = ly * raster::kTile + lx;
      const float T = std::fabs(P.T[p]);
      final_T[p] = T;
      last[p] = uint32_t(P.last[p]);
      max_last = std::max(max_last, last[p]);
      if (!f.inside(g, lx, ly)) continue;
      const size_t o = size_t(f.y0 + ly - g.rect.y0) * w + size_t(f.x0 + lx - g.rect.x0);
      out.rgb[3 * o + 0] = P.r[p] + T * ws.background[0];
      out.rgb[3 * o + 1] = P.g[p] + T * ws.background[1];
      out.rgb[3 * o + 2] = P.b[p] + T * ws.background[2];
      const float covered = 1.f - T;
      if (out.alpha) out.alpha[o] = covered;
      if (out.depth) out.depth[o] = covered > 0.f ? P.z[p] / covered : 0.f;
    }
  ws.pixels.tile_contributors[f.t] = max_last;
}

}  // namespace

void blend_forward(RenderWorkspace& ws, const RenderTargets& out) {
  const int tiles = ws.grid.count();
  ws.pixels.final_T.resize(size_t(tiles) * N);
  ws.pixels.contributors.resize(size_t(tiles) * N);
  ws.pixels.tile_contributors.resize(tiles);
  uint64_t evaluations = 0;
  const bool depth = out.depth != nullptr;
#pragma omp parallel num_threads(ws.threads) reduction(+ : evaluations)
  {
    ForwardPixels P;
#pragma omp for schedule(dynamic, 1)
    for (int t = 0; t < tiles; ++t) {
      const TileFrame f(ws.grid, t);
      init_pixels(ws.grid, f, P);
      evaluations += depth ? composite_tile<true>(ws, f, P) : composite_tile<false>(ws, f, P);
      store_tile(ws, f, P, out);
    }
  }
  ws.stats.evaluations = evaluations;
}

}  // namespace arapgs
