#include "refine/photometric_loss.hpp"

#include <cmath>

namespace arapgs {

namespace {

constexpr int kWindow = 11;
constexpr double kSigma = 1.5;

// The normalised 1D Gaussian of the window, as a (15, 1, 1, 11) row kernel and a (15, 1, 11, 1)
// column kernel for a depthwise convolution of the 15 stacked maps. The 11 x 11 window is their
// outer product, so the two passes equal the 2D convolution (zero padding included: the row pass
// is zero outside the image rows, where the column pass reads its padding).
const torch::Tensor& window_rows() {
  static const torch::Tensor row = [] {
    torch::Tensor g = torch::empty({kWindow}, torch::kFloat32);
    for (int i = 0; i < kWindow; ++i) {
      const double x = i - kWindow / 2;
      g[i] = float(std::exp(-x * x / (2 * kSigma * kSigma)));
    }
    return (g / g.sum()).view({1, 1, 1, kWindow}).expand({15, 1, 1, kWindow}).contiguous();
  }();
  return row;
}

const torch::Tensor& window_columns() {
  static const torch::Tensor column = window_rows().view({15, 1, kWindow, 1}).contiguous();
  return column;
}

// Gaussian-weighted local means of (1, 15, h, w) maps.
torch::Tensor blur(const torch::Tensor& x) {
  const torch::Tensor none;
  const std::vector<int64_t> one{1, 1}, pad_row{0, kWindow / 2}, pad_column{kWindow / 2, 0};
  const torch::Tensor rows = torch::conv2d(x, window_rows(), none, one, torch::IntArrayRef(pad_row), one, 15);
  return torch::conv2d(rows, window_columns(), none, one, torch::IntArrayRef(pad_column), one, 15);
}

}  // namespace

torch::Tensor ssim(const torch::Tensor& a, const torch::Tensor& b) {
  const torch::Tensor x = a.permute({2, 0, 1}).unsqueeze(0), y = b.permute({2, 0, 1}).unsqueeze(0);
  const torch::Tensor means = blur(torch::cat({x, y, x * x, y * y, x * y}, 1));  // one pass for all five
  const torch::Tensor mu_x = means.slice(1, 0, 3), mu_y = means.slice(1, 3, 6);
  const torch::Tensor mu_xx = mu_x * mu_x, mu_yy = mu_y * mu_y, mu_xy = mu_x * mu_y;
  const torch::Tensor var_x = means.slice(1, 6, 9) - mu_xx, var_y = means.slice(1, 9, 12) - mu_yy;
  const torch::Tensor cov = means.slice(1, 12, 15) - mu_xy;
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
