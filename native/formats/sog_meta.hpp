// SOG's JSON: meta.json (version 2: the count, the means' bounds, the codebooks,
// the image names) and a level-of-detail set's lod-meta.json (the levels and which
// scenes hold each). Parsing checks every key's presence, type and size and names
// the file and the key in every error; it allocates nothing the JSON's own size
// does not back.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "formats/sog_codebook.hpp"

namespace arapgs {

struct SogMeta {
  int64_t count = 0;
  std::array<double, 3> mins{}, maxs{};  // of sign(v)·ln(1 + |v|), per axis
  std::string means_low, means_high;
  Codebook1D scales{};
  std::string scales_image;
  std::string quats_image;
  Codebook1D sh0{};
  std::string sh0_image;
  int sh_bands = 0;  // 0: no shN
  int64_t palette_count = 0;
  Codebook1D sh_codebook{};
  std::string sh_centroids_image, sh_labels_image;
};

// `where` names the file in errors (a path, or an archive and its entry).
SogMeta parse_sog_meta(const std::vector<uint8_t>& bytes, const std::string& where);
std::string sog_meta_json(const SogMeta& meta);

struct SogLodSet {
  int levels = 0;
  std::vector<std::string> filenames;          // meta.json paths, relative to lod-meta.json's folder
  std::vector<std::vector<int>> level_files;   // per level: indices into filenames, ascending
  std::vector<int64_t> level_counts;           // per level: Gaussians (from `counts`), -1 if absent
};

SogLodSet parse_sog_lod_meta(const std::vector<uint8_t>& bytes, const std::string& where);

}  // namespace arapgs
