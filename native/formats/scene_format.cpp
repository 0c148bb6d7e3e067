#include "formats/scene_format.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>

#include "core/errors.hpp"
#include "core/regular_file.hpp"
#include "io/ply_header.hpp"
#include "core/quoted.hpp"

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

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

// The first `bytes` bytes of a regular file and its size. O_NONBLOCK and the check on
// the open descriptor: a FIFO swapped in after the caller's check still cannot block.
std::string head_of(const std::string& path, size_t bytes, long long* file_size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw InputError(path + ": cannot open the file (" + std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(path + ": not a regular file");
  }
  *file_size = static_cast<long long>(st.st_size);
  std::string head(std::min<size_t>(bytes, size_t(st.st_size)), '\0');
  size_t got = 0;
  while (got < head.size()) {
    const ssize_t n = ::read(fd, head.data() + got, head.size() - got);
    if (n <= 0) break;
    got += size_t(n);
  }
  ::close(fd);
  head.resize(got);
  return head;
}

// The standard reader's own rule on the parsed header (a header of any length up to
// the reader's limit, any legal spacing); a header it cannot parse is the standard
// reader's to explain.
SceneFormat ply_variant(const std::string& path, const std::string& head) {
  try {
    return is_compressed_ply(parse_ply_header(head.data(), head.size(), path)) ? SceneFormat::CompressedPly
                                                                               : SceneFormat::Ply;
  } catch (const InputError&) {
    return SceneFormat::Ply;
  }
}

}  // namespace

const char* scene_format_name(SceneFormat format) {
  switch (format) {
    case SceneFormat::Ply: return "ply";
    case SceneFormat::CompressedPly: return "compressed-ply";
    case SceneFormat::Splat: return "splat";
    case SceneFormat::Spz: return "spz";
    case SceneFormat::Sog: return "sog";
    case SceneFormat::Gltf: return "gltf";
  }
  return "?";
}

SceneFormat parse_scene_format(const std::string& name, const std::string& what) {
  for (SceneFormat f : {SceneFormat::Ply, SceneFormat::CompressedPly, SceneFormat::Splat, SceneFormat::Spz,
                        SceneFormat::Sog, SceneFormat::Gltf})
    if (name == scene_format_name(f)) return f;
  throw InputError(what + ": unknown splat format " + quote_bytes(name) + " (expected ply, compressed-ply, splat, spz, sog or gltf)");
}

SceneFormat detect_scene_format(const std::string& path) {
  if (is_directory(path)) {
    // Any file of that name (a FIFO too: the reader then says what it is).
    if (exists(path + "/meta.json") || exists(path + "/lod-meta.json")) return SceneFormat::Sog;
    throw InputError(path + ": a folder without meta.json or lod-meta.json is not a SOG scene");
  }
  require_regular_file(path, "splat file");
  long long size = 0;
  const std::string head = head_of(path, kMaxPlyHeaderBytes, &size);
  const auto* b = reinterpret_cast<const unsigned char*>(head.data());
  if (head.size() >= 4 && head.compare(0, 4, "ply\n") == 0) return ply_variant(path, head);
  if (head.size() >= 5 && head.compare(0, 5, "ply\r\n") == 0) return ply_variant(path, head);
  if (head.size() >= 4 && head.compare(0, 4, "NGSP") == 0) return SceneFormat::Spz;
  if (head.size() >= 2 && b[0] == 0x1f && b[1] == 0x8b) return SceneFormat::Spz;  // v1-v3: one gzip stream
  if (head.size() >= 4 && head.compare(0, 4, "PK\x03\x04") == 0) return SceneFormat::Sog;
  if (head.size() >= 4 && head.compare(0, 4, "glTF") == 0) return SceneFormat::Gltf;
  if (ends_with(path, ".gltf") && head.find_first_not_of(" \t\r\n") != std::string::npos &&
      head[head.find_first_not_of(" \t\r\n")] == '{')
    return SceneFormat::Gltf;
  if (basename_of(path) == "meta.json" || basename_of(path) == "lod-meta.json") return SceneFormat::Sog;
  // .splat has no magic: its name and a whole number of 32-byte records are all there is.
  if (ends_with(path, ".splat")) {
    if (size == 0) throw InputError(path + ": the file is empty (a .splat file holds 32 bytes per splat)");
    if (size % 32 != 0)
      throw InputError(path + ": a .splat file holds 32 bytes per splat, but this one has " + std::to_string(size) +
                       " bytes (truncated or not a .splat file)");
    return SceneFormat::Splat;
  }
  if (head.empty()) throw InputError(path + ": the file is empty");
  throw InputError(path + ": not a splat file this reader knows (PLY, compressed PLY, SPZ, SOG, glTF or .splat)");
}

bool looks_like_splat_file(const std::string& path) {
  struct stat st {};
  return ends_with(path, ".splat") && ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0 &&
         st.st_size % 32 == 0;
}

SceneFormat scene_format_for_output(const std::string& path) {
  if (ends_with(path, ".compressed.ply")) return SceneFormat::CompressedPly;
  if (ends_with(path, ".ply")) return SceneFormat::Ply;
  if (ends_with(path, ".splat")) return SceneFormat::Splat;
  if (ends_with(path, ".spz")) return SceneFormat::Spz;
  if (ends_with(path, ".sog") || basename_of(path) == "meta.json") return SceneFormat::Sog;
  if (ends_with(path, ".glb") || ends_with(path, ".gltf")) return SceneFormat::Gltf;
  throw InputError(path + ": cannot tell the format from the name (expected .ply, .compressed.ply, .splat, .spz, "
                   ".sog, meta.json for a SOG folder, .glb or .gltf)");
}

}  // namespace arapgs
