#include "metrics/gaussian_filter.hpp"

#include <algorithm>
#include <cmath>

namespace arapgs {

std::vector<double> gaussian_taps(int radius, double sigma) {
  std::vector<double> g(2 * radius + 1);
  double sum = 0;
  for (int k = -radius; k <= radius; ++k) sum += g[k + radius] = std::exp(-double(k * k) / (2 * sigma * sigma));
  for (double& v : g) v /= sum;
  return g;
}

void filter_row_zero_pad(const double* in, double* out, int width, const std::vector<double>& taps) {
  const int r = int(taps.size()) / 2;
  const int inner_begin = std::min(r, width), inner_end = std::max(inner_begin, width - r);
  auto border = [&](int x) {
    int k0, k1;
    taps_inside(x, width, r, k0, k1);
    double acc = 0;
    for (int k = k0; k <= k1; ++k) acc += taps[k] * in[x + k - r];
    out[x] = acc;
  };
  for (int x = 0; x < inner_begin; ++x) border(x);
  // Interior: tap by tap over contiguous samples (vectorises over x).
  std::fill(out + inner_begin, out + inner_end, 0.0);
  for (int k = 0; k <= 2 * r; ++k) {
    const double w = taps[k];
    const double* src = in + k - r;
    for (int x = inner_begin; x < inner_end; ++x) out[x] += w * src[x];
  }
  for (int x = inner_end; x < width; ++x) border(x);
}

}  // namespace arapgs
