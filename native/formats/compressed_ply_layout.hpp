// The PlayCanvas / SuperSplat "compressed.ply" layout, shared by its reader and
// writer: the element and property names, the bit packing of the four uint32
// fields, and the SH byte mapping. The arithmetic follows
// @playcanvas/splat-transform 2.7.1 (readers/decompress-ply.ts,
// writers/compressed-chunk.ts, writers/write-compressed-ply.ts) operation for
// operation, in double precision as JavaScript computes it, so that a file this
// engine writes is the file splat-transform writes and both decode it alike.
//
// Layout: `element chunk` (one per 256 consecutive splats; the last may be
// partial), float32 bounds of the chunk's positions, log-scales and (optionally)
// colours 0.5 + C0·f_dc; `element vertex`, four uint32 per splat; an optional
// `element sh` of uint8 f_rest_0 .. f_rest_{K-1}, K = 9, 24 or 45.
//
// What is lossy, and the bound per value (t = 2^bits − 1, the extent is the
// chunk's max − min along that axis):
//   position    11-10-11 bits (x, y, z), rounded: |error| ≤ extent / (2 t) per axis
//               (an extent under 1e-5 stores every splat at the minimum: ≤ extent).
//   log-scale   11-10-11 bits in log space, as position, with the chunk bounds clamped
//               to [−20, 20] (values outside land on the clamp).
//   colour      8 bits per channel inside the chunk's colour bounds (0.5 + C0·f_dc):
//               |colour error| ≤ extent / 510, so |f_dc error| ≤ extent / (510 C0).
//   opacity     sigmoid(opacity) in 8 bits: |error| ≤ 1/510 after the sigmoid. Bytes 0
//               and 255 decode to logit(1e−6) and logit(1 − 1e−6) (splat-transform
//               decodes them to ∓∞; the clamp is its own .splat reader's).
//   rotation    smallest three of the normalised quaternion, 10 bits each over
//               [−1/√2, 1/√2], the largest (made positive) rebuilt from unit length:
//               each stored component within √2/2046, so the rotation angle is
//               within 4·asin(√6/2046) ≈ 4.8e−3 rad.
//   SH          8 bits over [−4, 4] (truncated on write, bin centres on read): within
//               1/64 for bytes 1..254, within 1/32 for the end bytes; values outside
//               [−4, 4] clamp to ±4.
#pragma once


#include <cmath>
#include <cstdint>

namespace arapgs {
namespace compressed_ply {

constexpr int64_t kChunkSplats = 256;

// Chunk properties: the 12 bounds every file has, then the 6 colour bounds.
constexpr int kChunkBoundCount = 12;
constexpr int kChunkColourBoundCount = 6;
constexpr const char* kChunkProperties[kChunkBoundCount + kChunkColourBoundCount] = {
    "min_x",       "min_y",       "min_z",       "max_x",       "max_y",       "max_z",
    "min_scale_x", "min_scale_y", "min_scale_z", "max_scale_x", "max_scale_y", "max_scale_z",
    "min_r",       "min_g",       "min_b",       "max_r",       "max_g",       "max_b"};
// Offsets of each group in a chunk record of 18 floats.
constexpr int kPositionMin = 0, kPositionMax = 3, kScaleMin = 6, kScaleMax = 9, kColourMin = 12, kColourMax = 15;
constexpr int kChunkFloats = kChunkBoundCount + kChunkColourBoundCount;

constexpr int kPackedFieldCount = 4;
constexpr const char* kPackedFields[kPackedFieldCount] = {"packed_position", "packed_rotation", "packed_scale",
                                                          "packed_color"};

// splat-transform clamps the log-scale bounds because trained scenes hold −∞ scales.
constexpr double kLogScaleLimit = 20.0;
// Below this extent a chunk axis stores every splat at its minimum.
constexpr double kMinExtent = 0.00001;
// Opacity bytes 0 and 255 decode to the logit of these alphas rather than ∓∞.
constexpr double kAlphaEpsilon = 1e-6;
// SH coefficients are stored over [−kShLimit, kShLimit].
constexpr double kShLimit = 4.0;

inline double unpack_unorm(uint32_t value, int bits) {
  const uint32_t t = (1u << bits) - 1;
  return double(value & t) / double(t);
}

inline uint32_t pack_unorm(double value, int bits) {
  const double t = double((1u << bits) - 1);
  const double q = std::floor(value * t + 0.5);
  if (!(q > 0)) return 0;  // NaN too, as JavaScript's bit operators make of it
  return static_cast<uint32_t>(q > t ? t : q);
}

// x in the top 11 bits, y in the middle 10, z in the low 11.
inline void unpack_11_10_11(uint32_t v, double out[3]) {
  out[0] = unpack_unorm(v >> 21, 11);
  out[1] = unpack_unorm(v >> 11, 10);
  out[2] = unpack_unorm(v, 11);
}

inline uint32_t pack_11_10_11(double x, double y, double z) {
  return pack_unorm(x, 11) << 21 | pack_unorm(y, 10) << 11 | pack_unorm(z, 11);
}

// RGBA, red in the top byte.
inline void unpack_8888(uint32_t v, double out[4]) {
  out[0] = unpack_unorm(v >> 24, 8);
  out[1] = unpack_unorm(v >> 16, 8);
  out[2] = unpack_unorm(v >> 8, 8);
  out[3] = unpack_unorm(v, 8);
}

inline uint32_t pack_8888(double r, double g, double b, double a) {
  return pack_unorm(r, 8) << 24 | pack_unorm(g, 8) << 16 | pack_unorm(b, 8) << 8 | pack_unorm(a, 8);
}

// The index of the largest component in the top 2 bits, then the other three in
// order, each (q·√2/2 + 0.5) in 10 bits. Components are the file's rot_0..rot_3
// (w, x, y, z in the engine's convention).
inline void unpack_rotation(uint32_t v, float out[4]) {
  const double norm = 1.0 / (std::sqrt(2.0) * 0.5);
  const double a = (unpack_unorm(v >> 20, 10) - 0.5) * norm;
  const double b = (unpack_unorm(v >> 10, 10) - 0.5) * norm;
  const double c = (unpack_unorm(v, 10) - 0.5) * norm;
  const double m = std::sqrt(std::fmax(0.0, 1.0 - (a * a + b * b + c * c)));
  const uint32_t largest = v >> 30;
  const double small[3] = {a, b, c};
  for (uint32_t i = 0, s = 0; i < 4; ++i) out[i] = static_cast<float>(i == largest ? m : small[s++]);
}

// `q` need not be normalised; a zero quaternion is written as the identity (1, 0, 0, 0).
inline uint32_t pack_rotation(const float q_in[4]) {
  double q[4] = {q_in[0], q_in[1], q_in[2], q_in[3]};
  const double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (len == 0) {
    q[0] = 1, q[1] = q[2] = q[3] = 0;
  } else {
    const double inv = 1 / len;  // a reciprocal, as PlayCanvas' Quat.normalize, for the same bits
    for (double& c : q) c *= inv;
  }
  int largest = 0;
  for (int i = 1; i < 4; ++i)
    if (std::fabs(q[i]) > std::fabs(q[largest])) largest = i;
  if (q[largest] < 0)
    for (double& c : q) c = -c;
  const double norm = std::sqrt(2.0) * 0.5;
  uint32_t packed = static_cast<uint32_t>(largest);
  for (int i = 0; i < 4; ++i)
    if (i != largest) packed = (packed << 10) | pack_unorm(q[i] * norm + 0.5, 10);
  return packed;
}

// Byte v stands for the centre of its 1/32-wide bin, the end bytes for ±4.
inline float unpack_sh(uint8_t v) {
  const double n = v == 0 ? 0.0 : v == 255 ? 1.0 : (v + 0.5) / 256.0;
  return static_cast<float>((n - 0.5) * (2 * kShLimit));
}

inline uint8_t pack_sh(float value) {
  const double scaled = std::trunc((double(value) / (2 * kShLimit) + 0.5) * 256.0);
  if (!(scaled > 0)) return 0;
  return static_cast<uint8_t>(scaled > 255 ? 255 : scaled);
}

}  // namespace compressed_ply
}  // namespace arapgs
