// Writing a GaussianScene as a PlayCanvas / SuperSplat compressed PLY
// (compressed_ply_layout.hpp), as splat-transform 2.7.1 writes it: the splats
// sorted into its Morton order (so the file's order is not the scene's), cut into
// chunks of 256 consecutive splats, each chunk's position, log-scale and colour
// bounds written (all 18), the fields packed inside them, SH as uint8.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/sh_basis.hpp"
#include "formats/compressed_ply_layout.hpp"
#include "formats/format_io.hpp"
#include "formats/morton_chunk_order.hpp"
#include "io/atomic_file.hpp"

namespace arapgs {

namespace {

using namespace compressed_ply;

// The first Gaussian in [0, n) for which bad(i) holds, or -1.
template <class Bad>
int64_t first_bad(int64_t n, Bad bad) {
  int64_t first = n;
#pragma omp parallel for schedule(static) reduction(min : first)
  for (int64_t i = 0; i < n; ++i)
    if (i < first && bad(i)) first = i;
  return first == n ? -1 : first;
}

// Positions, colours and rotations are quantised inside per-chunk bounds, so one
// non-finite value would spoil its whole chunk; opacity and log-scales may be ±∞
// (the sigmoid and the ±20 clamp take those), nothing may be NaN.
void check_writable(const GaussianScene& s, const std::string& path) {
  const size_t k = static_cast<size_t>(3 * s.sh_rest_per_channel());
  struct Rule {
    const float* data;
    size_t width;
    bool allow_infinite;
    const char* what;
  } rules[] = {{s.means.data(), 3, false, "position"},      {s.f_dc.data(), 3, false, "colour (f_dc)"},
               {s.rotations.data(), 4, false, "rotation"},  {s.opacity.data(), 1, true, "opacity"},
               {s.log_scales.data(), 3, true, "log-scale"}, {s.f_rest.data(), k, true, "f_rest"}};
  for (const Rule& r : rules) {
    const int64_t bad = first_bad(s.count, [&](int64_t i) {
      for (size_t c = 0; c < r.width; ++c) {
        const float v = r.data[static_cast<size_t>(i) * r.width + c];
        if (std::isnan(v) || (!r.allow_infinite && std::isinf(v))) return true;
      }
      return false;
    });
    if (bad >= 0)
      throw InputError(path + ": cannot write Gaussian " + std::to_string(bad) + " as compressed PLY: its " + r.what +
                       " is " + (r.allow_infinite ? "NaN" : "not finite"));
  }
}

struct Range {
  double min, max;
};

// Min and max of n values (n ≥ 1).
Range range_of(const double* v, int n) {
  Range r{v[0], v[0]};
  for (int i = 1; i < n; ++i) r.min = std::min(r.min, v[i]), r.max = std::max(r.max, v[i]);
  return r;
}

// Where x lies in [min, max] as 0..1; a range under kMinExtent stores its minimum.
double normalise(double x, const Range& r) {
  if (x <= r.min) return 0;
  if (x >= r.max) return 1;
  return r.max - r.min < kMinExtent ? 0 : (x - r.min) / (r.max - r.min);
}

double sigmoid(double x) { return 1 / (1 + std::exp(-x)); }

// One chunk's splats, attribute by attribute, in double as splat-transform holds them
// after its float32 arrays; colours are 0.5 + C0·f_dc rounded to float32 as there.
struct ChunkValues {
  int n = 0;
  double position[3][kChunkSplats], log_scale[3][kChunkSplats], colour[3][kChunkSplats];
};

void gather_chunk(const GaussianScene& s, const int64_t* idx, int n, ChunkValues& v) {
  v.n = n;
  for (int j = 0; j < n; ++j) {
    const size_t i = static_cast<size_t>(idx[j]);
    for (int a = 0; a < 3; ++a) {
      v.position[a][j] = s.means[3 * i + a];
      v.log_scale[a][j] = s.log_scales[3 * i + a];
      v.colour[a][j] = static_cast<float>(double(s.f_dc[3 * i + a]) * sh::kC0 + 0.5);
    }
  }
}

// The chunk record: position, log-scale (clamped to ±20) and colour bounds.
void chunk_bounds(const ChunkValues& v, Range position[3], Range scale[3], Range colour[3], float record[]) {
  for (int a = 0; a < 3; ++a) {
    position[a] = range_of(v.position[a], v.n);
    scale[a] = range_of(v.log_scale[a], v.n);
    scale[a].min = std::clamp(scale[a].min, -kLogScaleLimit, kLogScaleLimit);
    scale[a].max = std::clamp(scale[a].max, -kLogScaleLimit, kLogScaleLimit);
    colour[a] = range_of(v.colour[a], v.n);
    record[kPositionMin + a] = static_cast<float>(position[a].min);
    record[kPositionMax + a] = static_cast<float>(position[a].max);
    record[kScaleMin + a] = static_cast<float>(scale[a].min);
    record[kScaleMax + a] = static_cast<float>(scale[a].max);
    record[kColourMin + a] = static_cast<float>(colour[a].min);
    record[kColourMax + a] = static_cast<float>(colour[a].max);
  }
}

void pack_chunk(const GaussianScene& s, const int64_t* idx, int n, float record[], uint32_t* packed) {
  ChunkValues v;
  gather_chunk(s, idx, n, v);
  Range position[3], scale[3], colour[3];
  chunk_bounds(v, position, scale, colour, record);
  for (int j = 0; j < n; ++j) {
    uint32_t* out = packed + 4 * j;
    out[0] = pack_11_10_11(normalise(v.position[0][j], position[0]), normalise(v.position[1][j], position[1]),
                           normalise(v.position[2][j], position[2]));
    out[1] = pack_rotation(&s.rotations[4 * static_cast<size_t>(idx[j])]);
    out[2] = pack_11_10_11(normalise(v.log_scale[0][j], scale[0]), normalise(v.log_scale[1][j], scale[1]),
                           normalise(v.log_scale[2][j], scale[2]));
    out[3] = pack_8888(normalise(v.colour[0][j], colour[0]), normalise(v.colour[1][j], colour[1]),
                       normalise(v.colour[2][j], colour[2]), sigmoid(s.opacity[static_cast<size_t>(idx[j])]));
  }
}

std::string header_text(int64_t chunks, int64_t splats, int sh_columns) {
  std::string h = "ply\nformat binary_little_endian 1.0\ncomment Generated by ARAP-GS\n";
  h += "element chunk " + std::to_string(chunks) + "\n";
  for (const char* p : kChunkProperties) h += std::string("property float ") + p + "\n";
  h += "element vertex " + std::to_string(splats) + "\n";
  for (const char* p : kPackedFields) h += std::string("property uint ") + p + "\n";
  if (sh_columns) {
    h += "element sh " + std::to_string(splats) + "\n";
    for (int k = 0; k < sh_columns; ++k) h += "property uchar f_rest_" + std::to_string(k) + "\n";
  }
  return h + "end_header\n";
}

}  // namespace

void write_compressed_ply(const GaussianScene& scene, const std::string& path) {
  check_writable(scene, path);
  const int64_t n = scene.count;
  const int64_t chunks = (n + kChunkSplats - 1) / kChunkSplats;
  const int sh_columns = 3 * scene.sh_rest_per_channel();
  const std::vector<int64_t> order = compressed_ply_morton_order(scene.means.data(), n);

  std::vector<float> records(static_cast<size_t>(chunks) * kChunkFloats);
  std::vector<uint32_t> packed(static_cast<size_t>(n) * kPackedFieldCount);
  std::vector<uint8_t> sh(static_cast<size_t>(n) * sh_columns);
#pragma omp parallel for schedule(static)
  for (int64_t c = 0; c < chunks; ++c) {
    const int64_t i0 = c * kChunkSplats;
    const int count = static_cast<int>(std::min(n, i0 + kChunkSplats) - i0);
    pack_chunk(scene, &order[i0], count, &records[c * kChunkFloats], &packed[i0 * kPackedFieldCount]);
    for (int64_t i = i0; sh_columns && i < i0 + count; ++i) {
      const float* rest = &scene.f_rest[static_cast<size_t>(order[i]) * sh_columns];
      for (int k = 0; k < sh_columns; ++k) sh[i * sh_columns + k] = pack_sh(rest[k]);
    }
  }

  const std::string header = header_text(chunks, n, sh_columns);
  AtomicFile out(path);
  out.write(header.data(), header.size());
  out.write(records.data(), records.size() * sizeof(float));
  out.write(packed.data(), packed.size() * sizeof(uint32_t));
  out.write(sh.data(), sh.size());
  out.commit();
}

}  // namespace arapgs
