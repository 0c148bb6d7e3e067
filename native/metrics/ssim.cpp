#include "metrics/ssim.hpp"

#include <omp.h>

#include <algorithm>
#include <memory>
#include <string>

#include "core/errors.hpp"
#include "metrics/gaussian_filter.hpp"

namespace arapgs {

namespace {

constexpr int kRadius = 5;  // 11x11 window
constexpr double kSigma = 1.5;
constexpr double kC1 = 0.01 * 0.01;
constexpr double kC2 = 0.03 * 0.03;
// Images smaller than this are processed on the calling thread: a 512x512
// image takes ~10 ms, and waking and joining threads on a busy machine can
// cost more than it saves.
constexpr size_t kParallelPixels = size_t(1) << 20;

// The SSIM terms at one pixel, from the window statistics
// (means m1, m2 and raw second moments e11 = E[x^2], e22 = E[y^2], e12 = E[xy]).
struct SsimTerms {
  double a1, a2, b1, b2;  // numerator and denominator factors
  SsimTerms(double m1, double m2, double e11, double e22, double e12)
      : a1(2 * m1 * m2 + kC1),
        a2(2 * (e12 - m1 * m2) + kC2),
        b1(m1 * m1 + m2 * m2 + kC1),
        b2((e11 - m1 * m1) + (e22 - m2 * m2) + kC2) {}
  double value() const { return (a1 * a2) / (b1 * b2); }
};

// s += w * (x, y, x^2, y^2, xy) over one row of n samples. __restrict: the
// seven rows never overlap, which lets the loop vectorise.
void accumulate_moments(double w, const double* __restrict x, const double* __restrict y, int n,
                        double* __restrict sx, double* __restrict sy, double* __restrict sxx,
                        double* __restrict syy, double* __restrict sxy) {
  for (int i = 0; i < n; ++i) {
    const double a = x[i], b = y[i];
    sx[i] += w * a;
    sy[i] += w * b;
    sxx[i] += w * a * a;
    syy[i] += w * b * b;
    sxy[i] += w * a * b;
  }
}

// Vertical Gaussian sums at `row` of x, y, x^2, y^2 and xy (zero outside the image).
void vertical_moments(const double* x, const double* y, int width, int height, int row,
                      const std::vector<double>& taps, std::vector<double>* out) {
  for (int m = 0; m < 5; ++m) std::fill(out[m].begin(), out[m].end(), 0.0);
  int k0, k1;
  taps_inside(row, height, kRadius, k0, k1);
  for (int k = k0; k <= k1; ++k) {
    const size_t offset = size_t(row + k - kRadius) * width;
    accumulate_moments(taps[k], x + offset, y + offset, width, out[0].data(), out[1].data(), out[2].data(),
                       out[3].data(), out[4].data());
  }
}

// Vertical Gaussian sums at `row` of three planes.
void vertical_sums3(const double* const* planes, int width, int height, int row, const std::vector<double>& taps,
                    std::vector<double>* out) {
  for (int m = 0; m < 3; ++m) std::fill(out[m].begin(), out[m].end(), 0.0);
  int k0, k1;
  taps_inside(row, height, kRadius, k0, k1);
  for (int k = k0; k <= k1; ++k) {
    const double w = taps[k];
    const size_t offset = size_t(row + k - kRadius) * width;
    for (int m = 0; m < 3; ++m) {
      const double* __restrict p = planes[m] + offset;
      double* __restrict o = out[m].data();
      for (int i = 0; i < width; ++i) o[i] += w * p[i];
    }
  }
}

}  // namespace

SsimEvaluator::SsimEvaluator(int width, int height, int channels)
    : width_(width), height_(height), channels_(channels), threads_(std::max(1, omp_get_max_threads())),
      taps_(gaussian_taps(kRadius, kSigma)) {
  if (width <= 0 || height <= 0 || channels <= 0)
    throw InputError("ssim: image size must be positive, got " + std::to_string(width) + "x" +
                     std::to_string(height) + "x" + std::to_string(channels));
  const size_t n = size_t(width) * height;
  for (auto* v : {&x_, &y_, &d_mu1_, &d_e11_, &d_e12_}) v->resize(n);
  rows_.resize(threads_);
  for (RowBuffers& r : rows_)
    for (int m = 0; m < 5; ++m) r.vertical[m].resize(width), r.filtered[m].resize(width);
}

void SsimEvaluator::load_channel(const float* a, const float* b, int c, ImageLayout layout) {
  const size_t n = size_t(width_) * height_;
  if (layout == ImageLayout::CHW) {
    std::copy(a + size_t(c) * n, a + size_t(c + 1) * n, x_.begin());
    std::copy(b + size_t(c) * n, b + size_t(c + 1) * n, y_.begin());
    return;
  }
  for (size_t i = 0; i < n; ++i) {
    x_[i] = a[i * channels_ + c];
    y_[i] = b[i * channels_ + c];
  }
}

double SsimEvaluator::row_sum(int row, RowBuffers& r, bool derivatives) {
  vertical_moments(x_.data(), y_.data(), width_, height_, row, taps_, r.vertical);
  for (int m = 0; m < 5; ++m) filter_row_zero_pad(r.vertical[m].data(), r.filtered[m].data(), width_, taps_);
  const double *m1 = r.filtered[0].data(), *m2 = r.filtered[1].data(), *e11 = r.filtered[2].data(),
               *e22 = r.filtered[3].data(), *e12 = r.filtered[4].data();
  double sum = 0;
  if (!derivatives) {
    for (int i = 0; i < width_; ++i) sum += SsimTerms(m1[i], m2[i], e11[i], e22[i], e12[i]).value();
    return sum;
  }
  const size_t base = size_t(row) * width_;
  for (int i = 0; i < width_; ++i) {
    const SsimTerms t(m1[i], m2[i], e11[i], e22[i], e12[i]);
    const double s = t.value(), den = t.b1 * t.b2;
    sum += s;
    // d s / d mu1, d s / d E[x^2], d s / d E[xy] (mu2, E[y^2] are constants here).
    d_mu1_[base + i] = 2 * m2[i] * (t.a2 - t.a1) / den - 2 * m1[i] * s * (1 / t.b1 - 1 / t.b2);
    d_e11_[base + i] = -s / t.b2;
    d_e12_[base + i] = 2 * t.a1 / den;
  }
  return sum;
}

double SsimEvaluator::channel_sum(bool derivatives) {
  double sum = 0;
  const bool parallel = size_t(width_) * height_ >= kParallelPixels;
#pragma omp parallel for schedule(static) reduction(+ : sum) num_threads(threads_) if (parallel)
  for (int row = 0; row < height_; ++row) sum += row_sum(row, rows_[omp_get_thread_num()], derivatives);
  return sum;
}

// d SSIM / d x = G * (ds/dmu1) + 2 x G * (ds/dE[x^2]) + y G * (ds/dE[xy]): the
// zero-padded symmetric Gaussian is its own adjoint.
void SsimEvaluator::row_gradient(int row, RowBuffers& r, int c, ImageLayout layout, double scale, float* grad_a) {
  const double* planes[3] = {d_mu1_.data(), d_e11_.data(), d_e12_.data()};
  vertical_sums3(planes, width_, height_, row, taps_, r.vertical);
  for (int m = 0; m < 3; ++m) filter_row_zero_pad(r.vertical[m].data(), r.filtered[m].data(), width_, taps_);
  const size_t n = size_t(width_) * height_, base = size_t(row) * width_;
  for (int i = 0; i < width_; ++i) {
    const size_t p = base + i;
    const double g = r.filtered[0][i] + 2 * x_[p] * r.filtered[1][i] + y_[p] * r.filtered[2][i];
    grad_a[layout == ImageLayout::CHW ? size_t(c) * n + p : p * channels_ + c] = float(g * scale);
  }
}

void SsimEvaluator::channel_gradient(int c, ImageLayout layout, double scale, float* grad_a) {
  const bool parallel = size_t(width_) * height_ >= kParallelPixels;
#pragma omp parallel for schedule(static) num_threads(threads_) if (parallel)
  for (int row = 0; row < height_; ++row) row_gradient(row, rows_[omp_get_thread_num()], c, layout, scale, grad_a);
}

double SsimEvaluator::forward(const float* a, const float* b, ImageLayout layout) {
  double sum = 0;
  for (int c = 0; c < channels_; ++c) {
    load_channel(a, b, c, layout);
    sum += channel_sum(false);
  }
  return sum / (double(width_) * height_ * channels_);
}

double SsimEvaluator::forward_backward(const float* a, const float* b, float* grad_a, ImageLayout layout) {
  const double scale = 1.0 / (double(width_) * height_ * channels_);
  double sum = 0;
  for (int c = 0; c < channels_; ++c) {
    load_channel(a, b, c, layout);
    sum += channel_sum(true);
    channel_gradient(c, layout, scale, grad_a);
  }
  return sum * scale;
}

namespace {

void check_same(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.channels != b.channels)
    throw InputError("ssim: images differ in size: " + std::to_string(a.width) + "x" + std::to_string(a.height) +
                     "x" + std::to_string(a.channels) + " and " + std::to_string(b.width) + "x" +
                     std::to_string(b.height) + "x" + std::to_string(b.channels));
}

// The evaluator of the last size used on this thread, kept for images of up to
// 1 Mpx so repeated calls reuse its planes (first touch of fresh memory costs
// more than the filtering); larger images get a fresh one.
SsimEvaluator& evaluator_for(int width, int height, int channels, std::unique_ptr<SsimEvaluator>& local) {
  thread_local std::unique_ptr<SsimEvaluator> cached;
  std::unique_ptr<SsimEvaluator>& slot = size_t(width) * height <= (size_t(1) << 20) ? cached : local;
  if (!slot || slot->width() != width || slot->height() != height || slot->channels() != channels)
    slot = std::make_unique<SsimEvaluator>(width, height, channels);
  return *slot;
}

}  // namespace

double ssim(const float* a, const float* b, int width, int height, int channels) {
  std::unique_ptr<SsimEvaluator> local;
  return evaluator_for(width, height, channels, local).forward(a, b);
}

double ssim_backward(const float* a, const float* b, int width, int height, int channels, float* grad_a) {
  std::unique_ptr<SsimEvaluator> local;
  return evaluator_for(width, height, channels, local).forward_backward(a, b, grad_a);
}

double ssim(const Image& a, const Image& b) {
  check_same(a, b);
  return ssim(a.data.data(), b.data.data(), a.width, a.height, a.channels);
}

double ssim_backward(const Image& a, const Image& b, Image& grad_a) {
  check_same(a, b);
  if (grad_a.width != a.width || grad_a.height != a.height || grad_a.channels != a.channels)
    grad_a = Image(a.width, a.height, a.channels);
  return ssim_backward(a.data.data(), b.data.data(), a.width, a.height, a.channels, grad_a.data.data());
}

}  // namespace arapgs
