// Structural similarity (SSIM) as the 3DGS training code computes it
// (graphdeco-inria gaussian-splatting, utils/loss_utils.py `ssim`):
//
//   11x11 Gaussian window, sigma 1.5, normalised to sum 1, applied to each channel
//   separately with zero padding of 5 pixels (conv2d padding = 5), so border
//   pixels see a window partly filled with zeros; C1 = 0.01^2, C2 = 0.03^2
//   (data range 1); the result is the mean of the SSIM map over every pixel and
//   channel. Computed in double precision.
//
// SsimEvaluator also gives the gradient of the mean SSIM with respect to the
// first image, for losses such as 0.8 L1 + 0.2 (1 - SSIM).
#pragma once

#include <vector>

#include "core/image.hpp"

namespace arapgs {

// Memory order of a float image: HWC = value(x, y, c) at (y*W + x)*C + c (the
// Image struct's order); CHW = at (c*H + y)*W + x (a torch tensor's order).
enum class ImageLayout { HWC, CHW };

class SsimEvaluator {
 public:
  // Allocates the work planes for images of this size (channels >= 1).
  SsimEvaluator(int width, int height, int channels);

  // Mean SSIM of a against b; both width*height*channels floats in `layout`.
  // Does not allocate.
  double forward(const float* a, const float* b, ImageLayout layout = ImageLayout::HWC);

  // Mean SSIM, and its gradient d SSIM / d a written into grad_a (same size
  // and layout as a). Does not allocate.
  double forward_backward(const float* a, const float* b, float* grad_a, ImageLayout layout = ImageLayout::HWC);

  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }

 private:
  // Per-thread rows: vertical sums and their horizontal filtering, 5 of each.
  struct RowBuffers {
    std::vector<double> vertical[5], filtered[5];
  };
  void load_channel(const float* a, const float* b, int c, ImageLayout layout);
  // Sum of the SSIM map over the channel in x_, y_; with `derivatives`, also
  // fills d_mu1_, d_e11_, d_e12_.
  double channel_sum(bool derivatives);
  double row_sum(int row, RowBuffers& buffers, bool derivatives);
  void channel_gradient(int c, ImageLayout layout, double scale, float* grad_a);
  void row_gradient(int row, RowBuffers& buffers, int c, ImageLayout layout, double scale, float* grad_a);

  int width_, height_, channels_, threads_;
  std::vector<double> taps_;
  std::vector<double> x_, y_;                  // (H*W) the channel of a and of b
  std::vector<double> d_mu1_, d_e11_, d_e12_;  // (H*W) d ssim_map / d statistic, per pixel
  std::vector<RowBuffers> rows_;               // one per thread
};

// One-call forms on HWC float buffers (width*height*channels each). They reuse a
// per-thread evaluator for images of up to 1 Mpx, so repeated calls at one size
// do not allocate.
double ssim(const float* a, const float* b, int width, int height, int channels);
double ssim_backward(const float* a, const float* b, int width, int height, int channels, float* grad_a);

// Convenience forms on Image (same size and channel count, else InputError).
double ssim(const Image& a, const Image& b);
// Returns mean SSIM; grad_a gets d SSIM / d a (same shape as a).
double ssim_backward(const Image& a, const Image& b, Image& grad_a);

}  // namespace arapgs
