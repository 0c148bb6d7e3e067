// The PlayCanvas SOG v2 layout (as @playcanvas/splat-transform 2.x reads and
// writes it): meta.json keys, image names, texel packing, the palette size, and
// the bounds a reader enforces before it allocates anything.
//
// A SOG scene is a folder (or a `.sog` zip of that folder) with `meta.json` and
// lossless WebP images holding one RGBA texel per Gaussian, row-major, in the
// writer's order (splat-transform and this engine: Morton order of the means).
//
// Quantisation, attribute by attribute (what is lossy and by how much):
//  - means: each axis as l = sign(v)·ln(1 + |v|), mapped linearly from
//    [mins, maxs] (of l, per axis, in meta.json) to 16 bits, low byte in
//    means_l.webp, high byte in means_u.webp (RGB = x, y, z). Rounded: |Δl| ≤
//    (maxs − mins) / 65535 / 2, hence |Δv| ≤ |Δl|·(1 + |v|)·e^|Δl|.
//  - quats: normalised, sign flipped so that the largest component is positive,
//    the other three times √2 (so in [−1, 1]) stored as 8 bits in RGB in w, x, y, z
//    order skipping the largest; alpha = 252 + index of the largest (w = 0).
//    Rounded: each small component is off by ≤ 1 / (255·√2); the largest is
//    rebuilt as √(1 − Σ small²).
//  - scales (log of the standard deviations) and DC colour (f_dc): one 256-entry
//    codebook each, shared by the three axes / channels; RGB hold the indices.
//    Each value takes its nearest entry: off by at most half the gap between the
//    two entries around it, or by its distance to the end entry outside them.
//  - opacity: sigmoid(opacity) as 8 bits in sh0.webp's alpha, rounded (≤ 0.5/255
//    after the sigmoid); read back as logit(clamp(b / 255, 1e−6, 1 − 1e−6)).
//  - higher SH (f_rest): a palette of `shN.count` entries (k-means over the
//    3·M-dimensional f_rest vectors, M = 3, 8, 15 for degree 1, 2, 3), each entry
//    M texels of shN_centroids.webp (RGB = the three channels of one coefficient,
//    64 entries per row), every value an index into one 256-entry codebook; a
//    16-bit label per Gaussian in shN_labels.webp (R low byte, G high byte). Lossy
//    twice: the palette (the k-means residual; none where every Gaussian keeps its
//    own entry) and the codebook (as for scales).
#pragma once

#include <cstdint>
#include <string>

namespace arapgs {
namespace sog {

constexpr int kVersion = 2;
constexpr const char* kMetaName = "meta.json";
constexpr const char* kLodMetaName = "lod-meta.json";

// Image names as splat-transform writes them (a reader follows meta.json's `files`).
constexpr const char* kMeansLowImage = "means_l.webp";
constexpr const char* kMeansHighImage = "means_u.webp";
constexpr const char* kQuatsImage = "quats.webp";
constexpr const char* kScalesImage = "scales.webp";
constexpr const char* kSh0Image = "sh0.webp";
constexpr const char* kShCentroidsImage = "shN_centroids.webp";
constexpr const char* kShLabelsImage = "shN_labels.webp";

constexpr int kCodebookSize = 256;
constexpr int kQuatTagBase = 252;          // alpha of quats.webp: 252 + index of the largest component
constexpr int kPaletteEntriesPerRow = 64;  // shN_centroids.webp: 64 entries side by side per row
constexpr int kMaxPaletteSize = 65536;     // labels are 16 bits
constexpr double kOpacityClamp = 1e-6;     // the reader's clamp before the logit

// A WebP image is at most 16383 x 16383 texels, so no valid file holds more Gaussians.
constexpr int kMaxImageSide = 16383;
constexpr int64_t kMaxCount = int64_t(kMaxImageSide) * kMaxImageSide;

// SH coefficients per channel beyond the DC term for `bands` = SH degree 1..3.
constexpr int rest_per_channel(int bands) { return (bands + 1) * (bands + 1) - 1; }

// The image size splat-transform uses for `count` Gaussians: about square, both
// sides multiples of 4.
struct ImageSize {
  int width = 0;
  int height = 0;
};
inline ImageSize image_size_for(int64_t count) {
  int64_t w = 4;
  while ((w / 4) * (w / 4) * 16 < count) w += 4;  // w = ceil(sqrt(count) / 4) * 4, without floating point
  const int64_t rows = (count + w - 1) / w;
  const int64_t h = ((rows + 3) / 4) * 4;
  return ImageSize{int(w), int(h)};
}

// The palette size splat-transform picks: 1024 · min(64, 2^floor(log2(count / 1024))),
// a power of two never above `count` (so count = 2^k · 1024 keeps every splat).
inline int palette_size_for(int64_t count) {
  if (count <= 0) return 0;
  int64_t size = 1;  // the largest power of two ≤ count, capped at 65536
  while (size * 2 <= count && size * 2 <= kMaxPaletteSize) size *= 2;
  return int(size);
}

// Texels the images of a file for `count` Gaussians may hold: room for any
// padding a writer might use, never a size the count cannot justify.
inline int64_t max_texels_for(int64_t count) { return 2 * count + 65536; }

// Bytes an image entry may declare: a lossless WebP costs at most a little over
// 4 bytes a texel.
inline int64_t max_image_bytes(int64_t texels) { return 5 * texels + (1 << 16); }

constexpr int64_t kMaxMetaBytes = 16 << 20;
constexpr int64_t kMaxLodMetaBytes = 256 << 20;

}  // namespace sog
}  // namespace arapgs
