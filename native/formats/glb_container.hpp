// The GLB container (glTF 2.0 spec, "Binary glTF Layout"): a 12-byte header (magic "glTF",
// version 2, total length), a JSON chunk, then optionally one BIN chunk; every chunk is
// (u32 length, u32 type, bytes padded to 4). Unknown chunk types after BIN are skipped, as
// the spec asks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"

namespace arapgs::gltf {

constexpr uint32_t kGlbMagic = 0x46546C67;      // "glTF"
constexpr uint32_t kGlbJsonChunk = 0x4E4F534A;  // "JSON"
constexpr uint32_t kGlbBinChunk = 0x004E4942;   // "BIN\0"

struct GlbChunks {
  const char* json = nullptr;
  size_t json_size = 0;
  const uint8_t* bin = nullptr;  // nullptr when the file has no BIN chunk
  size_t bin_size = 0;
};

// The chunks of the GLB file in `size` bytes at `data`; every length is checked against
// the bytes there. Throws InputError naming `path`.
GlbChunks parse_glb(const uint8_t* data, size_t size, const std::string& path);

// Writes a GLB file through a temporary name, streaming the BIN chunk: the JSON text
// (padded with spaces) goes first, then the pieces in order, each padded to 4 bytes with
// zeros (as the JSON's byte offsets assume); `bin_bytes` is their padded total.
class GlbWriter {
 public:
  GlbWriter(const std::string& path, const std::string& json_text, size_t bin_bytes);
  void write_piece(const void* data, size_t bytes);
  void commit();  // throws InputError when the pieces did not add up to bin_bytes

 private:
  AtomicFile out_;
  size_t bin_bytes_ = 0, written_ = 0;
};

// Bytes `n` rounds up to (a multiple of 4: every chunk and buffer view of ours is aligned).
inline size_t padded4(size_t n) { return (n + 3) & ~size_t(3); }

}  // namespace arapgs::gltf
