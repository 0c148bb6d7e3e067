// Zero-padded Gaussian filtering, as torch.nn.functional.conv2d(x, window,
// padding=radius) computes it with a separable normalised Gaussian window:
// samples outside the image count as zero.
#pragma once

#include <vector>

namespace arapgs {

// The normalised 1D Gaussian of 2*radius+1 taps: exp(-(k - radius)^2 / (2 sigma^2)) / sum.
std::vector<double> gaussian_taps(int radius, double sigma);

// First and last tap k whose sample index centre + k - radius lies in [0, n).
inline void taps_inside(int centre, int n, int radius, int& first, int& last) {
  first = centre < radius ? radius - centre : 0;
  last = n - 1 - centre + radius < 2 * radius ? n - 1 - centre + radius : 2 * radius;
}

// out[x] = sum_k taps[k] * in[x + k - radius] over the samples inside [0, width);
// `in` and `out` are `width` doubles and must not overlap.
void filter_row_zero_pad(const double* in, double* out, int width, const std::vector<double>& taps);

}  // namespace arapgs
