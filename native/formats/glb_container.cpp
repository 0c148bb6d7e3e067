#include "formats/glb_container.hpp"

#include <cstring>

#include "core/errors.hpp"
#include "formats/byte_reader.hpp"

namespace arapgs::gltf {

GlbChunks parse_glb(const uint8_t* data, size_t size, const std::string& path) {
  ByteReader r(data, size, path);
  if (r.read<uint32_t>("the GLB header") != kGlbMagic) throw InputError(path + ": not a GLB file (no 'glTF' magic)");
  const uint32_t version = r.read<uint32_t>("the GLB header");
  if (version != 2)
    throw InputError(path + ": GLB version " + std::to_string(version) + " (this reader takes glTF 2.0, version 2)");
  const uint32_t total = r.read<uint32_t>("the GLB header");
  if (total > size)
    throw InputError(path + ": truncated: the GLB header declares " + std::to_string(total) +
                     " bytes, but the file has " + std::to_string(size));
  if (total < 20) throw InputError(path + ": the GLB header declares " + std::to_string(total) + " bytes, too few for a JSON chunk");
  ByteReader chunks(data, total, path);  // bytes after the declared length are not the file's
  chunks.take(12, "the GLB header");
  GlbChunks out;
  const uint32_t json_length = chunks.read<uint32_t>("the JSON chunk's header");
  if (chunks.read<uint32_t>("the JSON chunk's header") != kGlbJsonChunk)
    throw InputError(path + ": the first GLB chunk is not JSON");
  out.json = reinterpret_cast<const char*>(chunks.take(json_length, "the JSON chunk"));
  out.json_size = json_length;
  // The spec pads the chunk with spaces; some writers pad with NUL bytes, which JSON does not allow.
  while (out.json_size > 0 && out.json[out.json_size - 1] == '\0') --out.json_size;
  if (chunks.remaining() >= 8) {
    const uint32_t bin_length = chunks.read<uint32_t>("the BIN chunk's header");
    const uint32_t type = chunks.read<uint32_t>("the BIN chunk's header");
    if (type == kGlbBinChunk) {
      out.bin = chunks.take(bin_length, "the BIN chunk");
      out.bin_size = bin_length;
    }
  }
  return out;
}

namespace {
std::string checked_path(const std::string& path, const std::string& json_text, size_t bin_bytes) {
  const uint64_t total = 12 + 8 + uint64_t(padded4(json_text.size())) + (bin_bytes ? 8 + uint64_t(bin_bytes) : 0);
  if (total > 0xFFFFFFFFull)
    throw InputError(path + ": the scene needs " + std::to_string(total) +
                     " bytes, more than a GLB file can hold (4 GiB); write .gltf (a separate .bin) instead");
  return path;
}
}  // namespace

GlbWriter::GlbWriter(const std::string& path, const std::string& json_text, size_t bin_bytes)
    : out_(checked_path(path, json_text, bin_bytes)), bin_bytes_(bin_bytes) {
  const size_t json_padded = padded4(json_text.size());
  const size_t total = 12 + 8 + json_padded + (bin_bytes ? 8 + bin_bytes : 0);
  const uint32_t header[5] = {kGlbMagic, 2, uint32_t(total), uint32_t(json_padded), kGlbJsonChunk};
  out_.write(header, sizeof header);
  out_.write(json_text.data(), json_text.size());
  const char spaces[4] = {' ', ' ', ' ', ' '};
  out_.write(spaces, json_padded - json_text.size());
  if (bin_bytes) {
    const uint32_t bin_header[2] = {uint32_t(bin_bytes), kGlbBinChunk};
    out_.write(bin_header, sizeof bin_header);
  }
}

void GlbWriter::write_piece(const void* data, size_t bytes) {
  const char zeros[4] = {0, 0, 0, 0};
  out_.write(data, bytes);
  out_.write(zeros, padded4(bytes) - bytes);
  written_ += padded4(bytes);
}

void GlbWriter::commit() {
  if (written_ != bin_bytes_)
    throw InputError(out_.path() + ": internal error: the GLB's BIN chunk got " + std::to_string(written_) +
                     " bytes of the " + std::to_string(bin_bytes_) + " its header declares");
  out_.commit();
}

}  // namespace arapgs::gltf
