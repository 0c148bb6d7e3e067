#include "render/blend_backward.hpp"

#include <algorithm>
#include <cstring>

#include "render/fast_exp.hpp"
#include "render/tile_pixels.hpp"

namespace arapgs {

namespace {

constexpr int kLanes = 8;
constexpr int kBatch = 128;
constexpr int N = raster::kTilePixels;

struct alignas(64) BackwardPixels {
  float T[N];                         // transmittance in front of the splat being visited
  float acc_r[N], acc_g[N], acc_b[N];  // colour composited behind it, per unit of its transmittance
  float last_alpha[N];
  float last_r[N], last_g[N], last_b[N];
  float v_r[N], v_g[N], v_b[N];       // dL/d(pixel rgb)
  float v_cover[N];                   // (dL/dalpha - background . dL/drgb) * T_final
  int32_t last[N];                    // contributors of the pixel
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
      P.acc_r[p] = P.acc_g[p] = P.acc_b[p] = P.last_alpha[p] = 0.f;
      P.last_r[p] = P.last_g[p] = P.last_b[p] = 0.f;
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

// Adds the gradient of splat `j` over 8 pixels of one row (local pixel p..p+7) to `acc`, and steps those
// pixels' state back past it.
void visit_lanes(const ProjectedSplat& s, int j, int p, float x0, float dy, BackwardPixels& P, float* acc) {
  const float a = s.conic_a, b = s.conic_b, c = s.conic_c, o = s.opacity;
  const float cr = s.rgb[0], cg = s.rgb[1], cb = s.rgb[2];
  float g_mx = 0, g_my = 0, g_a = 0, g_b = 0, g_c = 0, g_o = 0, g_r = 0, g_g = 0, g_bl = 0;
#pragma omp simd reduction(+ : g_mx, g_my, g_a, g_b, g_c, g_o, g_r, g_g, g_bl)
  for (int i = 0; i < kLanes; ++i) {
    const int q = p + i;
    const float dx = (x0 + float(i)) - s.mx;
    const float power = -0.5f * (a * dx * dx + c * dy * dy) - b * dx * dy;
    const float G = fast_exp(power);
    const float oG = o * G;
    const float alpha = std::min(raster::kAlphaMax, oG);
    const bool ok = j < P.last[q] && power <= 0.f && alpha >= raster::kAlphaMin;
    const float one_minus = 1.f - alpha;
    const float T = P.T[q] / one_minus;
    const float la = P.last_alpha[q];
    const float ar = la * P.last_r[q] + (1.f - la) * P.acc_r[q];
    const float ag = la * P.last_g[q] + (1.f - la) * P.acc_g[q];
    const float ab = la * P.last_b[q] + (1.f - la) * P.acc_b[q];
    const float v_alpha =
        ((cr - ar) * P.v_r[q] + (cg - ag) * P.v_g[q] + (cb - ab) * P.v_b[q]) * T + P.v_cover[q] / one_minus;
    // alpha = min(0.99, o G): no gradient through the clamp.
    const float ga = ok && oG < raster::kAlphaMax ? v_alpha : 0.f;
    const float gp = ga * oG;  // dL/dpower
    g_o += ga * G;
    g_mx += gp * (a * dx + b * dy);
    g_my += gp * (b * dx + c * dy);
    g_a += gp * (-0.5f * dx * dx);
    g_b += gp * (-dx * dy);
    g_c += gp * (-0.5f * dy * dy);
    const float w = ok ? alpha * T : 0.f;
    g_r += w * P.v_r[q];
    g_g += w * P.v_g[q];
    g_bl += w * P.v_b[q];
    P.T[q] = ok ? T : P.T[q];
    P.acc_r[q] = ok ? ar : P.acc_r[q];
    P.acc_g[q] = ok ? ag : P.acc_g[q];
    P.acc_b[q] = ok ? ab : P.acc_b[q];
    P.last_alpha[q] = ok ? alpha : la;
    P.last_r[q] = ok ? cr : P.last_r[q];
    P.last_g[q] = ok ? cg : P.last_g[q];
    P.last_b[q] = ok ? cb : P.last_b[q];
  }
  acc[0] += g_mx, acc[1] += g_my, acc[2] += g_a, acc[3] += g_b, acc[4] += g_c;
  acc[5] += g_o, acc[6] += g_r, acc[7] += g_g, acc[8] += g_bl;
}

SplatGrad2D visit_splat(const ProjectedSplat& s, int j, const TileFrame& f, BackwardPixels& P, uint64_t& evals) {
  float acc[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  const SplatSpan span = splat_span(s, f);
  if (!span.empty())
    for (int ly = span.ly0; ly <= span.ly1; ++ly) {
      const float dy = float(f.y0 + ly) - s.my;
      for (int lx = span.lx0 / kLanes * kLanes; lx <= span.lx1; lx += kLanes) {
        visit_lanes(s, j, ly * raster::kTile + lx, float(f.x0 + lx), dy, P, acc);
        evals += kLanes;
      }
    }
  return {{acc[0], acc[1]}, {acc[2], acc[3], acc[4]}, acc[5], {acc[6], acc[7], acc[8]}};
}

// Visits render tile t's contributors back to front; writes one SplatGrad2D per list position.
uint64_t backward_tile(RenderWorkspace& ws, const TileFrame& f, BackwardPixels& P) {
  alignas(64) ProjectedSplat batch[kBatch];
  uint64_t evals = 0;
  const uint32_t begin = ws.bins.begin(f.t), end = ws.bins.end(f.t);
  const uint32_t stop = begin + ws.pixels.tile_contributors[f.t];
  SplatGrad2D* out = ws.entry_grads.data();
  std::memset(static_cast<void*>(out + stop), 0, sizeof(SplatGrad2D) * (end - stop));
  for (uint32_t b1 = stop; b1 > begin;) {
    const uint32_t b0 = b1 - std::min<uint32_t>(kBatch, b1 - begin);
    for (uint32_t e = b0; e < b1; ++e) batch[e - b0] = ws.splats[ws.bins.tile_splats[e]];
    for (uint32_t e = b1; e-- > b0;) out[e] = visit_splat(batch[e - b0], int(e - begin), f, P, evals);
    b1 = b0;
  }
  return evals;
}

}  // namespace

void blend_backward(RenderWorkspace& ws, const float* v_rgb, const float* v_alpha) {
  ws.entry_grads.resize(ws.bins.entries);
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
