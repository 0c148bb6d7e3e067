// Eight-lane float and int vectors (GCC/Clang vector extensions; one AVX2 register each).
//
// The compositing loops are written with these rather than left to the auto-vectoriser: GCC does not
// if-convert their masked updates without -ffast-math, whose semantics the renderer must not depend on.
// All arithmetic is plain IEEE float, lane by lane, so results equal the scalar formulas.
#pragma once

#include <cstdint>
#include <cstring>

#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace arapgs::simd {

typedef float f8 __attribute__((vector_size(32)));
typedef int32_t i8 __attribute__((vector_size(32)));

constexpr int kLanes = 8;

inline f8 load(const float* p) {
  f8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline i8 load(const int32_t* p) {
  i8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(float* p, f8 v) { std::memcpy(p, &v, sizeof v); }
inline void store(int32_t* p, i8 v) { std::memcpy(p, &v, sizeof v); }

inline f8 broadcast(float x) { return f8{} + x; }
inline i8 broadcast(int32_t x) { return i8{} + x; }
inline f8 lane_index() { return f8{0, 1, 2, 3, 4, 5, 6, 7}; }

inline bool any(i8 mask) {
#if defined(__AVX__)
  return _mm256_movemask_ps(__m256(mask)) != 0;
#else
  int32_t m = 0;
  for (int i = 0; i < kLanes; ++i) m |= mask[i];
  return m != 0;
#endif
}
inline int count(i8 mask) {
  int n = 0;
  for (int i = 0; i < kLanes; ++i) n += mask[i] != 0;
  return n;
}
// Sum of the lanes in a fixed order (deterministic).
inline float sum(f8 v) { return ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7])); }

// min / max / floor as single instructions where AVX has them (same results for non-NaN inputs).
inline f8 min(f8 a, f8 b) {
#if defined(__AVX__)
  return _mm256_min_ps(a, b);
#else
  return a < b ? a : b;
#endif
}
inline f8 max(f8 a, f8 b) {
#if defined(__AVX__)
  return _mm256_max_ps(a, b);
#else
  return a > b ? a : b;
#endif
}
// 1 / x to about 1 ulp: the 12-bit hardware estimate refined by one Newton step (exact division elsewhere).
inline f8 reciprocal(f8 x) {
#if defined(__AVX__)
  const f8 r = _mm256_rcp_ps(x);
  return r * (2.f - x * r);
#else
  return 1.f / x;
#endif
}
inline f8 floor(f8 x) {
#if defined(__AVX__)
  return _mm256_floor_ps(x);
#else
  const i8 t = __builtin_convertvector(x, i8);  // truncates towards zero
  const f8 tf = __builtin_convertvector(t, f8);
  return tf > x ? tf - 1.f : tf;
#endif
}

// exp(x) lane by lane for x <= 0: Cephes' expf (x = n ln2 + r, |r| <= ln2/2, ln2 split in two,
// degree-6 polynomial, 2^n built in the exponent bits). About 1 ulp; x below -87 gives exp(-87).
inline f8 exp_nonpositive(f8 x) {
  x = max(x, broadcast(-87.0f));
  const f8 nf = floor(x * 1.44269504088896341f + 0.5f);
  f8 r = x - nf * 0.693359375f;
  r = r + nf * 2.12194440e-4f;
  f8 p = broadcast(1.9875691500e-4f);
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const f8 e = p * r * r + r + 1.0f;
  const i8 bits = (__builtin_convertvector(nf, i8) + 127) << 23;
  f8 scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return e * scale;
}

}  // namespace arapgs::simd
