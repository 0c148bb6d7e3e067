// The compressed streams of the splat formats (zlib and zstd stay inside
// compression.cpp). Decompression is always bounded: a stream that would inflate
// past `max_bytes` (a bound the caller derives from the header's honest sizes) is
// a decompression bomb and fails with an InputError naming `what`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace arapgs {

bool is_gzip(const uint8_t* data, size_t size);

// Inflates a whole gzip stream (one or more members); at most max_bytes out.
std::vector<uint8_t> gunzip(const uint8_t* data, size_t size, size_t max_bytes, const std::string& what);

// The first `bytes` bytes a gzip stream inflates to (fewer when the stream holds
// fewer), without inflating the rest: enough to read a header inside the stream
// and derive the bound to pass to gunzip.
std::vector<uint8_t> gunzip_prefix(const uint8_t* data, size_t size, size_t bytes, const std::string& what);

// A gzip stream of `data` (deflate level 6, as the SPZ reference library writes).
std::vector<uint8_t> gzip(const uint8_t* data, size_t size);

// One gzip member of `data` deflated in independent chunks on OpenMP threads (each
// chunk ends on a byte boundary with a sync flush, so the chunks concatenate into one
// deflate stream that any inflater reads as a single member).
std::vector<uint8_t> gzip_parallel(const uint8_t* data, size_t size, int level);

// Decompresses one zstd frame that must hold exactly `expected_bytes` bytes.
std::vector<uint8_t> zstd_decompress_exact(const uint8_t* data, size_t size, size_t expected_bytes,
                                           const std::string& what);

std::vector<uint8_t> zstd_compress(const uint8_t* data, size_t size, int level = 3);

}  // namespace arapgs
