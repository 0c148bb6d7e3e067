// exp(x) for float, branch-free so that loops calling it vectorise (libm's expf does not inline).
//
// Cephes' expf: x = n ln2 + r with |r| <= ln2/2 (ln2 split in two for an exact product), a degree-6
// polynomial for e^r, and 2^n built in the exponent bits. Relative error about 1 ulp for x in
// [-87, 88]; inputs below -87 give exp(-87) ~ 1.6e-38 (the rasterizer only cares down to ~1e-3).
#pragma once

#include <cstdint>
#include <cstring>

namespace arapgs {

#pragma omp declare simd notinbranch
inline float fast_exp(float x) {
  x = x < -87.0f ? -87.0f : x;
  x = x > 88.0f ? 88.0f : x;
  const float n = __builtin_floorf(x * 1.44269504088896341f + 0.5f);
  float r = x - n * 0.693359375f;
  r = r + n * 2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const float y = p * r * r + r + 1.0f;
  const int32_t bits = (int32_t(n) + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return y * scale;
}

}  // namespace arapgs
