#include "render/blend_backward.hpp"

#include <algorithm>

#include "render/splat_alpha.hpp"
#include "render/tile_pixels.hpp"

namespace arapgs {

namespace {

constexpr int kLanes = simd::kLanes;
constexpr int kBatch = 128;
constexpr int N = raster::kTilePixels;

struct alignas(64) BackwardPixels {
  float T[N];                          // transmittance in front of the splat being visited
  float acc_r[N], acc_g[N], acc_b[N];  // colour composited behind it, per unit of its transmittance
  float v_r[N], v_g[N], v_b[N];        // dL/d(pixel rgb)
  float v_cover[N];                    // (dL/dalpha - background . dL/drgb) * T_final
  int32_t last[N];                     // contributors of the pixel
};

void init_pixels(const RenderWorkspace& ws, const TileFrame& f, const float* v_rgb, const float* v_alpha,
                 BackwardPixels& P) {
  const TileGrid& g = ws.grid;
  const float* T = ws.pixels.final_T.data() + size_t(f.t) * N;
  const uint32_t* last = ws.pixels.contributors.data() + size_t(f.t) * N;
  const size_t w = size_t(g.rect.width());
  for (int ly = 0; ly < raster::kTile; ++ly)
    for (int lx = 0; lx < raster::kTile; ++lx) {
      const int p = ly * raster::kTile + lx;
      P.T[p] = T[p];
      P.last[p] = int32_t(last[p]);
      P.acc_r[p] = P.acc_g[p] = P.acc_b[p] = 0.f;
      P.v_r[p] = P.v_g[p] = P.v_b[p] = P.v_cover[p] = 0.f;
      if (!f.inside(g, lx, ly)) continue;
      const size_t o = size_t(f.y0 + ly - g.rect.y0) * w + size_t(f.x0 + lx - g.rect.x0);
      P.v_r[p] = v_rgb[3 * o + 0];
      P.v_g[p] = v_rgb[3 * o + 1];
      P.v_b[p] = v_rgb[3 * o + 2];
      const float v_a = v_alpha ? v_alpha[o] : 0.f;
      const float bg_dot = ws.background[0] * P.v_r[p] + ws.background[1] * P.v_g[p] + ws.background[2] * P.v_b[p];
      P.v_cover[p] = (v_a - bg_dot) * T[p];
    }
}

// Per-lane sums of one splat's 2D gradient over the pixels visited so far.
struct LaneSums {
  simd::f8 mx{}, my{}, a{}, b{}, c{}, opacity{}, r{}, g{}, bl{};
};

// Adds the gradient of splat `j` over 8 pixels of one row (local pixel p..p+7, image x x0.., offset dy)
// to `acc`, and steps those pixels' state back past it. With C the colour composited behind splat i
// (per unit of its transmittance T_i):
//   dL/dalpha_i = T_i (c_i - C) . v_rgb + (v_alpha - bg . v_rgb) T_final / (1 - alpha_i),
// and afterwards C <- alpha_i c_i + (1 - alpha_i) C, T <- T / (1 - alpha_i).
void visit_lanes(const SplatLanes& s, int p, float x0, float dy, BackwardPixels& P, LaneSums& acc) {
  using namespace simd;
  const LaneAlpha e = lane_alpha(s, x0, dy);
  const f8 alpha = e.alpha, oG = s.opacity * e.G;
  const i8 ok = (s.index <= load(P.last + p)) & e.drawn;
  const f8 inv = reciprocal(1.f - alpha);
  const f8 T_old = load(P.T + p);
  const f8 T = T_old * inv;  // transmittance in front of this splat
  const f8 cr = load(P.acc_r + p), cg = load(P.acc_g + p), cb = load(P.acc_b + p);
  const f8 vr = load(P.v_r + p), vg = load(P.v_g + p), vb = load(P.v_b + p);
  const f8 v_alpha = ((s.r - cr) * vr + (s.g - cg) * vg + (s.bl - cb) * vb) * T + load(P.v_cover + p) * inv;
  // alpha = min(0.99, o G): no gradient through the clamp
  const f8 ga = ok & (oG < raster::kAlphaMax) ? v_alpha : broadcast(0.f);
  const f8 gp = ga * oG;  // dL/dpower
  const f8 dx = e.dx;
  acc.opacity += ga * e.G;
  acc.mx += gp * (s.a * dx + s.b * dy);
  acc.my += gp * (s.b * dx + s.c * dy);
  acc.a += gp * (-0.5f * dx * dx);
  acc.b += gp * (-dx * dy);
  acc.c += gp * (-0.5f * dy * dy);
  const f8 w = ok ? alpha * T : broadcast(0.f);
  acc.r += w * vr;
  acc.g += w * vg;
  acc.bl += w * vb;
  const f8 keep = 1.f - alpha;
  store(P.T + p, ok ? T : T_old);
  store(P.acc_r + p, ok ? alpha * s.r + keep * cr : cr);
  store(P.acc_g + p, ok ? alpha * s.g + keep * cg : cg);
  store(P.acc_b + p, ok ? alpha * s.bl + keep * cb : cb);
}

SplatGrad2D visit_splat(const ProjectedSplat& s, int j, const TileFrame& f, BackwardPixels& P, uint64_t& evals) {
  LaneSums acc;
  const SplatSpan span = splat_span(s, f);
  if (span.empty()) return {};
  const SplatLanes lanes = splat_lanes(s, j);
  for (int ly = span.ly0; ly <= span.ly1; ++ly) {
    const float dy = float(f.y0 + ly) - s.my;
    for (int lx = span.lx0 / kLanes * kLanes; lx <= span.lx1; lx += kLanes) {
      const int p = ly * raster::kTile + lx;
      if (!simd::any(lanes.index <= simd::load(P.last + p))) continue;  // in front of it all have stopped
      visit_lanes(lanes, p, float(f.x0 + lx), dy, P, acc);
      evals += kLanes;
    }
  }
  using simd::sum;
  return {{sum(acc.mx), sum(acc.my)}, {sum(acc.a), sum(acc.b), sum(acc.c)}, sum(acc.opacity),
          {sum(acc.r), sum(acc.g), sum(acc.bl)}};
}

// Visits render tile t's contributors back to front; writes one SplatGrad2D per visited list entry, at
// the entry's slot, and the tile's tile_visited_rank.
uint64_t backward_tile(RenderWorkspace& ws, const TileFrame& f, BackwardPixels& P) {
  alignas(64) ProjectedSplat batch[kBatch];
  uint64_t evals = 0;
  const int tx = f.x0 / raster::kTile, ty = f.y0 / raster::kTile;
  const uint32_t begin = ws.bins.begin(f.t);
  const uint32_t stop = begin + ws.pixels.tile_contributors[f.t];
  SplatGrad2D* out = ws.entry_grads.data();
  const uint32_t* rows = ws.bins.tile_splats.data();
  ws.tile_visited_rank[f.t] = stop > begin ? ws.bins.depth_rank[rows[stop - 1]] + 1 : 0;
  for (uint32_t b1 = stop; b1 > begin;) {
    const uint32_t b0 = b1 - std::min<uint32_t>(kBatch, b1 - begin);
    for (uint32_t e = b0; e < b1; ++e) batch[e - b0] = ws.splats[rows[e]];
    for (uint32_t e = b1; e-- > b0;) {
      const ProjectedSplat& s = batch[e - b0];
      out[entry_slot(s, tx, ty)] = visit_splat(s, int(e - begin), f, P, evals);
    }
    b1 = b0;
  }
  return evals;
}

}  // namespace

void blend_backward(RenderWorkspace& ws, const float* v_rgb, const float* v_alpha) {
  ws.entry_grads.resize(ws.bins.entries);
  ws.tile_visited_rank.resize(ws.grid.count());
  const int tiles = ws.grid.count();
  uint64_t evaluations = 0;
#pragma omp parallel num_threads(ws.threads) reduction(+ : evaluations)
  {
    BackwardPixels P;
#pragma omp for schedule(dynamic, 1)
    for (int t = 0; t < tiles; ++t) {
      const TileFrame f(ws.grid, t);
      init_pixels(ws, f, v_rgb, v_alpha, P);
      evaluations += backward_tile(ws, f, P);
    }
  }
  ws.stats.backward_evaluations = evaluations;
}

}  // namespace arapgs
