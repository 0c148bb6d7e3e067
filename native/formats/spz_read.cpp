// Reading SPZ v1-v4 (spz_layout.hpp has the layout and the encodings). The header's
// count is admitted to the memory rule (io/decode_budget.hpp: the decoded scene at
// most 64 times the file's size) before any stream is inflated; then a legacy stream
// gets the exact bound the count and SH degree allow, and a v4 file's streams must
// hold exactly what its header describes. So no header can make the reader allocate
// more than a fixed multiple of the file's size.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "formats/byte_reader.hpp"
#include "formats/compression.hpp"
#include "formats/format_io.hpp"
#include "formats/spz_axes.hpp"
#include "formats/spz_layout.hpp"
#include "io/mapped_file.hpp"

namespace arapgs {
namespace {

using namespace spz;

// The attribute bytes of a file, once located and checked.
struct Packed {
  int version = 0;
  int degree = 0;
  int fractional_bits = 0;
  int64_t count = 0;
  uint32_t coordinate_system = kRUB;
  const uint8_t* positions = nullptr;
  const uint8_t* alphas = nullptr;
  const uint8_t* colors = nullptr;
  const uint8_t* scales = nullptr;
  const uint8_t* rotations = nullptr;
  const uint8_t* sh = nullptr;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw InputError(path + ": " + what); }

void check_header_fields(const std::string& path, int version, int degree, int fractional_bits) {
  if (degree > kMaxFileShDegree)
    fail(path, "SPZ v" + std::to_string(version) + " header says SH degree " + std::to_string(degree) +
                   ", but SPZ holds at most degree 4");
  if (fractional_bits > 23)
    fail(path, "SPZ header says " + std::to_string(fractional_bits) +
                   " fractional bits for 24-bit positions (at most 23)");
}

// Extension records in [begin, end): a coordinate system is taken, anything else
// skipped by its length.
void read_extensions(const std::string& path, const uint8_t* data, size_t size, Packed& packed) {
  ByteReader r(data, size, path + ": extension records");
  while (r.remaining() > 0) {
    const uint32_t type = r.read<uint32_t>("extension type");
    const uint32_t length = r.read<uint32_t>("extension length");
    const uint8_t* payload = r.take(length, "extension payload");
    if (type == kExtensionCoordinateSystem) {
      if (length < 4) fail(path, "the coordinate-system extension has a " + std::to_string(length) + "-byte payload");
      uint32_t system;
      std::memcpy(&system, payload, 4);
      if (system > kMaxCoordinateSystem)
        fail(path, "the coordinate-system extension names unknown system " + std::to_string(system));
      packed.coordinate_system = system == 0 ? kRUB : system;
    }
  }
}

Packed locate_legacy(const std::string& path, const uint8_t* data, size_t size, std::vector<uint8_t>& inflated,
                     DecodeBudget& budget) {
  const std::vector<uint8_t> head = gunzip_prefix(data, size, kLegacyHeaderBytes, path);
  if (head.size() < kLegacyHeaderBytes)
    fail(path, "truncated: the gzip stream ends inside the 16-byte SPZ header (" + std::to_string(head.size()) +
                   " bytes)");
  ByteReader h(head.data(), head.size(), path);
  const uint32_t magic = h.read<uint32_t>("magic");
  const uint32_t version = h.read<uint32_t>("version");
  const uint32_t count = h.read<uint32_t>("count");
  const int degree = h.read<uint8_t>("SH degree");
  const int fractional_bits = h.read<uint8_t>("fractional bits");
  const uint8_t flags = h.read<uint8_t>("flags");
  if (magic != kMagic) fail(path, "a gzip file whose contents do not start with the SPZ magic \"NGSP\"");
  if (version < 1 || version > 3)
    fail(path, "unsupported SPZ version " + std::to_string(version) +
                   " inside gzip (gzip holds v1-v3; v4 files start with \"NGSP\")");
  check_header_fields(path, static_cast<int>(version), degree, fractional_bits);

  const AttributeSizes per = attribute_sizes(static_cast<int>(version), degree);
  const uint64_t need = kLegacyHeaderBytes + static_cast<uint64_t>(count) * per.total();
  budget.admit(count, degree < 3 ? degree : 3, size);
  const bool extensions = (flags & kFlagExtensions) != 0;
  // The bound the header allows, plus room for extension records (and to tell a wrong SH
  // degree, a few bytes too many, from a bomb).
  inflated = gunzip(data, size, need + kLegacySlack, path);
  if (inflated.size() < need)
    fail(path, "truncated: the gzip stream holds " + std::to_string(inflated.size()) + " bytes, but " +
                   std::to_string(count) + " Gaussians at SH degree " + std::to_string(degree) + " need " +
                   std::to_string(need));
  if (inflated.size() > need && !extensions)
    fail(path, "the gzip stream holds " + std::to_string(inflated.size() - need) +
                   " bytes more than the header's count and SH degree describe (the SH degree does not match "
                   "the data)");

  Packed p;
  p.version = static_cast<int>(version);
  p.degree = degree;
  p.fractional_bits = fractional_bits;
  p.count = count;
  const uint8_t* c = inflated.data() + kLegacyHeaderBytes;
  const size_t n = count;
  p.positions = c, c += n * per.position;
  p.alphas = c, c += n * per.alpha;
  p.colors = c, c += n * per.color;
  p.scales = c, c += n * per.scale;
  p.rotations = c, c += n * per.rotation;
  p.sh = c, c += n * per.sh;
  if (extensions) read_extensions(path, c, inflated.data() + inflated.size() - c, p);
  return p;
}

Packed locate_v4(const std::string& path, const uint8_t* data, size_t size, std::vector<uint8_t> (&streams)[6],
                 DecodeBudget& budget) {
  ByteReader h(data, size, path);
  h.read<uint32_t>("magic");
  const uint32_t version = h.read<uint32_t>("version");
  if (version != 4)
    fail(path, "unsupported SPZ version " + std::to_string(version) + " after \"NGSP\" (this reader knows v4; "
               "v1-v3 are gzip files)");
  const uint32_t count = h.read<uint32_t>("count");
  const int degree = h.read<uint8_t>("SH degree");
  const int fractional_bits = h.read<uint8_t>("fractional bits");
  const uint8_t flags = h.read<uint8_t>("flags");
  const int num_streams = h.read<uint8_t>("stream count");
  const uint32_t toc_offset = h.read<uint32_t>("table-of-contents offset");
  h.take(12, "reserved header bytes");
  check_header_fields(path, 4, degree, fractional_bits);
  budget.admit(count, degree < 3 ? degree : 3, size);

  const AttributeSizes per = attribute_sizes(4, degree);
  const size_t sizes[6] = {per.position, per.alpha, per.color, per.scale, per.rotation, per.sh};
  const char* names[6] = {"positions", "alphas", "colours", "scales", "rotations", "SH"};
  // Only non-empty attributes have a stream (no SH stream at degree 0; none at all for 0 Gaussians).
  int expected_streams = 0;
  for (size_t s : sizes) expected_streams += (s * count > 0);
  if (num_streams != expected_streams)
    fail(path, "the SPZ v4 header says " + std::to_string(num_streams) + " streams, but " + std::to_string(count) +
                   " Gaussians at SH degree " + std::to_string(degree) + " have " + std::to_string(expected_streams));
  if (toc_offset < kHeaderBytes || toc_offset > size)
    fail(path, "the table-of-contents offset " + std::to_string(toc_offset) + " is outside the file (" +
                   std::to_string(size) + " bytes)");

  Packed p;
  p.version = 4;
  p.degree = degree;
  p.fractional_bits = fractional_bits;
  p.count = count;
  if (flags & kFlagExtensions) read_extensions(path, data + kHeaderBytes, toc_offset - kHeaderBytes, p);

  ByteReader toc(data, size, path);
  toc.take(toc_offset, "header and extensions");
  uint64_t compressed[6] = {}, uncompressed[6] = {};
  int stream_of[6];
  for (int a = 0, s = 0; a < 6; ++a) {
    stream_of[a] = -1;
    if (sizes[a] * count == 0) continue;
    stream_of[a] = s++;
    compressed[a] = toc.read<uint64_t>("table of contents");
    uncompressed[a] = toc.read<uint64_t>("table of contents");
    const uint64_t want = static_cast<uint64_t>(count) * sizes[a];
    if (uncompressed[a] != want)
      fail(path, "the table of contents says the " + std::string(names[a]) + " stream holds " +
                     std::to_string(uncompressed[a]) + " bytes, but " + std::to_string(count) +
                     " Gaussians at SH degree " + std::to_string(degree) + " need " + std::to_string(want));
  }
  size_t offset = toc.position();
  const uint8_t* begin[6] = {};
  for (int a = 0; a < 6; ++a) {
    if (stream_of[a] < 0) continue;
    if (compressed[a] > size - offset)
      fail(path, "truncated: the " + std::string(names[a]) + " stream needs " + std::to_string(compressed[a]) +
                     " bytes at offset " + std::to_string(offset) + ", but the file ends at " + std::to_string(size));
    begin[a] = data + offset;
    offset += compressed[a];
  }
  if (offset != size)
    fail(path, std::to_string(size - offset) + " bytes after the last stream the table of contents describes");

  std::string errors[6];
#pragma omp parallel for schedule(dynamic, 1)
  for (int a = 0; a < 6; ++a) {
    if (stream_of[a] < 0) continue;
    try {
      streams[a] = zstd_decompress_exact(begin[a], compressed[a], uncompressed[a],
                                         path + ": the " + std::string(names[a]) + " stream");
    } catch (const std::exception& e) {
      errors[a] = e.what();
    }
  }
  for (const std::string& e : errors)
    if (!e.empty()) throw InputError(e);
  p.positions = streams[0].data();
  p.alphas = streams[1].data();
  p.colors = streams[2].data();
  p.scales = streams[3].data();
  p.rotations = streams[4].data();
  p.sh = streams[5].data();
  return p;
}

float half_to_float(uint16_t h) {
  const uint32_t sign = (h >> 15) & 1u, exponent = (h >> 10) & 0x1fu, mantissa = h & 0x3ffu;
  float v;
  if (exponent == 0) v = std::ldexp(static_cast<float>(mantissa), -24);
  else if (exponent == 31) v = mantissa ? NAN : INFINITY;
  else v = std::ldexp(static_cast<float>(mantissa | 0x400u), static_cast<int>(exponent) - 25);
  return sign ? -v : v;
}

// Opacity bytes 0 and 255 have an infinite logit; they read as their buckets' edges.
float alpha_to_logit(uint8_t b) {
  float p = b / 255.0f;
  if (b == 0) p = 1.0f / 510.0f;
  if (b == 255) p = 509.0f / 510.0f;
  return std::log(p / (1.0f - p));
}

GaussianScene decode(const Packed& p) {
  GaussianScene scene;
  const int degree = p.degree < 3 ? p.degree : 3;
  scene.allocate(p.count, degree, false);
  const int64_t n = p.count;
  const int file_dim = sh_dim(p.degree), m = scene.sh_rest_per_channel();
  const float position_scale = 1.0f / static_cast<float>(1 << p.fractional_bits);
  const bool float16 = p.version == 1, smallest_three = p.version >= 3;
  float* means = scene.means.data();
  float* f_dc = scene.f_dc.data();
  float* rest = scene.f_rest.data();
  float* opacity = scene.opacity.data();
  float* log_scales = scene.log_scales.data();
  float* rot = scene.rotations.data();
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      if (float16) {
        uint16_t h;
        std::memcpy(&h, p.positions + (i * 3 + a) * 2, 2);
        means[i * 3 + a] = half_to_float(h);
      } else {
        const uint8_t* b = p.positions + (i * 3 + a) * 3;
        int32_t v = static_cast<int32_t>(b[0] | (b[1] << 8) | (b[2] << 16));
        if (v & 0x800000) v -= 0x1000000;  // sign-extend 24 bits
        means[i * 3 + a] = static_cast<float>(v) * position_scale;
      }
      log_scales[i * 3 + a] = p.scales[i * 3 + a] / kScaleFactor - kScaleOffset;
      f_dc[i * 3 + a] = (p.colors[i * 3 + a] / 255.0f - 0.5f) / kColorScale;
    }
    opacity[i] = alpha_to_logit(p.alphas[i]);
    float q[4];  // x, y, z, w, as the file orders them
    if (smallest_three) {
      const uint8_t* b = p.rotations + i * 4;
      uint32_t comp = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<uint32_t>(b[3]) << 24);
      const int largest = static_cast<int>(comp >> 30);
      float sum = 0;
      for (int k = 3; k >= 0; --k) {
        if (k == largest) continue;
        const uint32_t mag = comp & 511u, negative = (comp >> 9) & 1u;
        comp >>= 10;
        q[k] = kSqrt1_2 * static_cast<float>(mag) / 511.0f * (negative ? -1.0f : 1.0f);
        sum += q[k] * q[k];
      }
      q[largest] = std::sqrt(std::fmax(0.0f, 1.0f - sum));
    } else {
      const uint8_t* b = p.rotations + i * 3;
      float sum = 0;
      for (int k = 0; k < 3; ++k) {
        q[k] = b[k] / 127.5f - 1.0f;
        sum += q[k] * q[k];
      }
      q[3] = std::sqrt(std::fmax(0.0f, 1.0f - sum));
    }
    rot[i * 4 + 0] = q[3], rot[i * 4 + 1] = q[0], rot[i * 4 + 2] = q[1], rot[i * 4 + 3] = q[2];
    const uint8_t* sh = p.sh + i * file_dim * 3;  // coefficient-major, channel fastest
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < m; ++k) rest[(i * 3 + c) * m + k] = (sh[k * 3 + c] - 128.0f) / 128.0f;
  }
  return scene;
}

}  // namespace

GaussianScene read_spz(const std::string& path, SceneReadInfo& info, DecodeBudget& budget) {
  const MappedFile file(path);
  return decode_spz_bytes(reinterpret_cast<const uint8_t*>(file.data()), file.size(), path, info, budget);
}

GaussianScene decode_spz_bytes(const uint8_t* data, size_t size, const std::string& path, SceneReadInfo& info,
                               DecodeBudget& budget) {
  Packed packed;
  std::vector<uint8_t> inflated;
  std::vector<uint8_t> streams[6];
  uint32_t magic = 0;
  if (size >= 4) std::memcpy(&magic, data, 4);
  if (magic == kMagic) {
    if (size < kHeaderBytes)
      fail(path, "truncated: the SPZ v4 header needs 32 bytes, the file has " + std::to_string(size));
    packed = locate_v4(path, data, size, streams, budget);
  } else if (is_gzip(data, size)) {
    packed = locate_legacy(path, data, size, inflated, budget);
  } else {
    fail(path, "not an SPZ file (it starts with neither \"NGSP\" nor a gzip header)");
  }
  GaussianScene scene = decode(packed);
  change_axes(scene, change_to_rdf(packed.coordinate_system));
  info.detail = "spz v" + std::to_string(packed.version);
  if (packed.degree > 3) info.detail += ", SH degree " + std::to_string(packed.degree) + " read as 3";
  if (packed.coordinate_system != kRUB)
    info.detail += std::string(", stored ") + coordinate_system_name(packed.coordinate_system);
  return scene;
}

}  // namespace arapgs
