#include "metrics/psnr.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"

namespace arapgs {

double mean_squared_error(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.channels != b.channels)
    throw InputError("psnr: images differ in size: " + std::to_string(a.width) + "x" + std::to_string(a.height) +
                     "x" + std::to_string(a.channels) + " and " + std::to_string(b.width) + "x" +
                     std::to_string(b.height) + "x" + std::to_string(b.channels));
  if (a.data.empty()) throw InputError("psnr: images are empty");
  return mean_squared_error(a.data.data(), b.data.data(), a.data.size());
}

double mean_squared_error(const float* a, const float* b, size_t count) {
  double sum = 0;
  const long n = long(count);
#pragma omp parallel for reduction(+ : sum) schedule(static) if (count >= (size_t(1) << 22))
  for (long i = 0; i < n; ++i) {
    const double d = double(a[i]) - double(b[i]);
    sum += d * d;
  }
  return sum / double(n);
}

double psnr_from_mse(double mse) {
  if (mse == 0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(1.0 / mse);
}

double psnr(const Image& a, const Image& b) { return psnr_from_mse(mean_squared_error(a, b)); }

}  // namespace arapgs
