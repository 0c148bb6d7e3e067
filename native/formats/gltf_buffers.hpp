// The bytes behind a glTF file's `buffers`: the GLB's BIN chunk (a buffer without `uri`),
// a base64 data URI, or a file beside the .gltf named by a relative URI. A URI that is
// absolute, names a scheme, or climbs out of the .gltf's folder with ".." is refused (a
// scene file must not make the reader open files elsewhere), and every buffer's declared
// byteLength must be backed by bytes that are there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/mapped_file.hpp"

namespace arapgs::gltf {

struct BufferBytes {
  const uint8_t* data = nullptr;
  size_t size = 0;  // the declared byteLength (the data may be up to 3 bytes longer)
};

class GltfBuffers {
 public:
  // Resolves every buffer of `doc` (the file `path`; `glb_bin` the GLB's BIN chunk or null).
  GltfBuffers(const nlohmann::json& doc, const std::string& path, const uint8_t* glb_bin, size_t glb_bin_size);

  size_t count() const { return buffers_.size(); }
  const BufferBytes& operator[](size_t i) const { return buffers_[i]; }

  // Bytes read from disk or decoded beyond the .gltf / .glb itself (external .bin files,
  // data URIs): what the memory rule counts besides the file.
  uint64_t extra_bytes() const { return extra_bytes_; }

 private:
  std::vector<BufferBytes> buffers_;
  std::vector<std::unique_ptr<MappedFile>> files_;
  std::vector<std::vector<uint8_t>> decoded_;
  uint64_t extra_bytes_ = 0;
};

// The bytes a base64 text decodes to; throws InputError "PATH: WHERE: ..." at the first
// character that is not base64 or a length that is not.
std::vector<uint8_t> decode_base64(const char* text, size_t size, const std::string& path, const std::string& where);

// The standard base64 text of `size` bytes (for data URIs the writer makes).
std::string encode_base64(const uint8_t* data, size_t size);

// The file a relative URI names beside `gltf_path` after percent-decoding; throws
// InputError for an absolute URI, a scheme, "..", a backslash or a NUL byte.
std::string resolve_relative_uri(const std::string& uri, const std::string& gltf_path, const std::string& where);

}  // namespace arapgs::gltf
