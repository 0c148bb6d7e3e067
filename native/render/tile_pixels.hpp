// Pixel coordinates and membership of one 16x16 tile of a render, shared by both compositing passes.
#pragma once

#include <algorithm>
#include <cmath>

#include "render/projected_splat.hpp"
#include "render/projection.hpp"

namespace arapgs {

struct TileFrame {
  int x0 = 0, y0 = 0;  // image pixel of the tile's top-left corner
  int t = 0;           // render-local tile index

  TileFrame(const TileGrid& grid, int t_) : t(t_) {
    x0 = (grid.tx0 + t % grid.columns()) * raster::kTile;
    y0 = (grid.ty0 + t / grid.columns()) * raster::kTile;
  }
  // Whether local pixel (lx, ly) lies in the render rect.
  bool inside(const TileGrid& g, int lx, int ly) const {
    const int x = x0 + lx, y = y0 + ly;
    return x >= g.rect.x0 && x < g.rect.x1 && y >= g.rect.y0 && y < g.rect.y1;
  }
};

// The local rows [ly0, ly1] and columns [lx0, lx1] of a tile that a splat's alpha box covers; empty when
// ly0 > ly1 or lx0 > lx1.
struct SplatSpan {
  int lx0, lx1, ly0, ly1;
  bool empty() const { return lx0 > lx1 || ly0 > ly1; }
};

inline SplatSpan splat_span(const ProjectedSplat& s, const TileFrame& f) {
  // Clamp before converting: extents of very large splats exceed the int range.
  auto lo = [](float v) { return std::max(0, int(std::ceil(std::max(v, -1.0f)))); };
  auto hi = [](float v) { return std::min(raster::kTile - 1, int(std::floor(std::min(v, float(raster::kTile))))); };
  const float cx = s.mx - float(f.x0), cy = s.my - float(f.y0);
  return {lo(cx - s.extent_x), hi(cx + s.extent_x), lo(cy - s.extent_y), hi(cy + s.extent_y)};
}

}  // namespace arapgs
