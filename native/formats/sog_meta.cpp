#include "formats/sog_meta.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <set>

#include "core/errors.hpp"
#include "core/json_document.hpp"
#include "core/quoted.hpp"
#include "formats/zip_archive.hpp"

namespace arapgs {

using nlohmann::json;

namespace {

json parse_json(const std::vector<uint8_t>& bytes, const std::string& where) {
  return parse_json_document(reinterpret_cast<const char*>(bytes.data()), bytes.size(), where);
}

const json& member(const json& object, const char* key, const std::string& where, const std::string& parent = "") {
  const std::string name = parent.empty() ? key : parent + "." + key;
  if (!object.is_object()) throw InputError(where + ": '" + (parent.empty() ? "(top level)" : parent) + "' must be an object");
  auto it = object.find(key);
  if (it == object.end()) throw InputError(where + ": missing key '" + name + "'");
  return *it;
}

int64_t integer(const json& value, const std::string& name, const std::string& where, int64_t lo, int64_t hi) {
  int64_t v = 0;
  if (value.is_number_unsigned()) {
    const uint64_t u = value.get<uint64_t>();
    v = u > uint64_t(INT64_MAX) ? INT64_MAX : int64_t(u);
  } else if (value.is_number_integer()) {
    v = value.get<int64_t>();
  } else if (value.is_number_float() && std::floor(value.get<double>()) == value.get<double>() &&
             std::abs(value.get<double>()) < 9e18) {
    v = int64_t(value.get<double>());
  } else {
    throw InputError(where + ": '" + name + "' must be an integer");
  }
  if (v < lo || v > hi)
    throw InputError(where + ": '" + name + "' is " + std::to_string(v) + ", outside " + std::to_string(lo) + ".." +
                     std::to_string(hi));
  return v;
}

std::vector<double> numbers(const json& value, const std::string& name, const std::string& where, size_t size) {
  if (!value.is_array() || value.size() != size)
    throw InputError(where + ": '" + name + "' must be an array of " + std::to_string(size) + " numbers");
  std::vector<double> out;
  out.reserve(size);
  for (const auto& v : value) {
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw InputError(where + ": '" + name + "' must hold finite numbers only");
    out.push_back(v.get<double>());
  }
  return out;
}

Codebook1D codebook(const json& object, const std::string& parent, const std::string& where) {
  const std::vector<double> v = numbers(member(object, "codebook", where, parent), parent + ".codebook", where,
                                        sog::kCodebookSize);
  Codebook1D book;
  for (size_t i = 0; i < book.size(); ++i) book[i] = float(v[i]);  // as the reader's Float32Array holds them
  return book;
}

// `files` of a section: `size` safe relative names.
std::vector<std::string> files(const json& object, const std::string& parent, const std::string& where, size_t size) {
  const json& value = member(object, "files", where, parent);
  const std::string name = parent + ".files";
  if (!value.is_array() || value.size() != size)
    throw InputError(where + ": '" + name + "' must be an array of " + std::to_string(size) + " file names");
  std::vector<std::string> out;
  for (const auto& v : value) {
    if (!v.is_string()) throw InputError(where + ": '" + name + "' must hold strings");
    const std::string file = v.get<std::string>();
    if (!is_safe_relative_name(file))
      throw InputError(where + ": '" + name + "' names " + quote_bytes(file) + ", an absolute name or one that climbs out with '..'");
    out.push_back(file);
  }
  return out;
}

void check_version(const json& top, const std::string& where) {
  if (!top.is_object()) throw InputError(where + ": meta.json must be a JSON object");
  if (!top.contains("version"))
    throw InputError(where + ": SOG version 1 (meta.json without 'version') is not supported; only version " +
                     std::to_string(sog::kVersion) + " is (convert it with splat-transform)");
  const json& v = top["version"];
  if (!v.is_number_integer() || v.get<int64_t>() != sog::kVersion)
    throw InputError(where + ": SOG version " + excerpt(v.dump(), 40) + " is not supported; only version " +
                     std::to_string(sog::kVersion) + " is");
}

}  // namespace

SogMeta parse_sog_meta(const std::vector<uint8_t>& bytes, const std::string& where) {
  const json top = parse_json(bytes, where);
  check_version(top, where);
  SogMeta m;
  m.count = integer(member(top, "count", where), "count", where, 0, sog::kMaxCount);

  const json& means = member(top, "means", where);
  const auto mins = numbers(member(means, "mins", where, "means"), "means.mins", where, 3);
  const auto maxs = numbers(member(means, "maxs", where, "means"), "means.maxs", where, 3);
  for (int a = 0; a < 3; ++a) {
    m.mins[size_t(a)] = mins[size_t(a)];
    m.maxs[size_t(a)] = maxs[size_t(a)];
  }
  const auto means_files = files(means, "means", where, 2);
  m.means_low = means_files[0];
  m.means_high = means_files[1];

  const json& scales = member(top, "scales", where);
  m.scales = codebook(scales, "scales", where);
  m.scales_image = files(scales, "scales", where, 1)[0];
  m.quats_image = files(member(top, "quats", where), "quats", where, 1)[0];
  const json& sh0 = member(top, "sh0", where);
  m.sh0 = codebook(sh0, "sh0", where);
  m.sh0_image = files(sh0, "sh0", where, 1)[0];

  if (top.contains("shN")) {
    const json& shn = top["shN"];
    m.sh_bands = int(integer(member(shn, "bands", where, "shN"), "shN.bands", where, 1, 3));
    m.palette_count = integer(member(shn, "count", where, "shN"), "shN.count", where, 1, sog::kMaxPaletteSize);
    m.sh_codebook = codebook(shn, "shN", where);
    const auto sh_files = files(shn, "shN", where, 2);
    m.sh_centroids_image = sh_files[0];
    m.sh_labels_image = sh_files[1];
  }
  return m;
}

std::string sog_meta_json(const SogMeta& m) {
  auto book = [](const Codebook1D& b) {
    json a = json::array();
    for (float v : b) a.push_back(double(v));
    return a;
  };
  json top;
  top["version"] = sog::kVersion;
  top["asset"] = {{"generator", "arap-gs"}};
  top["count"] = m.count;
  top["means"] = {{"mins", {m.mins[0], m.mins[1], m.mins[2]}},
                  {"maxs", {m.maxs[0], m.maxs[1], m.maxs[2]}},
                  {"files", {m.means_low, m.means_high}}};
  top["scales"] = {{"codebook", book(m.scales)}, {"files", {m.scales_image}}};
  top["quats"] = {{"files", {m.quats_image}}};
  top["sh0"] = {{"codebook", book(m.sh0)}, {"files", {m.sh0_image}}};
  if (m.sh_bands > 0)
    top["shN"] = {{"count", m.palette_count},
                  {"bands", m.sh_bands},
                  {"codebook", book(m.sh_codebook)},
                  {"files", {m.sh_centroids_image, m.sh_labels_image}}};
  return top.dump();
}

namespace {
// Records, for every leaf's `lods` entry, that its level uses that file (iteratively:
// a hostile tree's depth must not exhaust the stack).
void collect_level_files(const json& tree, const std::string& where, int levels, size_t file_count,
                         std::vector<std::set<int>>& out) {
  std::vector<const json*> stack{&tree};
  while (!stack.empty()) {
    const json& node = *stack.back();
    stack.pop_back();
    if (!node.is_object()) throw InputError(where + ": 'tree' holds a node that is not an object");
    if (node.contains("children")) {
      const json& children = node["children"];
      if (!children.is_array()) throw InputError(where + ": a tree node's 'children' must be an array");
      for (const auto& child : children) stack.push_back(&child);
    }
    if (node.contains("lods")) {
      const json& lods = node["lods"];
      if (!lods.is_object()) throw InputError(where + ": a tree node's 'lods' must be an object");
      for (auto it = lods.begin(); it != lods.end(); ++it) {
        int level = -1;
        try {
          size_t used = 0;
          level = std::stoi(it.key(), &used);
          if (used != it.key().size()) level = -1;
        } catch (const std::exception&) {
          level = -1;
        }
        if (level < 0 || level >= levels)
          throw InputError(where + ": a tree node names level " + quote_bytes(it.key()) + ", outside 0.." + std::to_string(levels - 1));
        const int64_t file = integer(member(it.value(), "file", where, "lods." + it.key()), "lods." + it.key() + ".file",
                                     where, 0, int64_t(file_count) - 1);
        out[size_t(level)].insert(int(file));
      }
    }
  }
}
}  // namespace

SogLodSet parse_sog_lod_meta(const std::vector<uint8_t>& bytes, const std::string& where) {
  const json top = parse_json(bytes, where);
  if (!top.is_object()) throw InputError(where + ": lod-meta.json must be a JSON object");
  const int64_t version = integer(member(top, "version", where), "version", where, 0, INT64_MAX);
  if (version != 1)
    throw InputError(where + ": level-of-detail set version " + std::to_string(version) +
                     " is not supported; only version 1 is");
  SogLodSet set;
  set.levels = int(integer(member(top, "lodLevels", where), "lodLevels", where, 1, 1024));
  const json& names = member(top, "filenames", where);
  if (!names.is_array()) throw InputError(where + ": 'filenames' must be an array of file names");
  for (const auto& n : names) {
    if (!n.is_string()) throw InputError(where + ": 'filenames' must hold strings");
    const std::string name = n.get<std::string>();
    if (!is_safe_relative_name(name))
      throw InputError(where + ": 'filenames' names " + quote_bytes(name) + ", an absolute name or one that climbs out with '..'");
    set.filenames.push_back(name);
  }
  std::vector<std::set<int>> per_level(size_t(set.levels));
  collect_level_files(member(top, "tree", where), where, set.levels, set.filenames.size(), per_level);
  for (const auto& s : per_level) set.level_files.emplace_back(s.begin(), s.end());
  set.level_counts.assign(size_t(set.levels), -1);
  if (top.contains("counts")) {
    const json& counts = top["counts"];
    if (!counts.is_array() || counts.size() != size_t(set.levels))
      throw InputError(where + ": 'counts' must be an array of " + std::to_string(set.levels) + " integers");
    for (int l = 0; l < set.levels; ++l)
      set.level_counts[size_t(l)] = integer(counts[size_t(l)], "counts", where, 0, INT64_MAX);
  }
  return set;
}

}  // namespace arapgs
