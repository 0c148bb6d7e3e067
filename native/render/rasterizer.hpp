// The differentiable splat rasterizer: the entry points of native/render.
//
// Forward: render_forward composites the Gaussians of one or more SplatSources seen by a Camera into the
// render rect (the whole image by default), following the standard 3DGS rasterizer (docs/rendering.md).
// Backward: render_backward takes dL/d(rgb) (and optionally dL/d(alpha)) of that render and writes the
// gradients of every source's stored attributes. It uses the state the forward pass left in the
// workspace, so the sources' arrays must not change in between.
//
// A loop (an optimiser) keeps one RenderWorkspace: after the first call nothing is allocated unless a
// render needs more memory than any before. Results are bit-for-bit deterministic, for any thread count.
// No Python in here: the bindings release the GIL around these calls.
#pragma once

#include "camera/camera.hpp"
#include "core/gaussian_scene.hpp"
#include "core/image.hpp"
#include "render/blend_forward.hpp"
#include "render/render_options.hpp"
#include "render/render_workspace.hpp"
#include "render/splat_source.hpp"

namespace arapgs {

// Renders `sources[0..source_count)` into `out` (buffers over options' rect, see RenderTargets).
// Throws InputError naming the argument for an invalid camera, rect, option or source.
void render_forward(const SplatSource* sources, int source_count, const Camera& camera,
                    const RenderOptions& options, RenderWorkspace& ws, const RenderTargets& out);

// The rect a render covers: options.rect when options.use_rect, else the whole camera image.
PixelRect render_rect(const Camera& camera, const RenderOptions& options);

// Images of one scene: rgb (h, w, 3), alpha (h, w, 1), depth (h, w, 1) when options.depth (else empty).
struct RenderImages {
  Image rgb, alpha, depth;
};
RenderImages render_forward(const GaussianScene& scene, const Camera& camera, const RenderOptions& options,
                            RenderWorkspace& ws);

// Gradients of the last render_forward on `ws`.
//   v_rgb    (h, w, 3) dL/d(rgb) over the render rect, required
//   v_alpha  (h, w) dL/d(alpha), or null for 0
//   grads    one SplatGradients per source of that forward (grads_count must equal its source count);
//            gradient arrays are row-aligned with their source and overwritten (not accumulated)
void render_backward(RenderWorkspace& ws, const float* v_rgb, const float* v_alpha, const SplatGradients* grads,
                     int grads_count);

// Throws InputError naming "camera" when it cannot be rendered from (sizes, intrinsics, pose).
void check_render_camera(const Camera& camera);

}  // namespace arapgs
