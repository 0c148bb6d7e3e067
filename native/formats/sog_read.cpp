// Reading PlayCanvas SOG v2 (sog_layout.hpp): a folder with meta.json, a path to
// meta.json itself, a `.sog` zip of that folder, or a lod-meta.json
// level-of-detail set (one level, all its scenes joined). The decoding follows
// splat-transform's reader arithmetic (in double, stored as float), so both read
// a file to the same floats; where splat-transform would quietly substitute
// (an unknown quaternion tag, a label outside the palette) this reader refuses
// the file as corrupt.
#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <exception>
#include <map>
#include <utility>

#include "core/errors.hpp"
#include "core/quoted.hpp"
#include "formats/format_io.hpp"
#include "formats/sog_files.hpp"
#include "formats/sog_layout.hpp"
#include "formats/sog_meta.hpp"
#include "formats/webp_image.hpp"

namespace arapgs {

namespace {

bool is_directory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}
bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}
std::string dirname_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash);
}
std::string basename_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}
std::string joined(const std::string& folder, const std::string& name) {
  return folder.empty() ? name : folder + "/" + name;
}

// ------------------------------------------------------------------ images

struct SogImages {
  RgbaImage means_low, means_high, quats, scales, sh0, sh_centroids, sh_labels;
};

// One image to load: its name, where it goes, and the texel counts it must lie in.
struct ImageJob {
  const std::string* name;
  RgbaImage* out;
  int64_t min_texels, max_texels;
  int required_width;  // 0: any
  std::vector<uint8_t> bytes;
};

// Reads every image's bytes, checks each one's declared size against the count
// before decoding anything, then decodes them in parallel.
SogImages load_images(SogFiles& files, const SogMeta& meta) {
  SogImages im;
  const int64_t per_splat_max = sog::max_texels_for(meta.count);
  std::vector<ImageJob> jobs = {
      {&meta.means_low, &im.means_low, meta.count, per_splat_max, 0, {}},
      {&meta.means_high, &im.means_high, meta.count, per_splat_max, 0, {}},
      {&meta.quats_image, &im.quats, meta.count, per_splat_max, 0, {}},
      {&meta.scales_image, &im.scales, meta.count, per_splat_max, 0, {}},
      {&meta.sh0_image, &im.sh0, meta.count, per_splat_max, 0, {}},
  };
  if (meta.sh_bands > 0) {
    const int m = sog::rest_per_channel(meta.sh_bands);
    const int64_t rows = (meta.palette_count + sog::kPaletteEntriesPerRow - 1) / sog::kPaletteEntriesPerRow;
    const int64_t max_rows = sog::kMaxPaletteSize / sog::kPaletteEntriesPerRow;
    jobs.push_back({&meta.sh_centroids_image, &im.sh_centroids, rows * sog::kPaletteEntriesPerRow * m,
                    max_rows * sog::kPaletteEntriesPerRow * m, sog::kPaletteEntriesPerRow * m, {}});
    jobs.push_back({&meta.sh_labels_image, &im.sh_labels, meta.count, per_splat_max, 0, {}});
  }
  for (auto& job : jobs) {
    const std::string what = files.where(*job.name);
    job.bytes = files.read(*job.name, sog::max_image_bytes(job.max_texels));
    int w = 0, h = 0;
    webp_image_size(job.bytes.data(), job.bytes.size(), what, w, h);
    const int64_t texels = int64_t(w) * h;
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    if (job.required_width && w != job.required_width)
      throw InputError(what + ": image is " + size + "; a palette of " + std::to_string(meta.sh_bands) +
                       " SH bands needs width " + std::to_string(job.required_width));
    if (texels < job.min_texels)
      throw InputError(what + ": image is " + size + " = " + std::to_string(texels) + " texels, fewer than the " +
                       std::to_string(job.min_texels) + " the scene needs (count " + std::to_string(meta.count) +
                       (job.required_width ? ", palette " + std::to_string(meta.palette_count) : std::string()) + ")");
    if (texels > job.max_texels)
      throw InputError(what + ": image is " + size + ", far more texels than a scene of " +
                       std::to_string(meta.count) + " Gaussians can use (at most " + std::to_string(job.max_texels) +
                       ")");
  }
  std::vector<std::exception_ptr> failures(jobs.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (int j = 0; j < int(jobs.size()); ++j) {
    try {
      *jobs[size_t(j)].out = decode_webp_rgba(jobs[size_t(j)].bytes.data(), jobs[size_t(j)].bytes.size(),
                                              files.where(*jobs[size_t(j)].name));
    } catch (...) {
      failures[size_t(j)] = std::current_exception();
    }
  }
  for (auto& f : failures)
    if (f) std::rethrow_exception(f);
  return im;
}

// ------------------------------------------------------------------ attributes

// sign(l)·(e^|l| − 1), the inverse of the writer's sign(v)·ln(1 + |v|).
double from_log_domain(double l) {
  const double e = std::exp(std::abs(l)) - 1;
  return l < 0 ? -e : e;
}

void decode_means(const SogMeta& meta, const RgbaImage& low, const RgbaImage& high, GaussianScene& s) {
  for (int a = 0; a < 3; ++a) {
    const double lo = meta.mins[size_t(a)];
    const double span = (meta.maxs[size_t(a)] - lo) != 0 ? meta.maxs[size_t(a)] - lo : 1.0;
    const uint8_t* l = low.rgba.data() + a;
    const uint8_t* h = high.rgba.data() + a;
#pragma omp parallel for schedule(static)
    for (int64_t i = 0; i < s.count; ++i) {
      const int q = l[4 * i] | (h[4 * i] << 8);
      s.means[size_t(3 * i + a)] = float(from_log_domain(lo + span * (q / 65535.0)));
    }
  }
}

void decode_quats(const RgbaImage& image, const std::string& where, GaussianScene& s) {
  static constexpr int kOthers[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  const double sqrt2 = std::sqrt(2.0);
  int64_t bad = s.count;
#pragma omp parallel for schedule(static) reduction(min : bad)
  for (int64_t i = 0; i < s.count; ++i) {
    const uint8_t* t = image.rgba.data() + 4 * i;
    const int largest = t[3] - sog::kQuatTagBase;
    if (largest < 0 || largest > 3) {
      bad = std::min(bad, i);
      continue;
    }
    double q[4] = {0, 0, 0, 0};
    for (int j = 0; j < 3; ++j) q[kOthers[largest][j]] = (t[j] / 255.0 * 2 - 1) / sqrt2;
    const double rest = 1 - (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    q[largest] = std::sqrt(std::max(0.0, rest));
    for (int c = 0; c < 4; ++c) s.rotations[size_t(4 * i + c)] = float(q[c]);
  }
  if (bad < s.count)
    throw InputError(where + ": texel " + std::to_string(bad) + " has quaternion tag " +
                     std::to_string(image.rgba[size_t(4 * bad + 3)]) + " (alpha must be 252..255): corrupt");
}

void decode_scales(const SogMeta& meta, const RgbaImage& image, GaussianScene& s) {
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < s.count; ++i)
    for (int a = 0; a < 3; ++a) s.log_scales[size_t(3 * i + a)] = meta.scales[image.rgba[size_t(4 * i + a)]];
}

// Opacity is stored after the sigmoid; the logit of a clamped value brings it back.
double logit_of_byte(int b) {
  const double y = std::min(1 - sog::kOpacityClamp, std::max(sog::kOpacityClamp, b / 255.0));
  return std::log(y / (1 - y));
}

void decode_colour_and_opacity(const SogMeta& meta, const RgbaImage& image, GaussianScene& s) {
  float logit[256];
  for (int b = 0; b < 256; ++b) logit[b] = float(logit_of_byte(b));
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < s.count; ++i) {
    const uint8_t* t = image.rgba.data() + 4 * i;
    for (int c = 0; c < 3; ++c) s.f_dc[size_t(3 * i + c)] = meta.sh0[t[c]];
    s.opacity[size_t(i)] = logit[t[3]];
  }
}

// f_rest from the palette entry each label names: entry e's coefficient k is
// texel e·M + k of shN_centroids.webp (64 entries a row), RGB the three channels.
void decode_sh(const SogMeta& meta, const RgbaImage& centroids, const RgbaImage& labels, const std::string& where,
               GaussianScene& s) {
  const int m = sog::rest_per_channel(meta.sh_bands);
  int64_t bad = s.count;
#pragma omp parallel for schedule(static) reduction(min : bad)
  for (int64_t i = 0; i < s.count; ++i) {
    const int64_t label = labels.rgba[size_t(4 * i)] | (labels.rgba[size_t(4 * i + 1)] << 8);
    if (label >= meta.palette_count) {
      bad = std::min(bad, i);
      continue;
    }
    float* out = s.f_rest.data() + size_t(i) * 3 * m;
    for (int k = 0; k < m; ++k) {
      const uint8_t* t = centroids.rgba.data() + 4 * (label * m + k);
      for (int c = 0; c < 3; ++c) out[c * m + k] = meta.sh_codebook[t[c]];
    }
  }
  if (bad < s.count) {
    const int label = labels.rgba[size_t(4 * bad)] | (labels.rgba[size_t(4 * bad + 1)] << 8);
    throw InputError(where + ": texel " + std::to_string(bad) + " has palette label " + std::to_string(label) +
                     ", outside the palette of " + std::to_string(meta.palette_count) + " entries: corrupt");
  }
}

// ------------------------------------------------------------------ scenes

// Bytes the scene's files take on disk: meta.json and every image it names.
uint64_t scene_bytes_on_disk(const SogFiles& files, const std::string& meta_name, const SogMeta& meta) {
  uint64_t bytes = files.stored_bytes(meta_name);
  for (const std::string* name : {&meta.means_low, &meta.means_high, &meta.quats_image, &meta.scales_image,
                                  &meta.sh0_image})
    bytes += files.stored_bytes(*name);
  if (meta.sh_bands > 0) bytes += files.stored_bytes(meta.sh_centroids_image) + files.stored_bytes(meta.sh_labels_image);
  return bytes;
}

// `bytes_on_disk` (optional) receives what the scene's files take on disk.
GaussianScene read_one_scene(SogFiles& files, const std::string& meta_name, DecodeBudget& budget,
                             uint64_t* bytes_on_disk = nullptr) {
  const SogMeta meta = parse_sog_meta(files.read(meta_name, sog::kMaxMetaBytes), files.where(meta_name));
  const uint64_t bytes = scene_bytes_on_disk(files, meta_name, meta);
  // Before any image is read: a constant lossless WebP of any size takes ~30 bytes.
  budget.admit(meta.count, meta.sh_bands, bytes);
  if (bytes_on_disk) *bytes_on_disk = bytes;
  const SogImages im = load_images(files, meta);  // every size checked: the count is backed by the images
  GaussianScene s;
  s.allocate(meta.count, meta.sh_bands, false);
  decode_means(meta, im.means_low, im.means_high, s);
  decode_quats(im.quats, files.where(meta.quats_image), s);
  decode_scales(meta, im.scales, s);
  decode_colour_and_opacity(meta, im.sh0, s);
  if (meta.sh_bands > 0) decode_sh(meta, im.sh_centroids, im.sh_labels, files.where(meta.sh_labels_image), s);
  return s;
}

// One scene after another, in one scene (all of the same SH degree).
GaussianScene joined_scenes(const std::vector<GaussianScene>& parts, const std::string& where) {
  int64_t total = 0;
  for (const auto& p : parts) {
    total += p.count;
    if (p.sh_degree != parts.front().sh_degree)
      throw InputError(where + ": the scenes of one level hold different SH degrees (" +
                       std::to_string(parts.front().sh_degree) + " and " + std::to_string(p.sh_degree) + ")");
  }
  GaussianScene out;
  out.allocate(total, parts.empty() ? 0 : parts.front().sh_degree, false);
  int64_t at = 0;
  for (const auto& p : parts) {
    const size_t n = size_t(p.count), o = size_t(at);
    const size_t rest = size_t(3 * out.sh_rest_per_channel());
    std::memcpy(out.means.data() + 3 * o, p.means.data(), 3 * n * sizeof(float));
    std::memcpy(out.f_dc.data() + 3 * o, p.f_dc.data(), 3 * n * sizeof(float));
    std::memcpy(out.opacity.data() + o, p.opacity.data(), n * sizeof(float));
    std::memcpy(out.log_scales.data() + 3 * o, p.log_scales.data(), 3 * n * sizeof(float));
    std::memcpy(out.rotations.data() + 4 * o, p.rotations.data(), 4 * n * sizeof(float));
    if (rest) std::memcpy(out.f_rest.data() + rest * o, p.f_rest.data(), rest * n * sizeof(float));
    at += p.count;
  }
  return out;
}

bool is_sog_zip_name(const std::string& path) { return path.size() > 4 && path.compare(path.size() - 4, 4, ".sog") == 0; }

// A scene named by a path relative to a LOD set's folder: a meta.json folder or a .sog zip.
GaussianScene read_named_scene(const std::string& path, DecodeBudget& budget, uint64_t* bytes_on_disk) {
  if (is_sog_zip_name(path)) {
    auto files = open_sog_zip(path);
    return read_one_scene(*files, sog::kMetaName, budget, bytes_on_disk);
  }
  auto files = open_sog_folder(dirname_of(path));
  return read_one_scene(*files, basename_of(path), budget, bytes_on_disk);
}

// A level must not read one file twice (under one name or two): that is no LOD set a
// writer makes, and would let a small file declare any number of Gaussians.
void refuse_repeated_files(const std::string& lod_meta_path, const SogLodSet& set, const std::vector<int>& indices) {
  std::map<std::pair<dev_t, ino_t>, std::string> seen;
  for (int f : indices) {
    const std::string& name = set.filenames[size_t(f)];
    struct stat st {};
    if (::stat(joined(dirname_of(lod_meta_path), name).c_str(), &st) != 0) continue;  // the read says it is missing
    const auto [it, added] = seen.emplace(std::make_pair(st.st_dev, st.st_ino), name);
    if (!added)
      throw InputError(lod_meta_path + ": one level names the same scene file twice (" + quote_bytes(it->second) +
                       " and " + quote_bytes(name) + ")");
  }
}

GaussianScene read_lod_level(const std::string& lod_meta_path, int lod_level, SceneReadInfo& info,
                             DecodeBudget& budget) {
  auto folder = open_sog_folder(dirname_of(lod_meta_path));
  const SogLodSet set = parse_sog_lod_meta(folder->read(basename_of(lod_meta_path), sog::kMaxLodMetaBytes),
                                           lod_meta_path);
  const int level = lod_level < 0 ? 0 : lod_level;  // level 0 is the finest
  if (level >= set.levels)
    throw InputError(lod_meta_path + ": level-of-detail level " + std::to_string(level) +
                     " does not exist; the set has levels 0.." + std::to_string(set.levels - 1));
  const auto& file_indices = set.level_files[size_t(level)];
  if (file_indices.empty())
    throw InputError(lod_meta_path + ": level " + std::to_string(level) + " names no scene in 'tree'");
  refuse_repeated_files(lod_meta_path, set, file_indices);
  std::vector<GaussianScene> parts;
  uint64_t total_bytes = 0;
  int64_t total_count = 0;
  for (int f : file_indices) {
    uint64_t bytes = 0;
    parts.push_back(read_named_scene(joined(dirname_of(lod_meta_path), set.filenames[size_t(f)]), budget, &bytes));
    total_bytes += bytes;
    total_count += parts.back().count;
    budget.admit(total_count, parts.back().sh_degree, total_bytes);  // max_gaussians counts the whole level
  }
  GaussianScene scene = joined_scenes(parts, lod_meta_path);
  const int64_t expected = set.level_counts[size_t(level)];
  if (expected >= 0 && expected != scene.count)
    throw InputError(lod_meta_path + ": level " + std::to_string(level) + " should hold " + std::to_string(expected) +
                     " Gaussians ('counts'), its scenes hold " + std::to_string(scene.count));
  info.lod_levels = set.levels;
  info.detail = "sog v2 (folder), LOD " + std::to_string(level) + " of " + std::to_string(set.levels);
  return scene;
}

void refuse_level_of_single_scene(const std::string& path, int lod_level) {
  if (lod_level > 0)
    throw InputError(path + ": level-of-detail level " + std::to_string(lod_level) +
                     " does not exist; a single SOG scene has only level 0");
}

}  // namespace

GaussianScene read_sog(const std::string& path, int lod_level, SceneReadInfo& info, DecodeBudget& budget) {
  info.format = SceneFormat::Sog;
  info.lod_levels = 0;
  std::string lod_meta, folder, meta_name = sog::kMetaName;
  if (is_directory(path)) {
    if (exists(joined(path, sog::kMetaName)))
      folder = path;
    else if (exists(joined(path, sog::kLodMetaName)))
      lod_meta = joined(path, sog::kLodMetaName);
    else
      throw InputError(path + ": a folder without meta.json or lod-meta.json is not a SOG scene");
  } else if (basename_of(path) == sog::kLodMetaName) {
    lod_meta = path;
  } else if (basename_of(path) == sog::kMetaName) {
    folder = dirname_of(path);
  }
  if (!lod_meta.empty()) return read_lod_level(lod_meta, lod_level, info, budget);
  refuse_level_of_single_scene(path, lod_level);
  if (!folder.empty() || basename_of(path) == sog::kMetaName) {
    auto files = open_sog_folder(folder);
    info.detail = "sog v2 (folder)";
    return read_one_scene(*files, meta_name, budget);
  }
  auto files = open_sog_zip(path);
  info.detail = "sog v2 (zip)";
  return read_one_scene(*files, meta_name, budget);
}

}  // namespace arapgs
