// Parsing of a PLY header: format, elements, properties, comments.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/scalar_type.hpp"

namespace arapgs {

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyPropertyDecl {
  std::string name;
  ScalarType type = ScalarType::Float32;
  bool is_list = false;
};

struct PlyElementDecl {
  std::string name;
  int64_t count = 0;
  std::vector<PlyPropertyDecl> properties;

  bool has_list() const;
  size_t row_bytes() const;  // only meaningful without list properties
  int find(const std::string& property) const;  // index or -1
};

struct PlyHeader {
  PlyFormat format = PlyFormat::BinaryLittleEndian;
  std::vector<std::string> header_lines;  // "comment ..." and "obj_info ..." lines, verbatim
  std::vector<PlyElementDecl> elements;
  size_t data_offset = 0;  // first byte after "end_header\n"

  const PlyElementDecl* find_element(const std::string& name) const;
};

// Largest header accepted; a file with no end_header before this is rejected.
constexpr size_t kMaxPlyHeaderBytes = 1 << 20;

// A PlayCanvas / SuperSplat compressed PLY: a `chunk` element, or packed vertex
// properties. The one rule both format detection and the standard reader use.
bool is_compressed_ply(const PlyHeader& header);

// Parses the header at the start of `data` (the whole file, `size` bytes).
// Throws InputError naming `path` on any malformation.
PlyHeader parse_ply_header(const char* data, size_t size, const std::string& path);

}  // namespace arapgs
