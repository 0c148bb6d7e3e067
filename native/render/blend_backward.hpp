// Back-to-front re-traversal of each pixel's splats (the backward rasterizer).
#pragma once

#include "render/render_workspace.hpp"

namespace arapgs {

// From the loss gradients of the last forward pass's images
//   v_rgb    (h, w, 3) row-major over the render rect, required
//   v_alpha  (h, w) or null
// computes, for every splat-tile pair, the gradient with respect to the splat's 2D quantities
// (ws.entry_grads, at the pair's tile_splats position). Transmittance is recovered from the stored
// final T by division, and only list positions below each pixel's contributor count are visited,
// as the standard implementation does.
void blend_backward(RenderWorkspace& ws, const float* v_rgb, const float* v_alpha);

}  // namespace arapgs
