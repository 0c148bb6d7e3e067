#include "formats/compression.hpp"

#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <limits>

#include "core/errors.hpp"

namespace arapgs {

bool is_gzip(const uint8_t* data, size_t size) { return size >= 2 && data[0] == 0x1f && data[1] == 0x8b; }

std::vector<uint8_t> gunzip(const uint8_t* data, size_t size, size_t max_bytes, const std::string& what) {
  z_stream z{};
  if (inflateInit2(&z, 15 + 32) != Z_OK) throw std::runtime_error("zlib: inflateInit2 failed");
  std::vector<uint8_t> out;
  // Grow geometrically from a guess, never past the bound (plus one byte to see a bomb).
  out.resize(std::min<size_t>(max_bytes + 1, std::max<size_t>(size * 4, 1 << 16)));
  size_t in_pos = 0, out_pos = 0;
  int rc = Z_OK;
  for (;;) {
    if (out_pos == out.size()) {
      if (out.size() > max_bytes) break;
      out.resize(std::min<size_t>(max_bytes + 1, out.size() * 2));
    }
    const size_t in_chunk = std::min<size_t>(size - in_pos, std::numeric_limits<uInt>::max());
    const size_t out_chunk = std::min<size_t>(out.size() - out_pos, std::numeric_limits<uInt>::max());
    z.next_in = const_cast<Bytef*>(data + in_pos);
    z.avail_in = static_cast<uInt>(in_chunk);
    z.next_out = out.data() + out_pos;
    z.avail_out = static_cast<uInt>(out_chunk);
    rc = inflate(&z, Z_NO_FLUSH);
    in_pos += in_chunk - z.avail_in;
    out_pos += out_chunk - z.avail_out;
    if (rc == Z_STREAM_END) {
      // Another gzip member may follow (concatenated streams are valid gzip).
      if (in_pos < size && is_gzip(data + in_pos, size - in_pos)) {
        inflateReset(&z);
        continue;
      }
      break;
    }
    if (rc == Z_BUF_ERROR && in_pos == size) break;  // input ended inside the stream
    if (rc != Z_OK && rc != Z_BUF_ERROR) break;
  }
  inflateEnd(&z);
  if (out_pos > max_bytes)
    throw InputError(what + ": the gzip stream inflates past " + std::to_string(max_bytes) +
                     " bytes, more than its header allows (a decompression bomb or a corrupt file)");
  if (rc != Z_STREAM_END)
    throw InputError(what + ": corrupt or truncated gzip stream" +
                     (z.msg ? std::string(" (") + z.msg + ")" : std::string()));
  out.resize(out_pos);
  return out;
}

std::vector<uint8_t> gunzip_prefix(const uint8_t* data, size_t size, size_t bytes, const std::string& what) {
  z_stream z{};
  if (inflateInit2(&z, 15 + 32) != Z_OK) throw std::runtime_error("zlib: inflateInit2 failed");
  std::vector<uint8_t> out(bytes);
  size_t in_pos = 0, out_pos = 0;
  int rc = Z_OK;
  while (out_pos < bytes) {
    const size_t in_chunk = std::min<size_t>(size - in_pos, std::numeric_limits<uInt>::max());
    const size_t out_chunk = std::min<size_t>(bytes - out_pos, std::numeric_limits<uInt>::max());
    z.next_in = const_cast<Bytef*>(data + in_pos);
    z.avail_in = static_cast<uInt>(in_chunk);
    z.next_out = out.data() + out_pos;
    z.avail_out = static_cast<uInt>(out_chunk);
    rc = inflate(&z, Z_NO_FLUSH);
    in_pos += in_chunk - z.avail_in;
    out_pos += out_chunk - z.avail_out;
    if (rc == Z_STREAM_END || (rc == Z_BUF_ERROR && in_pos == size)) break;
    if (rc != Z_OK && rc != Z_BUF_ERROR) {
      const std::string msg = z.msg ? std::string(" (") + z.msg + ")" : std::string();
      inflateEnd(&z);
      throw InputError(what + ": corrupt gzip stream" + msg);
    }
  }
  inflateEnd(&z);
  out.resize(out_pos);
  return out;
}

std::vector<uint8_t> gzip(const uint8_t* data, size_t size) {
  z_stream z{};
  if (deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("zlib: deflateInit2 failed");
  std::vector<uint8_t> out(deflateBound(&z, static_cast<uLong>(size)) + 64);
  z.next_in = const_cast<Bytef*>(data);
  z.avail_in = static_cast<uInt>(size);
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  const size_t produced = out.size() - z.avail_out;
  deflateEnd(&z);
  if (rc != Z_STREAM_END) throw std::runtime_error("zlib: deflate did not finish");
  out.resize(produced);
  return out;
}

std::vector<uint8_t> gzip_parallel(const uint8_t* data, size_t size, int level) {
  constexpr size_t kChunk = 4 << 20;
  const size_t chunks = std::max<size_t>(1, (size + kChunk - 1) / kChunk);
  std::vector<std::vector<uint8_t>> parts(chunks);
  std::vector<uLong> crcs(chunks);
  bool failed = false;
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t c = 0; c < static_cast<int64_t>(chunks); ++c) {
    const size_t begin = static_cast<size_t>(c) * kChunk, bytes = std::min(kChunk, size - begin);
    const bool last = static_cast<size_t>(c) + 1 == chunks;
    z_stream z{};
    if (deflateInit2(&z, level, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
      failed = true;
      continue;
    }
    std::vector<uint8_t>& out = parts[c];
    out.resize(deflateBound(&z, static_cast<uLong>(bytes)) + 64);
    z.next_in = const_cast<Bytef*>(data + begin);
    z.avail_in = static_cast<uInt>(bytes);
    z.next_out = out.data();
    z.avail_out = static_cast<uInt>(out.size());
    const int rc = deflate(&z, last ? Z_FINISH : Z_SYNC_FLUSH);
    if (rc != (last ? Z_STREAM_END : Z_OK) || z.avail_in != 0) failed = true;
    out.resize(out.size() - z.avail_out);
    deflateEnd(&z);
    crcs[c] = crc32(0L, data + begin, static_cast<uInt>(bytes));
  }
  if (failed) throw std::runtime_error("zlib: parallel deflate failed");
  std::vector<uint8_t> out = {0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3};  // gzip header: deflate, no name, Unix
  uLong crc = crc32(0L, Z_NULL, 0);
  for (size_t c = 0; c < chunks; ++c) {
    out.insert(out.end(), parts[c].begin(), parts[c].end());
    const size_t bytes = std::min(kChunk, size - c * kChunk);
    crc = crc32_combine(crc, crcs[c], static_cast<z_off_t>(bytes));
  }
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(crc >> (8 * i)));
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(static_cast<uint64_t>(size) >> (8 * i)));
  return out;
}

std::vector<uint8_t> zstd_decompress_exact(const uint8_t* data, size_t size, size_t expected_bytes,
                                           const std::string& what) {
  const unsigned long long declared = ZSTD_getFrameContentSize(data, size);
  if (declared == ZSTD_CONTENTSIZE_ERROR)
    throw InputError(what + ": not a zstd stream");
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != expected_bytes)
    throw InputError(what + ": the zstd stream holds " + std::to_string(declared) + " bytes, the header says " +
                     std::to_string(expected_bytes));
  std::vector<uint8_t> out(expected_bytes);
  // The destination is exactly the expected size: zstd stops there, so no bomb can grow it.
  const size_t got = ZSTD_decompress(out.data(), out.size(), data, size);
  if (ZSTD_isError(got))
    throw InputError(what + ": corrupt zstd stream (" + ZSTD_getErrorName(got) + ")");
  if (got != expected_bytes)
    throw InputError(what + ": the zstd stream holds " + std::to_string(got) + " bytes, the header says " +
                     std::to_string(expected_bytes));
  return out;
}

std::vector<uint8_t> zstd_compress(const uint8_t* data, size_t size, int level) {
  std::vector<uint8_t> out(ZSTD_compressBound(size));
  const size_t got = ZSTD_compress(out.data(), out.size(), data, size, level);
  if (ZSTD_isError(got)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(got));
  out.resize(got);
  return out;
}

}  // namespace arapgs
