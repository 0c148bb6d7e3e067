// Writing PlayCanvas SOG v2 (sog_layout.hpp): `<folder>/meta.json` writes the
// folder (every file under a temporary name, renamed into place once all are
// written, meta.json last), `<name>.sog` the zip of it (through AtomicFile).
// Gaussians go into the images in splat-transform's Morton order of the means,
// which keeps neighbouring texels alike (smaller WebP files), and any reader sees
// the same order.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>

#include "core/errors.hpp"
#include "formats/format_io.hpp"
#include "formats/sog_codebook.hpp"
#include "formats/sog_layout.hpp"
#include "formats/sog_meta.hpp"
#include "formats/webp_image.hpp"
#include "formats/zip_archive.hpp"
#include "io/atomic_file.hpp"

namespace arapgs {

namespace {

constexpr int kPaletteIterations = 10;  // splat-transform's default (-i)
constexpr int kWebpEffort = 0;          // libwebp's fastest lossless preset: the images stay lossless either way

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
std::string dirname_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash);
}
std::string basename_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Phase timings on stderr when ARAPGS_SOG_TIMINGS is set (for measuring, not for users).
class PhaseClock {
 public:
  PhaseClock() : on_(std::getenv("ARAPGS_SOG_TIMINGS") != nullptr), last_(std::chrono::steady_clock::now()) {}
  void lap(const char* phase) {
    const auto now = std::chrono::steady_clock::now();
    if (on_) std::fprintf(stderr, "sog write: %-12s %.3f s\n", phase, std::chrono::duration<double>(now - last_).count());
    last_ = now;
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point last_;
};

void check_writable(const GaussianScene& s, const std::string& path) {
  if (s.count <= 0) throw InputError(path + ": SOG cannot hold an empty scene (no Gaussians)");
  const sog::ImageSize size = sog::image_size_for(s.count);
  if (size.width > sog::kMaxImageSide || size.height > sog::kMaxImageSide)
    throw InputError(path + ": " + std::to_string(s.count) + " Gaussians need a " + std::to_string(size.width) + "x" +
                     std::to_string(size.height) + " image, beyond WebP's 16383x16383");
  auto check = [&](const Array<float>& a, int per, const char* what) {
    for (size_t j = 0; j < a.size(); ++j)
      if (!std::isfinite(a[j]))
        throw InputError(path + ": Gaussian " + std::to_string(j / size_t(per)) + " has a non-finite " + what +
                         ", which SOG cannot store (drop non-finite rows first)");
  };
  check(s.means, 3, "position");
  check(s.f_dc, 3, "f_dc");
  check(s.opacity, 1, "opacity");
  check(s.log_scales, 3, "scale");
  check(s.rotations, 4, "rotation");
  check(s.f_rest, std::max(1, 3 * s.sh_rest_per_channel()), "f_rest");
}

// ------------------------------------------------------------------ order

// Spreads the low 10 bits of v to every third bit.
uint32_t spread_bits(uint32_t v) {
  v &= 0x3ff;
  v = (v ^ (v << 16)) & 0xff0000ff;
  v = (v ^ (v << 8)) & 0x0300f00f;
  v = (v ^ (v << 4)) & 0x030c30c3;
  v = (v ^ (v << 2)) & 0x09249249;
  return v;
}

// Stable sort of `idx` by `code` (30 bits): three 10-bit counting passes.
void radix_sort_by_code(std::vector<uint32_t>& code, uint32_t* idx, size_t n) {
  std::vector<uint32_t> code_tmp(n), idx_tmp(n);
  for (int shift = 0; shift < 30; shift += 10) {
    size_t count[1025] = {0};
    for (size_t i = 0; i < n; ++i) ++count[((code[i] >> shift) & 0x3ff) + 1];
    for (int b = 0; b < 1024; ++b) count[b + 1] += count[b];
    for (size_t i = 0; i < n; ++i) {
      const size_t to = count[(code[i] >> shift) & 0x3ff]++;
      code_tmp[to] = code[i];
      idx_tmp[to] = idx[i];
    }
    code.swap(code_tmp);
    std::copy(idx_tmp.begin(), idx_tmp.end(), idx);
  }
}

// splat-transform's order: Morton codes of 10 bits an axis inside the points'
// bounding box, stably sorted; runs of more than 256 equal codes sorted again
// inside their own box.
void sort_morton(const float* means, uint32_t* idx, size_t n) {
  if (n == 0) return;
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) lo[a] = hi[a] = means[3 * size_t(idx[0]) + size_t(a)];
  for (size_t i = 1; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      const double v = means[3 * size_t(idx[i]) + size_t(a)];
      lo[a] = std::min(lo[a], v);
      hi[a] = std::max(hi[a], v);
    }
  double mul[3];
  for (int a = 0; a < 3; ++a) mul[a] = hi[a] - lo[a] == 0 ? 0 : 1024 / (hi[a] - lo[a]);
  if (mul[0] == 0 && mul[1] == 0 && mul[2] == 0) return;  // all points identical
  std::vector<uint32_t> code(n);
  for (size_t i = 0; i < n; ++i) {
    uint32_t cell[3];
    for (int a = 0; a < 3; ++a)
      cell[a] = uint32_t(std::min(1023.0, (means[3 * size_t(idx[i]) + size_t(a)] - lo[a]) * mul[a]));
    code[i] = (spread_bits(cell[2]) << 2) + (spread_bits(cell[1]) << 1) + spread_bits(cell[0]);
  }
  radix_sort_by_code(code, idx, n);
  for (size_t start = 0, end = 1; start < n; start = end) {
    while (end < n && code[end] == code[start]) ++end;
    if (end - start > 256) sort_morton(means, idx + start, end - start);
  }
}

std::vector<uint32_t> morton_order(const GaussianScene& s) {
  std::vector<uint32_t> order(size_t(s.count));
  for (size_t i = 0; i < order.size(); ++i) order[i] = uint32_t(i);
  sort_morton(s.means.data(), order.data(), order.size());
  return order;
}

// ------------------------------------------------------------------ images

struct NamedImage {
  std::string name;
  RgbaImage image;
};

RgbaImage blank_image(sog::ImageSize size) {
  RgbaImage im;
  im.width = size.width;
  im.height = size.height;
  im.rgba.assign(size_t(size.width) * size_t(size.height) * 4, 0);
  return im;
}

double to_log_domain(double v) { return v < 0 ? -std::log1p(-v) : std::log1p(v); }

uint8_t unit_to_byte(double u) { return uint8_t(std::lround(std::min(255.0, std::max(0.0, u * 255.0)))); }

// means_l / means_u: 16 bits an axis between the log-domain bounds, rounded.
void encode_means(const GaussianScene& s, const std::vector<uint32_t>& order, sog::ImageSize size, SogMeta& meta,
                  std::vector<NamedImage>& out) {
  RgbaImage low = blank_image(size), high = blank_image(size);
  for (int a = 0; a < 3; ++a) {
    float lo = s.means[size_t(a)], hi = lo;
    for (int64_t i = 0; i < s.count; ++i) {
      lo = std::min(lo, s.means[size_t(3 * i + a)]);
      hi = std::max(hi, s.means[size_t(3 * i + a)]);
    }
    meta.mins[size_t(a)] = to_log_domain(lo);
    meta.maxs[size_t(a)] = to_log_domain(hi);
    const double base = meta.mins[size_t(a)], span = meta.maxs[size_t(a)] - base;
#pragma omp parallel for schedule(static)
    for (int64_t t = 0; t < s.count; ++t) {
      const double l = to_log_domain(s.means[size_t(3 * order[size_t(t)] + a)]);
      const long q = span > 0 ? std::lround(std::min(65535.0, std::max(0.0, 65535.0 * (l - base) / span))) : 0;
      low.rgba[size_t(4 * t + a)] = uint8_t(q & 0xff);
      high.rgba[size_t(4 * t + a)] = uint8_t(q >> 8);
    }
  }
#pragma omp parallel for schedule(static)
  for (int64_t t = 0; t < s.count; ++t) low.rgba[size_t(4 * t + 3)] = high.rgba[size_t(4 * t + 3)] = 255;
  meta.means_low = sog::kMeansLowImage;
  meta.means_high = sog::kMeansHighImage;
  out.push_back({meta.means_low, std::move(low)});
  out.push_back({meta.means_high, std::move(high)});
}

// quats: smallest three of the normalised quaternion (largest made positive) times √2, rounded to 8 bits.
void encode_quats(const GaussianScene& s, const std::vector<uint32_t>& order, sog::ImageSize size, SogMeta& meta,
                  std::vector<NamedImage>& out) {
  static constexpr int kOthers[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  RgbaImage im = blank_image(size);
  const double sqrt2 = std::sqrt(2.0);
#pragma omp parallel for schedule(static)
  for (int64_t t = 0; t < s.count; ++t) {
    const float* r = s.rotations.data() + 4 * size_t(order[size_t(t)]);
    double q[4] = {r[0], r[1], r[2], r[3]};
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (norm > 0) {
      for (double& c : q) c /= norm;
    } else {
      q[0] = 1, q[1] = q[2] = q[3] = 0;  // no rotation: identity
    }
    int largest = 0;
    for (int c = 1; c < 4; ++c)
      if (std::abs(q[c]) > std::abs(q[largest])) largest = c;
    const double sign = q[largest] < 0 ? -1.0 : 1.0;
    uint8_t* texel = im.rgba.data() + 4 * t;
    for (int j = 0; j < 3; ++j) texel[j] = unit_to_byte(sign * q[kOthers[largest][j]] * sqrt2 * 0.5 + 0.5);
    texel[3] = uint8_t(sog::kQuatTagBase + largest);
  }
  meta.quats_image = sog::kQuatsImage;
  out.push_back({meta.quats_image, std::move(im)});
}

// A codebook over the three columns of an N x 3 attribute, and each value's index in RGB.
RgbaImage encode_through_codebook(const Array<float>& values, const std::vector<uint32_t>& order, sog::ImageSize size,
                                  Codebook1D& book) {
  const int64_t n = int64_t(order.size());
  book = fit_codebook_1d(values.data(), 3 * n);
  std::vector<uint8_t> labels(size_t(3 * n));
  label_values(book, values.data(), 3 * n, labels.data());
  RgbaImage im = blank_image(size);
#pragma omp parallel for schedule(static)
  for (int64_t t = 0; t < n; ++t) {
    const size_t src = size_t(order[size_t(t)]);
    for (int c = 0; c < 3; ++c) im.rgba[size_t(4 * t + c)] = labels[3 * src + size_t(c)];
    im.rgba[size_t(4 * t + 3)] = 255;
  }
  return im;
}

void encode_scales(const GaussianScene& s, const std::vector<uint32_t>& order, sog::ImageSize size, SogMeta& meta,
                   std::vector<NamedImage>& out) {
  meta.scales_image = sog::kScalesImage;
  out.push_back({meta.scales_image, encode_through_codebook(s.log_scales, order, size, meta.scales)});
}

// sh0: the DC colour through its codebook in RGB, sigmoid(opacity) in alpha.
void encode_colour_and_opacity(const GaussianScene& s, const std::vector<uint32_t>& order, sog::ImageSize size,
                               SogMeta& meta, std::vector<NamedImage>& out) {
  RgbaImage im = encode_through_codebook(s.f_dc, order, size, meta.sh0);
#pragma omp parallel for schedule(static)
  for (int64_t t = 0; t < s.count; ++t)
    im.rgba[size_t(4 * t + 3)] = unit_to_byte(1 / (1 + std::exp(-double(s.opacity[size_t(order[size_t(t)])]))));
  meta.sh0_image = sog::kSh0Image;
  out.push_back({meta.sh0_image, std::move(im)});
}

// shN: the palette (k-means over f_rest), its values through one codebook, a 16-bit label per Gaussian.
void encode_sh(const GaussianScene& s, const std::vector<uint32_t>& order, sog::ImageSize size, SogMeta& meta,
               std::vector<NamedImage>& out, PhaseClock& clock) {
  const int m = s.sh_rest_per_channel(), dims = 3 * m;
  const ShPalette palette =
      fit_sh_palette(s.f_rest.data(), s.count, dims, sog::palette_size_for(s.count), kPaletteIterations);
  clock.lap("sh palette");
  meta.sh_codebook = fit_codebook_1d(palette.centroids.data(), palette.entries * dims);
  std::vector<uint8_t> values(palette.centroids.size());
  label_values(meta.sh_codebook, palette.centroids.data(), int64_t(values.size()), values.data());

  const int64_t rows = (palette.entries + sog::kPaletteEntriesPerRow - 1) / sog::kPaletteEntriesPerRow;
  RgbaImage centroids = blank_image({sog::kPaletteEntriesPerRow * m, int(rows)});
  for (int64_t e = 0; e < palette.entries; ++e)
    for (int k = 0; k < m; ++k) {
      uint8_t* texel = centroids.rgba.data() + 4 * (e * m + k);
      for (int c = 0; c < 3; ++c) texel[c] = values[size_t(e * dims + c * m + k)];
      texel[3] = 255;
    }
  RgbaImage labels = blank_image(size);
#pragma omp parallel for schedule(static)
  for (int64_t t = 0; t < s.count; ++t) {
    const uint32_t label = palette.labels[size_t(order[size_t(t)])];
    labels.rgba[size_t(4 * t)] = uint8_t(label & 0xff);
    labels.rgba[size_t(4 * t + 1)] = uint8_t(label >> 8);
    labels.rgba[size_t(4 * t + 3)] = 255;
  }
  meta.sh_bands = s.sh_degree;
  meta.palette_count = palette.entries;
  meta.sh_centroids_image = sog::kShCentroidsImage;
  meta.sh_labels_image = sog::kShLabelsImage;
  out.push_back({meta.sh_centroids_image, std::move(centroids)});
  out.push_back({meta.sh_labels_image, std::move(labels)});
}

// Every image as lossless WebP (in parallel), then meta.json: the files of the scene, meta.json last.
std::vector<ZipEntry> encoded_files(const std::vector<NamedImage>& images, const SogMeta& meta, const std::string& path) {
  std::vector<ZipEntry> files(images.size() + 1);
  std::vector<std::exception_ptr> failures(images.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (int j = 0; j < int(images.size()); ++j) {
    try {
      files[size_t(j)].name = images[size_t(j)].name;
      files[size_t(j)].data = encode_webp_lossless(images[size_t(j)].image, kWebpEffort, path + ": " + images[size_t(j)].name);
    } catch (...) {
      failures[size_t(j)] = std::current_exception();
    }
  }
  for (auto& f : failures)
    if (f) std::rethrow_exception(f);
  const std::string json = sog_meta_json(meta);
  files.back().name = sog::kMetaName;
  files.back().data.assign(json.begin(), json.end());
  return files;
}

// ------------------------------------------------------------------ output

bool is_directory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// The folder form: every file under a temporary name first, then all renamed into
// place (meta.json last, so a reader never meets a meta.json newer than its images).
// A failure before the renames leaves nothing, not even a folder this call made.
void write_folder(const std::string& meta_path, const std::vector<ZipEntry>& files) {
  const std::string folder = dirname_of(meta_path).empty() ? "." : dirname_of(meta_path);
  bool created = false;
  if (!is_directory(folder)) {
    if (::mkdir(folder.c_str(), 0777) != 0)
      throw OutputError(meta_path + ": cannot create the folder " + folder + " (" + std::strerror(errno) + ")");
    created = true;
  }
  try {
    std::vector<std::unique_ptr<AtomicFile>> outputs;
    for (const auto& f : files) {
      outputs.push_back(std::make_unique<AtomicFile>(folder + "/" + f.name));
      outputs.back()->write(f.data.data(), f.data.size());
    }
    for (auto& o : outputs) o->commit();
  } catch (...) {
    if (created) ::rmdir(folder.c_str());  // only succeeds while empty: nothing was committed
    throw;
  }
}

void write_zip(const std::string& path, const std::vector<ZipEntry>& files) {
  const std::vector<uint8_t> bytes = build_stored_zip(files, path);
  AtomicFile out(path);
  out.write(bytes.data(), bytes.size());
  out.commit();
}

}  // namespace

void write_sog(const GaussianScene& scene, const std::string& path) {
  const bool zip = ends_with(path, ".sog");
  if (!zip && basename_of(path) != sog::kMetaName)
    throw InputError(path + ": a SOG output is named <name>.sog (a zip) or <folder>/meta.json (a folder)");
  check_writable(scene, path);
  PhaseClock clock;
  const std::vector<uint32_t> order = morton_order(scene);
  clock.lap("order");
  const sog::ImageSize size = sog::image_size_for(scene.count);
  SogMeta meta;
  meta.count = scene.count;
  std::vector<NamedImage> images;
  encode_means(scene, order, size, meta, images);
  encode_quats(scene, order, size, meta, images);
  clock.lap("means+quats");
  encode_scales(scene, order, size, meta, images);
  encode_colour_and_opacity(scene, order, size, meta, images);
  clock.lap("codebooks");
  if (scene.sh_degree > 0) encode_sh(scene, order, size, meta, images, clock);
  const std::vector<ZipEntry> files = encoded_files(images, meta, path);
  clock.lap("webp");
  if (zip)
    write_zip(path, files);
  else
    write_folder(path, files);
  clock.lap("write");
}

}  // namespace arapgs
