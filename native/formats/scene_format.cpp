#include "formats/scene_format.hpp"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "core/errors.hpp"

namespace arapgs {
namespace {

bool ends_with(const std::string& s, const char* suffix) {
  const size_t n = std::strlen(suffix);
  if (s.size() < n) return false;
  for (size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - n + i])) != suffix[i]) return false;
  return true;
}

std::string basename_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

bool is_directory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool is_regular_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// The first bytes of a file, enough to tell the formats apart (a PLY header up to its
// end_header fits in 64 KiB for every real file; a longer one is still read as PLY).
std::string head_of(const std::string& path, size_t bytes, long long* file_size) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path + ": cannot open the file (" + std::strerror(errno) + ")");
  std::string head(bytes, '\0');
  head.resize(std::fread(head.data(), 1, bytes, f));
  std::fseek(f, 0, SEEK_END);
  *file_size = std::ftell(f);
  std::fclose(f);
  return head;
}

SceneFormat ply_variant(const std::string& head) {
  // compressed.ply declares a "chunk" element before its vertices.
  const size_t end = head.find("end_header");
  const std::string header = head.substr(0, end);
  return header.find("\nelement chunk ") != std::string::npos ? SceneFormat::CompressedPly : SceneFormat::Ply;
}

}  // namespace

const char* scene_format_name(SceneFormat format) {
  switch (format) {
    case SceneFormat::Ply: return "ply";
    case SceneFormat::CompressedPly: return "compressed-ply";
    case SceneFormat::Splat: return "splat";
    case SceneFormat::Spz: return "spz";
    case SceneFormat::Sog: return "sog";
  }
  return "?";
}

SceneFormat parse_scene_format(const std::string& name, const std::string& what) {
  for (SceneFormat f : {SceneFormat::Ply, SceneFormat::CompressedPly, SceneFormat::Splat, SceneFormat::Spz,
                        SceneFormat::Sog})
    if (name == scene_format_name(f)) return f;
  throw InputError(what + ": unknown splat format '" + name + "' (expected ply, compressed-ply, splat, spz or sog)");
}

SceneFormat detect_scene_format(const std::string& path) {
  if (is_directory(path)) {
    if (is_regular_file(path + "/meta.json") || is_regular_file(path + "/lod-meta.json")) return SceneFormat::Sog;
    throw InputError(path + ": a folder without meta.json or lod-meta.json is not a SOG scene");
  }
  long long size = 0;
  const std::string head = head_of(path, 1 << 16, &size);
  const auto* b = reinterpret_cast<const unsigned char*>(head.data());
  if (head.size() >= 4 && head.compare(0, 4, "ply\n") == 0) return ply_variant(head);
  if (head.size() >= 5 && head.compare(0, 5, "ply\r\n") == 0) return ply_variant(head);
  if (head.size() >= 4 && head.compare(0, 4, "NGSP") == 0) return SceneFormat::Spz;
  if (head.size() >= 2 && b[0] == 0x1f && b[1] == 0x8b) return SceneFormat::Spz;  // v1-v3: one gzip stream
  if (head.size() >= 4 && head.compare(0, 4, "PK\x03\x04") == 0) return SceneFormat::Sog;
  if (basename_of(path) == "meta.json" || basename_of(path) == "lod-meta.json") return SceneFormat::Sog;
  // .splat has no magic: its name and a whole number of 32-byte records are all there is.
  if (ends_with(path, ".splat")) {
    if (size % 32 != 0)
      throw InputError(path + ": a .splat file holds 32 bytes per splat, but this one has " + std::to_string(size) +
                       " bytes (truncated or not a .splat file)");
    return SceneFormat::Splat;
  }
  if (head.empty()) throw InputError(path + ": the file is empty");
  throw InputError(path + ": not a splat file this reader knows (PLY, compressed PLY, SPZ, SOG or .splat)");
}

SceneFormat scene_format_for_output(const std::string& path) {
  if (ends_with(path, ".compressed.ply")) return SceneFormat::CompressedPly;
  if (ends_with(path, ".ply")) return SceneFormat::Ply;
  if (ends_with(path, ".splat")) return SceneFormat::Splat;
  if (ends_with(path, ".spz")) return SceneFormat::Spz;
  if (ends_with(path, ".sog") || basename_of(path) == "meta.json") return SceneFormat::Sog;
  throw InputError(path + ": cannot tell the format from the name (expected .ply, .compressed.ply, .splat, .spz, "
                   ".sog or meta.json for a SOG folder)");
}

}  // namespace arapgs
