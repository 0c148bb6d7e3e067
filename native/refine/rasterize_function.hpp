// The CPU rasterizer (native/render) as a libtorch autograd function: forward renders the fixed
// Gaussians together with the trainable ones; backward calls render_backward and returns the
// gradients of the trainable tensors. No Python is involved. Include only from libtorch .cpp files.
#pragma once

#include <torch/torch.h>

#include "camera/camera.hpp"
#include "refine/trainable_gaussians.hpp"
#include "render/render_options.hpp"
#include "render/render_workspace.hpp"
#include "render/splat_source.hpp"

namespace arapgs {

// What one differentiable render needs besides the trainable tensors. The workspace carries the
// forward pass's state to the backward pass, so the backward of a render must run before the
// next render on the same workspace (as it does in an optimiser step).
struct RasterizeCall {
  SplatSource fixed;           // Gaussians that are rendered but not optimised (count may be 0)
  Camera camera;
  RenderOptions options;       // rect, background, SH degree, threads
  RenderWorkspace* workspace = nullptr;
};

// (h, w, 3) render of fixed + g over the options' rect (row-major, linear RGB, not clamped);
// differentiable with respect to every tensor of g.
torch::Tensor rasterize(const TrainableGaussians& g, RasterizeCall& call);

}  // namespace arapgs
