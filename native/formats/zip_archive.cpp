#include "formats/zip_archive.hpp"

#include <minizip/unzip.h>
#include <zlib.h>

#include <algorithm>
#include <map>

#include "core/errors.hpp"
#include "core/quoted.hpp"

namespace arapgs {

bool is_safe_relative_name(const std::string& name) {
  if (name.empty() || name[0] == '/' || name[0] == '\\') return false;
  if (name.size() >= 2 && name[1] == ':') return false;  // a Windows drive ("C:...")
  size_t start = 0;
  while (start <= name.size()) {
    size_t end = name.find_first_of("/\\", start);
    if (end == std::string::npos) end = name.size();
    if (name.compare(start, end - start, "..") == 0 && end - start == 2) return false;
    start = end + 1;
  }
  return true;
}

namespace {
constexpr uint64_t kMaxEntries = 4096;  // a SOG bundle has 8; more is not a SOG scene

struct EntryInfo {
  unz64_file_pos position{};
  uint64_t uncompressed_size = 0;
  uint64_t compressed_size = 0;
};
}  // namespace

// Owns the open archive, so that it is closed also when the constructor throws (a
// refused archive would otherwise leak its handle: the reader's destructor never runs).
struct ZipReader::Impl {
  unzFile file = nullptr;
  std::map<std::string, EntryInfo> entries;
  ~Impl() {
    if (file) unzClose(file);
  }
};

ZipReader::ZipReader(const std::string& path) : path_(path), impl_(std::make_unique<Impl>()) {
  impl_->file = unzOpen64(path.c_str());
  if (!impl_->file) throw InputError(path + ": not a readable zip archive (no central directory)");
  unz_global_info64 global{};
  if (unzGetGlobalInfo64(impl_->file, &global) != UNZ_OK)
    throw InputError(path + ": zip archive with a corrupt central directory");
  if (global.number_entry > kMaxEntries)
    throw InputError(path + ": zip archive with " + std::to_string(global.number_entry) +
                     " entries is not a SOG scene (at most " + std::to_string(kMaxEntries) + ")");
  for (int rc = unzGoToFirstFile(impl_->file); rc != UNZ_END_OF_LIST_OF_FILE; rc = unzGoToNextFile(impl_->file)) {
    if (rc != UNZ_OK) throw InputError(path + ": zip archive with a corrupt central directory");
    unz_file_info64 info{};
    char name[1024];
    if (unzGetCurrentFileInfo64(impl_->file, &info, name, sizeof name, nullptr, 0, nullptr, 0) != UNZ_OK ||
        info.size_filename >= sizeof name)
      throw InputError(path + ": zip archive with a corrupt or overlong entry name");
    const std::string entry(name, info.size_filename);
    if (!is_safe_relative_name(entry))
      throw InputError(path + ": zip entry " + quote_bytes(entry) + " is an absolute name or climbs out with '..'");
    EntryInfo e;
    e.uncompressed_size = info.uncompressed_size;
    e.compressed_size = info.compressed_size;
    if (unzGetFilePos64(impl_->file, &e.position) != UNZ_OK)
      throw InputError(path + ": zip archive with a corrupt central directory");
    if (!impl_->entries.emplace(entry, e).second)
      throw InputError(path + ": zip archive holds entry " + quote_bytes(entry) + " twice");
  }
}

ZipReader::~ZipReader() = default;

bool ZipReader::contains(const std::string& name) const { return impl_->entries.count(name) != 0; }

uint64_t ZipReader::stored_bytes(const std::string& name) const {
  auto it = impl_->entries.find(name);
  return it == impl_->entries.end() ? 0 : it->second.compressed_size;
}

std::vector<uint8_t> ZipReader::read(const std::string& name, int64_t max_bytes) {
  const std::string what = path_ + ": zip entry " + quote_bytes(name);
  auto it = impl_->entries.find(name);
  if (it == impl_->entries.end()) throw InputError(what + " is missing");
  const uint64_t declared = it->second.uncompressed_size;
  if (declared > uint64_t(max_bytes))
    throw InputError(what + " declares " + std::to_string(declared) + " bytes, more than the " +
                     std::to_string(max_bytes) + " this scene can need (refused before inflating)");
  unzFile f = impl_->file;
  if (unzGoToFilePos64(f, &it->second.position) != UNZ_OK || unzOpenCurrentFile(f) != UNZ_OK)
    throw InputError(what + " cannot be opened (corrupt or an unsupported compression method)");
  std::vector<uint8_t> data(static_cast<size_t>(declared));
  size_t got = 0;
  while (got < data.size()) {
    const unsigned chunk = unsigned(std::min<size_t>(data.size() - got, 1u << 30));
    const int n = unzReadCurrentFile(f, data.data() + got, chunk);
    if (n <= 0) {
      unzCloseCurrentFile(f);
      throw InputError(what + " is truncated or corrupt (" + std::to_string(got) + " of " +
                       std::to_string(declared) + " bytes)");
    }
    got += size_t(n);
  }
  uint8_t extra;
  const int more = unzReadCurrentFile(f, &extra, 1);  // an entry longer than it declares is lying
  const int closed = unzCloseCurrentFile(f);
  if (more != 0) throw InputError(what + " holds more data than its declared " + std::to_string(declared) + " bytes");
  if (closed == UNZ_CRCERROR) throw InputError(what + " fails its CRC check (corrupt)");
  if (closed != UNZ_OK) throw InputError(what + " is corrupt");
  return data;
}

namespace {
void put16(std::vector<uint8_t>& out, uint32_t v) {
  out.push_back(uint8_t(v));
  out.push_back(uint8_t(v >> 8));
}
void put32(std::vector<uint8_t>& out, uint32_t v) {
  put16(out, v & 0xffff);
  put16(out, v >> 16);
}

// Every entry's zip timestamp: 1980-01-01 00:00, the format's first day, so that the same
// scene always gives the same bytes (a .sog is data, not a record of when it was written).
constexpr uint16_t kDosTime = 0;
constexpr uint16_t kDosDate = (0 << 9) | (1 << 5) | 1;
}  // namespace

std::vector<uint8_t> build_stored_zip(const std::vector<ZipEntry>& entries, const std::string& what) {
  uint64_t total = 22;
  for (const auto& e : entries) total += 30 + 46 + 2 * e.name.size() + e.data.size();
  if (total >= 0xffffffffull || entries.size() >= 0xffff)
    throw OutputError(what + ": the bundle would pass the zip format's 4 GiB limit (write a meta.json folder)");
  const uint16_t dos_time = kDosTime, dos_date = kDosDate;
  std::vector<uint8_t> out, central;
  out.reserve(size_t(total));
  for (const auto& e : entries) {
    const uint32_t crc = uint32_t(crc32(0L, e.data.data(), uInt(e.data.size())));
    const uint32_t size = uint32_t(e.data.size()), offset = uint32_t(out.size());
    const uint16_t name_len = uint16_t(e.name.size());
    put32(out, 0x04034b50);  // local file header
    put16(out, 10);          // version needed: 1.0 (stored)
    put16(out, 0);           // flags
    put16(out, 0);           // method: stored
    put16(out, dos_time);
    put16(out, dos_date);
    put32(out, crc);
    put32(out, size);
    put32(out, size);
    put16(out, name_len);
    put16(out, 0);
    out.insert(out.end(), e.name.begin(), e.name.end());
    out.insert(out.end(), e.data.begin(), e.data.end());
    put32(central, 0x02014b50);  // central directory header
    put16(central, 20);          // made by: MS-DOS, 2.0
    put16(central, 10);
    put16(central, 0);
    put16(central, 0);
    put16(central, dos_time);
    put16(central, dos_date);
    put32(central, crc);
    put32(central, size);
    put32(central, size);
    put16(central, name_len);
    put16(central, 0);  // extra
    put16(central, 0);  // comment
    put16(central, 0);  // disk
    put16(central, 0);  // internal attributes
    put32(central, 0);  // external attributes
    put32(central, offset);
    central.insert(central.end(), e.name.begin(), e.name.end());
  }
  const uint32_t central_offset = uint32_t(out.size());
  out.insert(out.end(), central.begin(), central.end());
  put32(out, 0x06054b50);  // end of central directory
  put16(out, 0);
  put16(out, 0);
  put16(out, uint16_t(entries.size()));
  put16(out, uint16_t(entries.size()));
  put32(out, uint32_t(central.size()));
  put32(out, central_offset);
  put16(out, 0);
  return out;
}

}  // namespace arapgs
