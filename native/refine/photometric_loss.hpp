// The 3DGS training loss, (1 - l) L1 + l (1 - SSIM) with l = 0.2, in libtorch (differentiable).
// SSIM as in the 3DGS reference: 11 x 11 Gaussian window (sigma 1.5), zero padding, C1 = 0.01^2,
// C2 = 0.03^2, mean over pixels and channels. Include only from libtorch .cpp files.
#pragma once

#include <torch/torch.h>

namespace arapgs {

// Mean SSIM of two (h, w, 3) images.
torch::Tensor ssim(const torch::Tensor& a, const torch::Tensor& b);

// (1 - lambda) mean|render - target| + lambda (1 - SSIM(render, target)); both (h, w, 3).
torch::Tensor photometric_loss(const torch::Tensor& render, const torch::Tensor& target, double lambda_dssim);

}  // namespace arapgs
