// A read-only memory map of a whole file (RAII).
#pragma once

#include <cstddef>
#include <string>

namespace arapgs {

class MappedFile {
 public:
  explicit MappedFile(const std::string& path);  // throws InputError naming the path
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const char* data() const { return data_; }
  size_t size() const { return size_; }

  // Drops the whole pages inside [begin, begin + bytes) from this process's resident memory
  // (they are read again from the file if touched later). A reader that has decoded a range
  // calls this so that the file's pages and the decoded scene are not resident together.
  static void release(const char* begin, size_t bytes);

 private:
  const char* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace arapgs
