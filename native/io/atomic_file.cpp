#include "io/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "core/errors.hpp"

namespace arapgs {

namespace {
std::string temp_name_for(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}
[[noreturn]] void io_fail(const std::string& path, const char* what) {
  throw OutputError(path + ": " + what + " (" + std::strerror(errno) + ")");
}
}  // namespace

AtomicFile::AtomicFile(const std::string& path) : path_(path), temp_path_(temp_name_for(path)) {
  file_ = std::fopen(temp_path_.c_str(), "wb");
  if (!file_) io_fail(path_, "cannot create output file");
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(file_);
  if (!committed_) std::remove(temp_path_.c_str());
}

void AtomicFile::write(const void* data, size_t bytes) {
  if (bytes && std::fwrite(data, 1, bytes, file_) != bytes) io_fail(path_, "write failed");
}

void AtomicFile::commit() {
  if (std::fflush(file_) != 0) io_fail(path_, "write failed");
  if (::fsync(::fileno(file_)) != 0) io_fail(path_, "fsync failed");
  if (std::fclose(file_) != 0) {
    file_ = nullptr;
    io_fail(path_, "close failed");
  }
  file_ = nullptr;
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) io_fail(path_, "cannot rename into place");
  committed_ = true;
}

}  // namespace arapgs
