#include "spatial/morton.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace arapgs {

namespace {

// Spreads the low 10 bits of v so that there are two zero bits between each.
uint32_t spread_bits_10(uint32_t v) {
  v &= 0x3ff;
  v = (v | (v << 16)) & 0x030000ff;
  v = (v | (v << 8)) & 0x0300f00f;
  v = (v | (v << 4)) & 0x030c30c3;
  v = (v | (v << 2)) & 0x09249249;
  return v;
}

template <class T>
std::vector<uint32_t> morton_codes(const T* p, int64_t n) {
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<double>::max();
    hi[a] = -std::numeric_limits<double>::max();
  }
  for (int64_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], double(p[3 * i + a]));
      hi[a] = std::max(hi[a], double(p[3 * i + a]));
    }
  double scale[3];
  for (int a = 0; a < 3; ++a) scale[a] = hi[a] > lo[a] ? 1023.0 / (hi[a] - lo[a]) : 0.0;
  std::vector<uint32_t> codes(static_cast<size_t>(n));
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    uint32_t code = 0;
    for (int a = 0; a < 3; ++a) {
      double c = (double(p[3 * i + a]) - lo[a]) * scale[a];
      code |= spread_bits_10(static_cast<uint32_t>(std::clamp(c, 0.0, 1023.0))) << a;
    }
    codes[i] = code;
  }
  return codes;
}

// Stable LSD radix sort of indices by 30-bit codes, two passes of 15 bits.
std::vector<int64_t> radix_order(const std::vector<uint32_t>& codes) {
  const size_t n = codes.size();
  std::vector<int64_t> order(n), tmp(n);
  for (size_t i = 0; i < n; ++i) order[i] = static_cast<int64_t>(i);
  constexpr int kBits = 15;
  constexpr size_t kBuckets = size_t(1) << kBits;
  std::vector<size_t> count(kBuckets);
  for (int pass = 0; pass < 2; ++pass) {
    const int shift = pass * kBits;
    std::fill(count.begin(), count.end(), 0);
    for (size_t i = 0; i < n; ++i) ++count[(codes[i] >> shift) & (kBuckets - 1)];
    size_t sum = 0;
    for (auto& c : count) {
      size_t v = c;
      c = sum;
      sum += v;
    }
    for (size_t i = 0; i < n; ++i) {
      const int64_t idx = order[i];
      tmp[count[(codes[idx] >> shift) & (kBuckets - 1)]++] = idx;
    }
    order.swap(tmp);
  }
  return order;
}

}  // namespace

std::vector<int64_t> morton_order(const float* points, int64_t n) {
  return radix_order(morton_codes(points, n));
}
std::vector<int64_t> morton_order(const double* points, int64_t n) {
  return radix_order(morton_codes(points, n));
}

}  // namespace arapgs
