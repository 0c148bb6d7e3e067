// Niantic SPZ: the file layout and the per-attribute encodings, as the reference
// library (github.com/nianticlabs/spz, src/cc/load-spz.cc, splat-utils.h) defines
// them; splat-transform reads and writes SPZ through that library built to WASM.
//
// Versions
//   v1-v3  the whole file is one gzip stream holding a 16-byte header
//          (u32 magic "NGSP", u32 version, u32 count, u8 SH degree, u8 fractional
//          bits, u8 flags, u8 reserved) and then the attributes one after another:
//          positions, alphas, colours, scales, rotations, SH; with flag 0x2,
//          extension records follow the SH. v1 stores positions as float16
//          (6 bytes per Gaussian), v2-v3 as 24-bit fixed point; v1-v2 store
//          rotations as the first three quaternion components (3 bytes), v3 as
//          "smallest three" (4 bytes).
//   v4     a plain 32-byte header (u32 magic, u32 version = 4, u32 count, u8 SH
//          degree, u8 fractional bits, u8 flags, u8 stream count, u32 TOC offset,
//          12 reserved bytes), extension records in [32, TOC offset) when flag 0x2,
//          the table of contents (per stream u64 compressed size, u64 uncompressed
//          size) and one zstd frame per non-empty attribute, in the order above
//          (5 streams at SH degree 0, else 6). The streams end the file.
//   Extension records: u32 type, u32 payload length, payload; unknown types are
//   skipped by their length. 0xADBE0003 (SPZ_ADOBE_coordinate_system) holds a u32
//   naming the system the data is stored in (spz_axes.hpp); without it, RUB.
//
// Encodings, and what each costs when this engine writes (the reference writer's
// quantisation; bounds are on the scene's values before activation unless said):
//   position  24-bit signed fixed point, f fractional bits (the reference: 12):
//             |error| <= 2^-(f+1) per axis (1/8192 at f = 12). The reference writer
//             wraps positions at |x| >= 2048; this writer lowers f until the largest
//             |coordinate| fits, so the bound grows only for scenes that large, and
//             refuses |x| >= 2^23 (no f fits). Reading honours the file's f.
//   scale     u8 = round((log_scale + 10) * 16): |error| <= 1/32 in log scale
//             inside [-10, 5.9375]; outside that it is clamped.
//   opacity   u8 = round(sigmoid(logit) * 255): |error| <= 1/510 after the sigmoid.
//             Read as logit(b / 255) like the reference, except that b = 0 and 255
//             (whose logit is -inf / +inf) read as logit(1/510) and logit(509/510),
//             the edges of their buckets, so a scene never holds an infinity.
//   colour    u8 = round(f_dc * 0.15 * 255 + 127.5): |error| <= 0.5 / 38.25 ~ 0.0131
//             inside [-3.33, 3.33]; outside that it is clamped.
//   rotation  normalised (zero quaternion -> identity), then (v3, v4) the largest
//             component's index in 2 bits and the other three as sign + 9 bits of
//             |q_i| / sqrt(1/2): each within 0.5 * sqrt(1/2) / 511 ~ 6.9e-4; the
//             rotation angle within about 3e-3 rad. v2 (read only) stores x, y, z
//             with w >= 0 as round(q * 127.5 + 127.5). Un-normalised quaternions
//             lose their length (it never mattered: the renderer normalises).
//   SH        u8 = round(x * 128) + 128, then rounded to a multiple of 2^(8 - bits)
//             (5 bits for band 1, 4 for bands 2+, the reference's defaults) and
//             clamped to [0, 255]; read as (u8 - 128) / 128. |error| <= 4.5/128 ~
//             0.0352 in band 1 and 8.5/128 ~ 0.0664 in bands 2-3 inside [-1, 1];
//             outside that it is clamped. In the file the colour channel varies
//             fastest (coefficient-major), the scene's f_rest is channel-major.
//   flags     0x1 antialiased (written 0: the engine's scenes are plain 3DGS),
//             0x2 extension records present (written 0).
#pragma once

#include <cstddef>
#include <cstdint>

namespace arapgs::spz {

constexpr uint32_t kMagic = 0x5053474e;  // "NGSP" in file order
constexpr size_t kLegacyHeaderBytes = 16;
constexpr size_t kHeaderBytes = 32;
constexpr int kMaxFileShDegree = 4;
constexpr int kDefaultFractionalBits = 12;

constexpr uint8_t kFlagAntialiased = 0x1;
constexpr uint8_t kFlagExtensions = 0x2;

constexpr uint32_t kExtensionCoordinateSystem = 0xADBE0003u;

constexpr float kColorScale = 0.15f;
constexpr float kScaleOffset = 10.0f;
constexpr float kScaleFactor = 16.0f;
constexpr float kSqrt1_2 = 0.707106781186547524401f;
constexpr int kSh1Bits = 5;
constexpr int kShRestBits = 4;

// Room after the SH of a legacy stream for extension records; a stream inflating
// past that is a bomb (or a count or SH degree that does not match the data).
constexpr size_t kLegacySlack = 1 << 20;

// SH coefficients per channel beyond band 0.
constexpr int sh_dim(int degree) { return (degree + 1) * (degree + 1) - 1; }

// Bytes per Gaussian of each attribute, in stream order.
struct AttributeSizes {
  size_t position, alpha, color, scale, rotation, sh;
  size_t total() const { return position + alpha + color + scale + rotation + sh; }
};

inline AttributeSizes attribute_sizes(int version, int degree) {
  return AttributeSizes{version == 1 ? 6u : 9u, 1u, 3u, 3u, version >= 3 ? 4u : 3u,
                        static_cast<size_t>(sh_dim(degree)) * 3u};
}

}  // namespace arapgs::spz
