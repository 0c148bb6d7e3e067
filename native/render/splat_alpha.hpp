// The opacity of one splat at 8 pixels of a row, shared by both compositing passes so that they take
// every threshold decision identically (bit for bit).
#pragma once

#include "render/projected_splat.hpp"
#include "render/render_options.hpp"
#include "render/simd8.hpp"

namespace arapgs {

// One splat's constants as vectors, built once per splat and tile (not per row: the compiler cannot
// prove the gathered splat and the pixel arrays never alias, so it would reload and re-broadcast them).
struct SplatLanes {
  simd::f8 mx, a, b, c, opacity, r, g, bl, z;
  simd::i8 index;  // 1 + the splat's position in the tile list
};

inline SplatLanes splat_lanes(const ProjectedSplat& s, int j) {
  using simd::broadcast;
  return {broadcast(s.mx),      broadcast(s.conic_a), broadcast(s.conic_b), broadcast(s.conic_c),
          broadcast(s.opacity), broadcast(s.rgb[0]),  broadcast(s.rgb[1]),  broadcast(s.rgb[2]),
          broadcast(s.depth),   broadcast(j + 1)};
}

struct LaneAlpha {
  simd::f8 dx;     // pixel x - centre x
  simd::f8 power;  // -(a dx^2 + c dy^2)/2 - b dx dy
  simd::f8 G;      // exp(power)
  simd::f8 alpha;  // min(0.99, opacity G)
  simd::i8 drawn;  // power <= 0 and alpha >= 1/255 (still to be and-ed with the pixel's own state)
};

// Pixels x0 + 0..7 of the row at offset dy from the centre.
inline LaneAlpha lane_alpha(const SplatLanes& s, float x0, float dy) {
  using namespace simd;
  LaneAlpha o;
  o.dx = (lane_index() + x0) - s.mx;
  o.power = -0.5f * (s.a * o.dx * o.dx + s.c * dy * dy) - s.b * o.dx * dy;
  o.G = exp_nonpositive(o.power);
  o.alpha = min(s.opacity * o.G, broadcast(raster::kAlphaMax));
  o.drawn = (o.power <= 0.f) & (o.alpha >= raster::kAlphaMin);
  return o;
}

}  // namespace arapgs
