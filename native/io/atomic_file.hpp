// Writes a file under a temporary name in the target folder and renames it
// into place on commit(), so a failure never leaves a half-written output and
// an existing file is replaced only by a complete one.
#pragma once

#include <cstdio>
#include <string>

namespace arapgs {

class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);  // throws OutputError naming the path
  ~AtomicFile();                                 // removes the temporary unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t bytes);
  void commit();  // flush, fsync, rename over `path`

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string temp_path_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

}  // namespace arapgs
