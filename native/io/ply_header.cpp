#include "io/ply_header.hpp"

#include <charconv>
#include <cstring>
#include <sstream>

#include "core/errors.hpp"
#include "core/quoted.hpp"

namespace arapgs {

bool PlyElementDecl::has_list() const {
  for (const auto& p : properties)
    if (p.is_list) return true;
  return false;
}

size_t PlyElementDecl::row_bytes() const {
  size_t b = 0;
  for (const auto& p : properties) b += scalar_size(p.type);
  return b;
}

int PlyElementDecl::find(const std::string& property) const {
  for (size_t i = 0; i < properties.size(); ++i)
    if (properties[i].name == property) return static_cast<int>(i);
  return -1;
}

const PlyElementDecl* PlyHeader::find_element(const std::string& name) const {
  for (const auto& e : elements)
    if (e.name == name) return &e;
  return nullptr;
}

bool is_compressed_ply(const PlyHeader& header) {
  const PlyElementDecl* v = header.find_element("vertex");
  return header.find_element("chunk") || (v && v->find("packed_position") >= 0);
}

namespace {

std::vector<std::string> split_words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

[[noreturn]] void fail(const std::string& path, size_t line_no, const std::string& what) {
  throw InputError(path + ": PLY header line " + std::to_string(line_no) + ": " + what);
}

ScalarType parse_type(const std::string& word, const std::string& path, size_t line_no) {
  auto t = scalar_from_ply_name(word);
  if (!t) fail(path, line_no, "unknown property type " + quote_bytes(word));
  return *t;
}

int64_t parse_count(const std::string& word, const std::string& path, size_t line_no) {
  int64_t v = 0;
  auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
  if (ec != std::errc() || ptr != word.data() + word.size() || v < 0)
    fail(path, line_no, "element count " + quote_bytes(word) + " is not a non-negative integer");
  return v;
}

// Finds the end of the header; returns the offset just past "end_header\n".
size_t find_header_end(const char* data, size_t size, const std::string& path) {
  const size_t limit = std::min(size, kMaxPlyHeaderBytes);
  const char key[] = "end_header";
  const size_t klen = sizeof(key) - 1;
  size_t line_start = 0;
  for (size_t i = 0; i < limit; ++i) {
    if (data[i] != '\n') continue;
    size_t len = i - line_start;
    if (len > 0 && data[i - 1] == '\r') --len;
    if (len == klen && std::memcmp(data + line_start, key, klen) == 0) return i + 1;
    line_start = i + 1;
  }
  if (size <= kMaxPlyHeaderBytes)
    throw InputError(path + ": PLY header never ends (no 'end_header' line before end of file)");
  throw InputError(path + ": PLY header never ends (no 'end_header' line in the first " +
                   std::to_string(kMaxPlyHeaderBytes) + " bytes)");
}

}  // namespace

PlyHeader parse_ply_header(const char* data, size_t size, const std::string& path) {
  if (size < 4 || std::memcmp(data, "ply", 3) != 0 || (data[3] != '\n' && data[3] != '\r'))
    throw InputError(path + ": not a PLY file (it does not start with 'ply')");
  PlyHeader h;
  h.data_offset = find_header_end(data, size, path);
  std::istringstream in(std::string(data, h.data_offset));
  std::string line;
  size_t line_no = 0;
  bool have_format = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1) continue;  // "ply"
    auto w = split_words(line);
    if (w.empty()) continue;
    if (w[0] == "comment" || w[0] == "obj_info") {
      h.header_lines.push_back(line);
    } else if (w[0] == "format") {
      if (w.size() != 3) fail(path, line_no, "malformed format line " + quote_bytes(line));
      if (w[1] == "ascii") h.format = PlyFormat::Ascii;
      else if (w[1] == "binary_little_endian") h.format = PlyFormat::BinaryLittleEndian;
      else if (w[1] == "binary_big_endian") h.format = PlyFormat::BinaryBigEndian;
      else fail(path, line_no, "unknown format " + quote_bytes(w[1]));
      have_format = true;
    } else if (w[0] == "element") {
      if (w.size() != 3) fail(path, line_no, "malformed element line " + quote_bytes(line));
      PlyElementDecl e;
      e.name = w[1];
      e.count = parse_count(w[2], path, line_no);
      h.elements.push_back(std::move(e));
    } else if (w[0] == "property") {
      if (h.elements.empty()) fail(path, line_no, "property before any element");
      PlyPropertyDecl p;
      if (w.size() == 5 && w[1] == "list") {
        parse_type(w[2], path, line_no);
        p.type = parse_type(w[3], path, line_no);
        p.is_list = true;
        p.name = w[4];
      } else if (w.size() == 3) {
        p.type = parse_type(w[1], path, line_no);
        p.name = w[2];
      } else {
        fail(path, line_no, "malformed property line " + quote_bytes(line));
      }
      auto& props = h.elements.back().properties;
      for (const auto& q : props)
        if (q.name == p.name) fail(path, line_no, "property " + quote_bytes(p.name) + " is declared twice");
      props.push_back(std::move(p));
    } else if (w[0] == "end_header") {
      break;
    } else {
      fail(path, line_no, "unknown header keyword " + quote_bytes(w[0]));
    }
  }
  if (!have_format) throw InputError(path + ": PLY header has no 'format' line");
  return h;
}

}  // namespace arapgs
