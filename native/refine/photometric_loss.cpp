#include "refine/photometric_loss.hpp"

#include <cmath>

namespace arapgs {

namespace {

constexpr int kWindow = 11;
constexpr double kSigma = 1.5;

// (3, 1, 11, 11) normalised Gaussian window for a depthwise convolution.
torch::Tensor ssim_window() {
  static const torch::Tensor window = [] {
    torch::Tensor g = torch::empty({kWindow}, torch::kFloat32);
    for (int i = 0; i < kWindow; ++i) {
      const double x = i - kWindow / 2;
      g[i] = float(std::exp(-x * x / (2 * kSigma * kSigma)));
    }
    g = g / g.sum();
    return torch::outer(g, g).expand({3, 1, kWindow, kWindow}).contiguous();
  }();
  return window;
}

torch::Tensor blur(const torch::Tensor& x) {
  return torch::conv2d(x, ssim_window(), {}, 1, kWindow / 2, 1, 3);
}

}  // namespace

torch::Tensor ssim(const torch::Tensor& a, const torch::Tensor& b) {
  const torch::Tensor x = a.permute({2, 0, 1}).unsqueeze(0), y = b.permute({2, 0, 1}).unsqueeze(0);
  const torch::Tensor mu_x = blur(x), mu_y = blur(y);
  const torch::Tensor mu_xx = mu_x * mu_x, mu_yy = mu_y * mu_y, mu_xy = mu_x * mu_y;
  const torch::Tensor var_x = blur(x * x) - mu_xx, var_y = blur(y * y) - mu_yy, cov = blur(x * y) - mu_xy;
  const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
  const torch::Tensor map = ((2 * mu_xy + c1) * (2 * cov + c2)) / ((mu_xx + mu_yy + c1) * (var_x + var_y + c2));
  return map.mean();
}

torch::Tensor photometric_loss(const torch::Tensor& render, const torch::Tensor& target, double lambda_dssim) {
  const torch::Tensor l1 = (render - target).abs().mean();
  if (lambda_dssim == 0) return l1;
  return (1 - lambda_dssim) * l1 + lambda_dssim * (1 - ssim(render, target));
}

}  // namespace arapgs
