// The reusable memory of a renderer, and the state one forward pass leaves for its backward pass.
//
// An optimiser renders in a loop: a RenderWorkspace allocates on the first call and grows only when a
// later call needs more, so a steady loop allocates nothing. One workspace serves one render at a time
// (it is not thread-safe); use one per concurrent renderer.
#pragma once

#include <cstdint>
#include <vector>

#include "core/array.hpp"
#include "render/project_splats.hpp"
#include "render/projected_splat.hpp"
#include "render/projection.hpp"
#include "render/tile_bins.hpp"

namespace arapgs {

// Per-pixel results of compositing, tile-major: pixel (lx, ly) of render tile t is t * 256 + ly * 16 + lx.
struct PixelState {
  Array<float> final_T;          // (tiles * 256,) transmittance left after the last contributor
  Array<uint32_t> contributors;  // (tiles * 256,) 1 + list position of the last splat composited (0: none)
  Array<uint32_t> tile_contributors;  // (tiles,) max of contributors over the tile
};

// Gradient of the loss with respect to one splat's 2D quantities, from one tile.
struct SplatGrad2D {
  float mean[2];   // d/d(mx, my)
  float conic[3];  // d/d(a, b, c) with power = -(a dx^2 + c dy^2)/2 - b dx dy
  float opacity;   // d/d(sigmoid output)
  float rgb[3];    // d/d(colour after clamp)
};

// Counters of the last pass, for benchmarks.
struct RenderStats {
  int64_t gaussians = 0;           // render rows
  int64_t visible = 0;             // binned into at least one tile
  uint64_t tile_entries = 0;       // splat-tile pairs
  uint64_t evaluations = 0;        // pixel-splat evaluations the compositing loop performed (forward)
  uint64_t tile_evaluations = 0;   // what evaluating every pixel of each binned tile would be (graphdeco)
  uint64_t backward_evaluations = 0;  // pixel-splat evaluations of the last backward pass
};

struct RenderWorkspace {
  // State of the last forward pass.
  bool has_forward = false;
  RenderSet set;
  ProjectionCamera camera;
  TileGrid grid;
  float background[3] = {0, 0, 0};
  int sh_degree_cap = 3;
  int threads = 1;

  Array<ProjectedSplat> splats;   // (rows,)
  Array<uint32_t> tiles_touched;  // (rows,)
  TileBins bins;
  PixelState pixels;
  RenderStats stats;

  // Backward scratch.
  Array<SplatGrad2D> entry_grads;  // (entries,) per splat-tile pair, at its tile_splats position
};

}  // namespace arapgs
