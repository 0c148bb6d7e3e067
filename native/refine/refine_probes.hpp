// Entry points into the refinement's differentiable pieces for tests and tools, in plain types
// (no libtorch in this header): the 3DGS loss with its gradient, and one step's loss and
// parameter gradients through the rasterizer autograd function, exactly as the loop computes them.
#pragma once

#include <cstdint>
#include <vector>

#include "camera/camera.hpp"
#include "core/gaussian_scene.hpp"
#include "core/image.hpp"
#include "render/render_options.hpp"

namespace arapgs {

// SSIM of two (h, w, 3) images (11 x 11 Gaussian window, sigma 1.5, zero padding).
double ssim_value(const Image& a, const Image& b);

// (1 - lambda) L1 + lambda (1 - SSIM) of render vs target; with `gradient`, also d loss / d render.
double photometric_loss_value(const Image& render, const Image& target, double lambda_dssim, Image* gradient);

// Gradients of the refinement loss with respect to the attributes of the Gaussians `rows`,
// each (rows, width) row-major: means 3, log_scales 3, rotations 4, opacity 1, f_dc 3, f_rest 3M.
struct AttributeGradients {
  std::vector<float> means, log_scales, rotations, opacity, f_dc, f_rest;
};

// The loss of one refinement step: render `scene` (rows optimised, the others fixed) from `camera`
// over options' rect, compare with `target` (rect-sized), and back-propagate.
double refinement_loss_gradients(const GaussianScene& scene, const std::vector<int64_t>& rows, const Camera& camera,
                                 const RenderOptions& options, const Image& target, double lambda_dssim,
                                 AttributeGradients* gradients);

}  // namespace arapgs
