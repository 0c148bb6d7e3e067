#include "formats/gltf_buffers.hpp"

#include <cstring>

#include "core/quoted.hpp"
#include "core/regular_file.hpp"
#include "formats/gltf_json.hpp"

namespace arapgs::gltf {
namespace {

int base64_value(unsigned char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string folder_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash == 0 ? 1 : slash);
}

bool starts_with(const std::string& s, const char* prefix) { return s.compare(0, std::strlen(prefix), prefix) == 0; }

}  // namespace

std::vector<uint8_t> decode_base64(const char* text, size_t size, const std::string& path, const std::string& where) {
  size_t end = size;
  size_t padding = 0;
  while (end > 0 && text[end - 1] == '=' && padding < 2) --end, ++padding;
  if (end % 4 == 1 || (padding && (end + padding) % 4 != 0))
    fail(path, where + ": the data URI's base64 text has " + std::to_string(size) +
                   " characters, a length no bytes encode to");
  std::vector<uint8_t> out;
  out.reserve(end / 4 * 3 + 3);
  uint32_t acc = 0;
  int bits = 0;
  for (size_t i = 0; i < end; ++i) {
    const int v = base64_value(static_cast<unsigned char>(text[i]));
    if (v < 0)
      fail(path, where + ": the data URI is not base64 (character " + quote_bytes(std::string_view(text + i, 1)) +
                     " at " + std::to_string(i) + ")");
    acc = (acc << 6) | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(uint8_t(acc >> bits));
      acc &= (1u << bits) - 1;
    }
  }
  return out;
}

std::string encode_base64(const uint8_t* data, size_t size) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= size; i += 3) {
    const uint32_t v = uint32_t(data[i]) << 16 | uint32_t(data[i + 1]) << 8 | data[i + 2];
    for (int s = 18; s >= 0; s -= 6) out.push_back(kAlphabet[(v >> s) & 63]);
  }
  if (i < size) {
    const uint32_t v = uint32_t(data[i]) << 16 | (i + 1 < size ? uint32_t(data[i + 1]) << 8 : 0u);
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(i + 1 < size ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

std::string resolve_relative_uri(const std::string& uri, const std::string& gltf_path, const std::string& where) {
  std::string name;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && hex_value(uri[i + 1]) >= 0 && hex_value(uri[i + 2]) >= 0) {
      name.push_back(char(hex_value(uri[i + 1]) * 16 + hex_value(uri[i + 2])));
      i += 2;
    } else {
      name.push_back(uri[i]);
    }
  }
  const std::string shown = quote_bytes(uri);
  if (name.empty()) fail(gltf_path, where + ": an empty URI");
  if (name.find('\0') != std::string::npos || name.find('\\') != std::string::npos)
    fail(gltf_path, where + ": the URI " + shown + " holds a NUL byte or a backslash");
  if (name[0] == '/') fail(gltf_path, where + ": the URI " + shown + " is an absolute path (only files beside the .gltf are read)");
  const size_t colon = name.find(':'), slash = name.find('/');
  if (colon != std::string::npos && (slash == std::string::npos || colon < slash))
    fail(gltf_path, where + ": the URI " + shown + " names a scheme (only data URIs and files beside the .gltf are read)");
  size_t start = 0;
  while (start <= name.size()) {
    const size_t next = name.find('/', start);
    const std::string part = name.substr(start, next == std::string::npos ? std::string::npos : next - start);
    if (part == "..") fail(gltf_path, where + ": the URI " + shown + " climbs out of the .gltf's folder ('..')");
    if (next == std::string::npos) break;
    start = next + 1;
  }
  return folder_of(gltf_path) + "/" + name;
}

GltfBuffers::GltfBuffers(const json& doc, const std::string& path, const uint8_t* glb_bin, size_t glb_bin_size) {
  const json& list = top_array(doc, "buffers", path);
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = at("buffers", int64_t(i));
    const json& buffer = list[i];
    const int64_t length = integer(member(buffer, "byteLength", path, where), path, where + ".byteLength", 1,
                                   int64_t(1) << 50);
    const json* uri = find_member(buffer, "uri", path, where);
    BufferBytes b;
    size_t available = 0;
    if (!uri) {
      if (i != 0 || !glb_bin)
        fail(path, where + " has no 'uri' and is not the GLB's BIN chunk (only buffers[0] of a .glb may omit it)");
      b.data = glb_bin;
      available = glb_bin_size;
    } else {
      const std::string& text = string_value(*uri, path, where + ".uri");
      if (starts_with(text, "data:")) {
        const size_t comma = text.find(',');
        const std::string header = text.substr(0, comma == std::string::npos ? text.size() : comma);
        if (comma == std::string::npos || header.size() < 7 || header.compare(header.size() - 7, 7, ";base64") != 0)
          fail(path, where + ".uri: a data URI that is not base64 (" + quote_bytes(header) + ")");
        decoded_.push_back(decode_base64(text.data() + comma + 1, text.size() - comma - 1, path, where + ".uri"));
        b.data = decoded_.back().data();
        available = decoded_.back().size();
        extra_bytes_ += available;
      } else {
        const std::string file = resolve_relative_uri(text, path, where + ".uri");
        try {
          require_regular_file(file, "glTF buffer");
          files_.push_back(std::make_unique<MappedFile>(file));
        } catch (const InputError& e) {
          fail(path, where + ".uri: " + e.what());
        }
        b.data = reinterpret_cast<const uint8_t*>(files_.back()->data());
        available = files_.back()->size();
        extra_bytes_ += available;
      }
    }
    if (uint64_t(length) > available)
      fail(path, where + " declares " + std::to_string(length) + " bytes, but only " + std::to_string(available) +
                     " are there");
    b.size = size_t(length);
    buffers_.push_back(b);
  }
}

}  // namespace arapgs::gltf
