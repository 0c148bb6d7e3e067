// What compositing needs of one Gaussian after projection (64 bytes, float).
#pragma once

#include <cstdint>

namespace arapgs {

struct ProjectedSplat {
  // Centre in pixel-index coordinates: pixel (i, j) is evaluated at (i, j), i.e. these are the
  // COLMAP pixel coordinates u - 0.5, v - 0.5 (graphdeco's ndc2Pix convention).
  float mx, my;
  float conic_a, conic_b, conic_c;  // power = -(a dx^2 + c dy^2) / 2 - b dx dy
  float opacity;                    // sigmoid(logit)
  float rgb[3];                     // SH colour + 0.5, clamped at 0
  float depth;                      // camera z (the sort key)
  // Half extents of the box outside which alpha < 1/255 for sure; compositing skips pixels outside it,
  // which changes nothing (they would be skipped by the alpha test) and saves most of the work.
  float extent_x, extent_y;
  int16_t tile_x0, tile_y0, tile_x1, tile_y1;  // tiles it is binned into, half-open, within the render
  float unused[2];                             // pads the record to 64 bytes
};

static_assert(sizeof(ProjectedSplat) == 64, "ProjectedSplat should stay one cache line");

}  // namespace arapgs
