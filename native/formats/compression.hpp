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

// A gzip stream of `data` (deflate level 6, as the SPZ reference library writes).
std::vector<uint8_t> gzip(const uint8_t* data, size_t size);

// Decompresses one zstd frame that must hold exactly `expected_bytes` bytes.
std::vector<uint8_t> zstd_decompress_exact(const uint8_t* data, size_t size, size_t expected_bytes,
                                           const std::string& what);

std::vector<uint8_t> zstd_compress(const uint8_t* data, size_t size, int level = 3);

}  // namespace arapgs
