// Writing a GaussianScene as a PLY file.
#include <algorithm>
#include <charconv>
#include <cstring>
#include <map>
#include <set>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/ply_io.hpp"
#include "io/ply_schema.hpp"

namespace arapgs {

namespace {

struct OutputColumn {
  std::string name;
  ScalarType type;          // type written to the file
  const uint8_t* src;       // value of Gaussian 0
  size_t src_stride;        // bytes between Gaussians
  bool from_float;          // standard attribute (float32 in memory); else raw extra bytes
};

// The source layout is reusable when it names exactly the scene's attributes.
bool layout_matches(const GaussianScene& s) {
  if (!s.layout.valid) return false;
  std::set<std::string> want;
  for (const auto& p : standard_vertex_properties(s.sh_degree, s.has_normals)) want.insert(p.name);
  std::map<std::string, ScalarType> extras;
  for (const auto& e : s.extras) extras[e.name] = e.type;
  size_t standard_seen = 0, extras_seen = 0;
  std::set<std::string> seen;
  for (const auto& p : s.layout.vertex_properties) {
    if (!seen.insert(p.name).second) return false;
    if (want.count(p.name)) {
      if (!scalar_is_float(p.type)) return false;
      ++standard_seen;
    } else {
      auto it = extras.find(p.name);
      if (it == extras.end() || it->second != p.type) return false;
      ++extras_seen;
    }
  }
  return standard_seen == want.size() && extras_seen == extras.size();
}

std::vector<OutputColumn> output_columns(const GaussianScene& s, bool keep_layout) {
  std::vector<PlyLayout::Property> props;
  if (keep_layout && layout_matches(s)) {
    props = s.layout.vertex_properties;
  } else {
    props = standard_vertex_properties(s.sh_degree, s.has_normals);
    for (const auto& e : s.extras) props.push_back({e.name, e.type});
  }
  std::vector<OutputColumn> cols;
  for (const auto& p : props) {
    OutputColumn c{p.name, p.type, nullptr, 0, false};
    if (auto slot = standard_slot(p.name)) {
      // An empty scene's arrays are null, and offsetting a null pointer is undefined.
      if (s.count > 0) c.src = reinterpret_cast<const uint8_t*>(attribute_data(s, slot->attribute) + slot->component);
      c.src_stride = sizeof(float) * attribute_width(s, slot->attribute);
      c.from_float = true;
    } else {
      for (const auto& e : s.extras)
        if (e.name == p.name) c.src = e.data.data();
      c.src_stride = scalar_size(p.type);
    }
    cols.push_back(c);
  }
  return cols;
}

std::string make_header(const GaussianScene& s, const std::vector<OutputColumn>& cols, bool ascii,
                        bool keep_layout) {
  std::string h = "ply\n";
  h += ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n";
  if (keep_layout)
    for (const auto& line : s.layout.header_lines) h += line + "\n";
  h += "element vertex " + std::to_string(s.count) + "\n";
  for (const auto& c : cols) h += std::string("property ") + scalar_ply_name(c.type) + " " + c.name + "\n";
  h += "end_header\n";
  return h;
}

template <class T>
T read_as(const OutputColumn& c, int64_t i) {
  const uint8_t* p = c.src + static_cast<size_t>(i) * c.src_stride;
  if (c.from_float) {
    float f;
    std::memcpy(&f, p, sizeof f);
    return static_cast<T>(f);
  }
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Copies one column of rows [i0, i1) into interleaved rows: a tight loop per
// column type, like the reader's decode.
template <class Src, class Dst>
void encode_column(const OutputColumn& c, int64_t i0, int64_t i1, uint8_t* rows, size_t row_bytes, size_t offset) {
  for (int64_t i = i0; i < i1; ++i) {
    Src v;
    std::memcpy(&v, c.src + static_cast<size_t>(i) * c.src_stride, sizeof v);
    const Dst d = static_cast<Dst>(v);
    std::memcpy(rows + static_cast<size_t>(i - i0) * row_bytes + offset, &d, sizeof d);
  }
}

void encode_raw(const OutputColumn& c, int64_t i0, int64_t i1, uint8_t* rows, size_t row_bytes, size_t offset) {
  const size_t n = scalar_size(c.type);
  for (int64_t i = i0; i < i1; ++i)
    std::memcpy(rows + static_cast<size_t>(i - i0) * row_bytes + offset, c.src + static_cast<size_t>(i) * c.src_stride, n);
}

void encode_rows(const OutputColumn& c, int64_t i0, int64_t i1, uint8_t* rows, size_t row_bytes, size_t offset) {
  if (!c.from_float) return encode_raw(c, i0, i1, rows, row_bytes, offset);
  if (c.type == ScalarType::Float64) return encode_column<float, double>(c, i0, i1, rows, row_bytes, offset);
  return encode_column<float, float>(c, i0, i1, rows, row_bytes, offset);
}

void write_binary_body(const GaussianScene& s, const std::vector<OutputColumn>& cols, AtomicFile& f) {
  size_t row_bytes = 0;
  std::vector<size_t> offsets;
  for (const auto& c : cols) {
    offsets.push_back(row_bytes);
    row_bytes += scalar_size(c.type);
  }
  const int64_t chunk = std::max<int64_t>(1, (8 << 20) / std::max<size_t>(row_bytes, 1));
  const int64_t block = 1024;  // rows per cache-sized piece of a chunk
  Array<uint8_t> buf(static_cast<size_t>(chunk) * row_bytes);
  for (int64_t c0 = 0; c0 < s.count; c0 += chunk) {
    const int64_t c1 = std::min(s.count, c0 + chunk);
    const int64_t nblocks = (c1 - c0 + block - 1) / block;
#pragma omp parallel for schedule(static)
    for (int64_t b = 0; b < nblocks; ++b) {
      const int64_t i0 = c0 + b * block, i1 = std::min(c1, i0 + block);
      uint8_t* rows = buf.data() + static_cast<size_t>(i0 - c0) * row_bytes;
      for (size_t k = 0; k < cols.size(); ++k) encode_rows(cols[k], i0, i1, rows, row_bytes, offsets[k]);
    }
    f.write(buf.data(), static_cast<size_t>(c1 - c0) * row_bytes);
  }
}

template <class T>
void append_number(std::string& line, T v) {
  char tmp[64];
  auto r = std::to_chars(tmp, tmp + sizeof tmp, v);  // shortest form that reads back exactly
  line.append(tmp, r.ptr);
}

void append_ascii_value(std::string& line, const OutputColumn& c, int64_t i) {
  switch (c.type) {
    case ScalarType::Int8: return append_number(line, int(read_as<int8_t>(c, i)));
    case ScalarType::UInt8: return append_number(line, unsigned(read_as<uint8_t>(c, i)));
    case ScalarType::Int16: return append_number(line, read_as<int16_t>(c, i));
    case ScalarType::UInt16: return append_number(line, read_as<uint16_t>(c, i));
    case ScalarType::Int32: return append_number(line, read_as<int32_t>(c, i));
    case ScalarType::UInt32: return append_number(line, read_as<uint32_t>(c, i));
    case ScalarType::Float32: return append_number(line, read_as<float>(c, i));
    case ScalarType::Float64: return append_number(line, read_as<double>(c, i));
  }
}

void write_ascii_body(const GaussianScene& s, const std::vector<OutputColumn>& cols, AtomicFile& f) {
  std::string text;
  for (int64_t i = 0; i < s.count; ++i) {
    for (size_t k = 0; k < cols.size(); ++k) {
      if (k) text += ' ';
      append_ascii_value(text, cols[k], i);
    }
    text += '\n';
    if (text.size() > (1 << 20)) {
      f.write(text.data(), text.size());
      text.clear();
    }
  }
  f.write(text.data(), text.size());
}

}  // namespace

void write_ply(const GaussianScene& scene, const std::string& path, const PlyWriteOptions& options) {
  scene.check_consistent("write_ply(" + path + ")");
  const bool keep = options.keep_source_layout && layout_matches(scene);
  const auto cols = output_columns(scene, keep);
  const std::string header = make_header(scene, cols, options.ascii, keep);
  AtomicFile f(path);
  f.write(header.data(), header.size());
  if (options.ascii) write_ascii_body(scene, cols, f);
  else write_binary_body(scene, cols, f);
  f.commit();
}

}  // namespace arapgs
