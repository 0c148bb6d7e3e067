// Where a SOG scene's files come from: a folder beside meta.json, or a `.sog` zip.
// Both read a named file only up to a byte bound the caller derives from the
// scene (checked before reading), and both refuse names that are absolute or climb
// out with `..`.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace arapgs {

class SogFiles {
 public:
  virtual ~SogFiles() = default;
  virtual std::vector<uint8_t> read(const std::string& name, int64_t max_bytes) = 0;
  virtual std::string where(const std::string& name) const = 0;  // how errors name the file
  // Bytes the named file takes on disk (in a zip: compressed); 0 if it is missing. The
  // memory rule weighs a scene's count against these before reading any image.
  virtual uint64_t stored_bytes(const std::string& name) const = 0;
  virtual const char* form() const = 0;                          // "folder" or "zip"
};

std::unique_ptr<SogFiles> open_sog_folder(const std::string& folder);
std::unique_ptr<SogFiles> open_sog_zip(const std::string& path);

}  // namespace arapgs
