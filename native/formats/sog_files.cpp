#include "formats/sog_files.hpp"

#include <sys/stat.h>

#include <cstdio>

#include "core/errors.hpp"
#include "core/quoted.hpp"
#include "formats/zip_archive.hpp"

namespace arapgs {

namespace {

class FolderFiles final : public SogFiles {
 public:
  explicit FolderFiles(std::string folder) : folder_(std::move(folder)) {}

  std::vector<uint8_t> read(const std::string& name, int64_t max_bytes) override {
    const std::string path = where(name);
    if (!is_safe_relative_name(name))
      throw InputError(path + ": the name is absolute or climbs out of the folder with '..'");
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw InputError(path + ": missing (the scene's meta.json names it)");
    if (!S_ISREG(st.st_mode)) throw InputError(path + ": not a regular file");
    if (st.st_size > max_bytes)
      throw InputError(path + ": " + std::to_string(st.st_size) + " bytes, more than the " + std::to_string(max_bytes) +
                       " this scene can need");
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw InputError(path + ": cannot be opened");
    std::vector<uint8_t> data(size_t(st.st_size));
    const size_t got = data.empty() ? 0 : std::fread(data.data(), 1, data.size(), f);
    std::fclose(f);
    if (got != data.size()) throw InputError(path + ": read failed after " + std::to_string(got) + " bytes");
    return data;
  }

  std::string where(const std::string& name) const override {
    return folder_.empty() ? name : folder_ + "/" + name;
  }
  uint64_t stored_bytes(const std::string& name) const override {
    struct stat st {};
    if (!is_safe_relative_name(name) || ::stat(where(name).c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return 0;
    return static_cast<uint64_t>(st.st_size);
  }
  const char* form() const override { return "folder"; }

 private:
  std::string folder_;
};

class ZipFiles final : public SogFiles {
 public:
  explicit ZipFiles(const std::string& path) : zip_(path) {}
  std::vector<uint8_t> read(const std::string& name, int64_t max_bytes) override { return zip_.read(name, max_bytes); }
  std::string where(const std::string& name) const override { return zip_.path() + ": zip entry " + quote_bytes(name); }
  uint64_t stored_bytes(const std::string& name) const override { return zip_.stored_bytes(name); }
  const char* form() const override { return "zip"; }

 private:
  ZipReader zip_;
};

}  // namespace

std::unique_ptr<SogFiles> open_sog_folder(const std::string& folder) { return std::make_unique<FolderFiles>(folder); }
std::unique_ptr<SogFiles> open_sog_zip(const std::string& path) { return std::make_unique<ZipFiles>(path); }

}  // namespace arapgs
