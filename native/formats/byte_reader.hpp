// A bounded little-endian reader over bytes in memory. Every read checks what is
// left first and fails with an InputError naming the file, the field and where the
// data ended, so a truncated or lying file can never be read past its end.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "core/errors.hpp"

namespace arapgs {

class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size, std::string path)
      : data_(data), size_(size), path_(std::move(path)) {}

  size_t position() const { return pos_; }
  size_t remaining() const { return size_ - pos_; }
  const std::string& path() const { return path_; }

  // A pointer to the next `bytes` bytes, which are then skipped.
  const uint8_t* take(size_t bytes, const char* what) {
    require(bytes, what);
    const uint8_t* p = data_ + pos_;
    pos_ += bytes;
    return p;
  }

  template <typename T>
  T read(const char* what) {
    T v;
    std::memcpy(&v, take(sizeof(T), what), sizeof(T));  // x86-64 and ARM64 are little-endian
    return v;
  }

  void require(size_t bytes, const char* what) const {
    if (bytes > remaining())
      throw InputError(path_ + ": truncated: " + what + " needs " + std::to_string(bytes) + " bytes at offset " +
                       std::to_string(pos_) + ", but the data ends at " + std::to_string(size_));
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  std::string path_;
};

}  // namespace arapgs
