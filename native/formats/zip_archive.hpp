// Zip archives for the `.sog` bundle (the only place minizip is used). Reading
// checks every entry name when the archive is opened (no absolute names, no `..`
// components, no duplicates) and every entry's declared size against the caller's
// bound before inflating it, so a hostile archive fails before it costs memory.
// Writing stores the entries uncompressed (they are WebP already), as
// splat-transform does, into bytes the caller writes through AtomicFile.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace arapgs {

class ZipReader {
 public:
  explicit ZipReader(const std::string& path);  // throws InputError naming the path
  ~ZipReader();
  ZipReader(const ZipReader&) = delete;
  ZipReader& operator=(const ZipReader&) = delete;

  bool contains(const std::string& name) const;

  // Bytes the entry takes in the archive (compressed); 0 if there is no such entry.
  uint64_t stored_bytes(const std::string& name) const;

  // The entry's bytes; throws InputError naming the archive and the entry if it
  // is missing, declares more than `max_bytes`, or is corrupt (CRC, short data).
  std::vector<uint8_t> read(const std::string& name, int64_t max_bytes);

  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
};

struct ZipEntry {
  std::string name;
  std::vector<uint8_t> data;
};

// A complete zip archive holding `entries` stored (no compression); throws
// OutputError naming `what` if an entry or the archive passes zip's 4 GiB limit.
std::vector<uint8_t> build_stored_zip(const std::vector<ZipEntry>& entries, const std::string& what);

// True if `name` is a relative path without `..` components (what both the zip
// and the folder form of a SOG scene may name).
bool is_safe_relative_name(const std::string& name);

}  // namespace arapgs
