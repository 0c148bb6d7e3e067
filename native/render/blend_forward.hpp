// Front-to-back alpha compositing of the binned splats, tile by tile (the forward rasterizer).
#pragma once

#include "render/render_workspace.hpp"

namespace arapgs {

// Where a render writes its images: row-major over the render rect (h = rect height, w = rect width);
// row 0 is the top row of the rect.
struct RenderTargets {
  float* rgb = nullptr;    // (h, w, 3), required: C + T background
  float* alpha = nullptr;  // (h, w) or null: 1 - T
  float* depth = nullptr;  // (h, w) or null: sum(w_i z_i) / (1 - T), 0 where nothing was drawn
};

// Composites every tile of ws.grid from ws.splats / ws.bins, fills ws.pixels (for the backward pass)
// and ws.stats.evaluations, and writes `out`.
void blend_forward(RenderWorkspace& ws, const RenderTargets& out);

}  // namespace arapgs
