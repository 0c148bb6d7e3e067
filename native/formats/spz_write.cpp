// Writing SPZ v3 (one gzip stream) and v4 (NGSP header, one zstd frame per
// attribute), quantised as the reference writer does (spz_layout.hpp states each
// attribute's bound), in RUB axes with no extensions and flags 0.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "formats/compression.hpp"
#include "formats/format_io.hpp"
#include "formats/spz_axes.hpp"
#include "formats/spz_layout.hpp"
#include "io/atomic_file.hpp"

namespace arapgs {
namespace {

using namespace spz;

// Compression levels. The reference writes zstd 12 and gzip 6; every level reads the
// same. For 1M Gaussians at SH degree 3 (65 MB of attributes) on one core, zstd 3 takes
// 0.6 s against 8 s at 12 for ~13% more bytes, and gzip 1 2.3 s against 7.7 s at 6 for
// ~10% more; the gzip stream is also deflated in parallel chunks.
constexpr int kZstdLevel = 3;
constexpr int kGzipLevel = 1;

uint8_t to_u8(float x) { return static_cast<uint8_t>(std::clamp(std::round(x), 0.0f, 255.0f)); }

uint8_t quantize_sh(float x, int bucket) {
  int q = static_cast<int>(std::round(x * 128.0f) + 128.0f);
  q = (q + bucket / 2) / bucket * bucket;
  return static_cast<uint8_t>(std::clamp(q, 0, 255));
}

struct Encoded {
  int fractional_bits = kDefaultFractionalBits;
  std::vector<uint8_t> streams[6];  // positions, alphas, colours, scales, rotations, SH
};

// Refuses NaN/Inf (no SPZ field can hold them) naming the file, the Gaussian and the attribute.
void check_finite(const GaussianScene& s, const std::string& path) {
  const struct {
    const float* data;
    size_t width;
    const char* name;
  } attributes[] = {{s.means.data(), 3, "position"},
                    {s.f_dc.data(), 3, "f_dc"},
                    {s.f_rest.data(), static_cast<size_t>(3 * s.sh_rest_per_channel()), "f_rest"},
                    {s.opacity.data(), 1, "opacity"},
                    {s.log_scales.data(), 3, "scale"},
                    {s.rotations.data(), 4, "rotation"}};
  for (const auto& a : attributes)
    for (size_t i = 0; i < static_cast<size_t>(s.count) * a.width; ++i)
      if (!std::isfinite(a.data[i]))
        throw InputError(path + ": Gaussian " + std::to_string(i / a.width) + " has a non-finite " + a.name +
                         "; SPZ cannot store NaN or Inf");
}

Encoded encode(const GaussianScene& s, const std::string& path, int version) {
  check_finite(s, path);
  const int64_t n = s.count;
  const int m = s.sh_rest_per_channel();
  const AxisChange change = change_rdf_to_rub();
  const float* f = change.flip;
  const float qf[3] = {f[1] * f[2], f[0] * f[2], f[0] * f[1]};
  float sign[15];
  for (int k = 0; k < m; ++k) sign[k] = sh_flip_sign(k, f);

  // The most fractional bits (up to the reference's 12) that keep every coordinate in 24 bits.
  float largest = 0;
  for (size_t i = 0; i < static_cast<size_t>(n) * 3; ++i) largest = std::max(largest, std::fabs(s.means[i]));
  Encoded e;
  while (e.fractional_bits >= 0 && std::round(largest * std::ldexp(1.0f, e.fractional_bits)) > 8388607.0f)
    --e.fractional_bits;
  if (e.fractional_bits < 0)
    throw InputError(path + ": a position coordinate of " + std::to_string(largest) +
                     " is beyond SPZ's 24-bit fixed point (|x| < 2^23)");
  const float position_scale = std::ldexp(1.0f, e.fractional_bits);

  const AttributeSizes per = attribute_sizes(version == 2 ? 2 : 3, s.sh_degree);
  const size_t sizes[6] = {per.position, per.alpha, per.color, per.scale, per.rotation, per.sh};
  for (int a = 0; a < 6; ++a) e.streams[a].resize(sizes[a] * static_cast<size_t>(n));
  uint8_t* pos = e.streams[0].data();
  uint8_t* alpha = e.streams[1].data();
  uint8_t* color = e.streams[2].data();
  uint8_t* scale = e.streams[3].data();
  uint8_t* rot = e.streams[4].data();
  uint8_t* sh = e.streams[5].data();
  const int bucket1 = 1 << (8 - kSh1Bits), bucket_rest = 1 << (8 - kShRestBits);
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      const int32_t fixed = static_cast<int32_t>(std::round(s.means[i * 3 + a] * f[a] * position_scale));
      uint8_t* b = pos + (i * 3 + a) * 3;
      b[0] = fixed & 0xff, b[1] = (fixed >> 8) & 0xff, b[2] = (fixed >> 16) & 0xff;
      scale[i * 3 + a] = to_u8((s.log_scales[i * 3 + a] + kScaleOffset) * kScaleFactor);
      color[i * 3 + a] = to_u8(s.f_dc[i * 3 + a] * (kColorScale * 255.0f) + 0.5f * 255.0f);
    }
    alpha[i] = to_u8(1.0f / (1.0f + std::exp(-s.opacity[i])) * 255.0f);

    // Quaternion: normalised, axes flipped, x, y, z, w order, smallest three.
    const float* r = s.rotations.data() + i * 4;  // w, x, y, z
    float q[4] = {r[1] * qf[0], r[2] * qf[1], r[3] * qf[2], r[0]};
    const float norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (norm > 0) {
      for (float& c : q) c /= norm;
    } else {
      q[0] = q[1] = q[2] = 0, q[3] = 1;
    }
    if (version == 2) {
      // v2: x, y, z of the quaternion with w >= 0, each (c + 1) * 127.5 in a byte.
      const float w_sign = q[3] < 0 ? -1.0f : 1.0f;
      for (int k = 0; k < 3; ++k) rot[i * 3 + k] = to_u8((q[k] * w_sign + 1.0f) * 127.5f);
    } else {
    int big = 0;
    for (int k = 1; k < 4; ++k)
      if (std::fabs(q[k]) > std::fabs(q[big])) big = k;
    const bool negate = q[big] < 0;
    uint32_t comp = static_cast<uint32_t>(big);
    for (int k = 0; k < 4; ++k) {
      if (k == big) continue;
      const uint32_t negative = (q[k] < 0) != negate;
      const uint32_t mag = static_cast<uint32_t>(511.0f * (std::fabs(q[k]) / kSqrt1_2) + 0.5f);
      comp = (comp << 10) | (negative << 9) | std::min<uint32_t>(mag, 511);
    }
    uint8_t* rb = rot + i * 4;
    rb[0] = comp & 0xff, rb[1] = (comp >> 8) & 0xff, rb[2] = (comp >> 16) & 0xff, rb[3] = (comp >> 24) & 0xff;
    }

    const float* rest = s.f_rest.data() + i * 3 * m;
    uint8_t* out = sh + i * 3 * m;  // coefficient-major, channel fastest
    for (int k = 0; k < m; ++k)
      for (int c = 0; c < 3; ++c)
        out[k * 3 + c] = quantize_sh(rest[c * m + k] * sign[k], k < 3 ? bucket1 : bucket_rest);
  }
  return e;
}

template <typename T>
void put(std::vector<uint8_t>& out, T v) {
  const size_t at = out.size();
  out.resize(at + sizeof(T));
  std::memcpy(out.data() + at, &v, sizeof(T));
}

// v2 and v3: the 16-byte header and the attribute blocks in one gzip stream.
void write_legacy(const GaussianScene& s, const Encoded& e, int version, std::vector<uint8_t>& out) {
  std::vector<uint8_t> raw;
  size_t total = kLegacyHeaderBytes;
  for (const auto& stream : e.streams) total += stream.size();
  raw.reserve(total);
  put<uint32_t>(raw, kMagic);
  put<uint32_t>(raw, static_cast<uint32_t>(version));
  put<uint32_t>(raw, static_cast<uint32_t>(s.count));
  put<uint8_t>(raw, static_cast<uint8_t>(s.sh_degree));
  put<uint8_t>(raw, static_cast<uint8_t>(e.fractional_bits));
  put<uint8_t>(raw, 0);  // flags: not antialiased, no extensions
  put<uint8_t>(raw, 0);  // reserved
  for (const auto& stream : e.streams) raw.insert(raw.end(), stream.begin(), stream.end());
  out = gzip_parallel(raw.data(), raw.size(), kGzipLevel);
}

void write_v4(const GaussianScene& s, const Encoded& e, std::vector<uint8_t>& out) {
  std::vector<uint8_t> compressed[6];
#pragma omp parallel for schedule(dynamic, 1)
  for (int a = 0; a < 6; ++a)
    if (!e.streams[a].empty()) compressed[a] = zstd_compress(e.streams[a].data(), e.streams[a].size(), kZstdLevel);
  int num_streams = 0;
  for (const auto& stream : e.streams) num_streams += !stream.empty();
  std::vector<uint8_t> head;
  put<uint32_t>(head, kMagic);
  put<uint32_t>(head, 4);
  put<uint32_t>(head, static_cast<uint32_t>(s.count));
  put<uint8_t>(head, static_cast<uint8_t>(s.sh_degree));
  put<uint8_t>(head, static_cast<uint8_t>(e.fractional_bits));
  put<uint8_t>(head, 0);  // flags: not antialiased, no extensions
  put<uint8_t>(head, static_cast<uint8_t>(num_streams));
  put<uint32_t>(head, static_cast<uint32_t>(kHeaderBytes));  // the table of contents follows the header
  head.resize(kHeaderBytes, 0);                              // reserved
  for (int a = 0; a < 6; ++a) {
    if (e.streams[a].empty()) continue;
    put<uint64_t>(head, compressed[a].size());
    put<uint64_t>(head, e.streams[a].size());
  }
  out = std::move(head);
  for (const auto& c : compressed)
    if (!c.empty()) out.insert(out.end(), c.begin(), c.end());
}

}  // namespace

std::vector<uint8_t> encode_spz_bytes(const GaussianScene& scene, const std::string& path, int version) {
  if (version < 2 || version > 4)
    throw InputError(path + ": SPZ version " + std::to_string(version) + " cannot be written (2, 3 or 4)");
  if (scene.sh_degree > 3) throw InputError(path + ": SH degree above 3 cannot be written to SPZ here");
  if (scene.count > 0xffffffffLL)
    throw InputError(path + ": " + std::to_string(scene.count) + " Gaussians are more than SPZ's 32-bit count");
  const Encoded e = encode(scene, path, version);
  std::vector<uint8_t> out;
  if (version == 4) write_v4(scene, e, out);
  else write_legacy(scene, e, version, out);
  return out;
}

void write_spz(const GaussianScene& scene, const std::string& path, int version) {
  if (version != 3 && version != 4)
    throw InputError(path + ": SPZ version " + std::to_string(version) + " cannot be written (3 or 4)");
  const std::vector<uint8_t> bytes = encode_spz_bytes(scene, path, version);
  AtomicFile file(path);
  file.write(bytes.data(), bytes.size());
  file.commit();
}

}  // namespace arapgs
