// Reading a standard 3DGS PLY into a GaussianScene.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <set>

#include "core/errors.hpp"
#include "core/quoted.hpp"
#include "io/decode_budget.hpp"
#include "io/mapped_file.hpp"
#include "io/ply_header.hpp"
#include "io/ply_io.hpp"
#include "io/nonfinite_rows.hpp"
#include "io/ply_schema.hpp"

namespace arapgs {

namespace {

// Where one file property goes in the scene.
struct ColumnBinding {
  std::string name;
  size_t src_offset = 0;  // bytes into a binary row
  ScalarType src_type = ScalarType::Float32;
  uint8_t* dst = nullptr;  // value of Gaussian 0
  size_t dst_stride = 0;   // bytes between Gaussians
  bool to_float = false;   // standard property: convert to float32; extra: keep raw
};

void reject_unsupported_variants(const PlyHeader& h, const std::string& path) {
  const PlyElementDecl* v = h.find_element("vertex");
  if (is_compressed_ply(h))
    throw InputError(path + ": a compressed PLY (SuperSplat/PlayCanvas 'compressed.ply'): read it with "
                     "arap_gs.load_splats, which reads every splat format (load_ply reads the standard 3DGS PLY)");
  if (!v) throw InputError(path + ": PLY file has no 'vertex' element");
  for (const auto& e : h.elements)
    if (e.name != "vertex" && e.count > 0)
      throw InputError(path + ": PLY element " + quote_bytes(e.name) + " (" + std::to_string(e.count) +
                       " items) is not part of a Gaussian splat file");
  if (v->has_list())
    throw InputError(path + ": vertex element has list properties, which a Gaussian splat file cannot have");
}

struct VertexSchema {
  int sh_degree = 0;
  bool has_normals = false;
};

// Checks names and types of the vertex properties; finds SH degree and normals.
VertexSchema classify_properties(const PlyElementDecl& v, const std::string& path) {
  std::set<std::string> present;
  std::vector<int> rest_indices;
  for (const auto& p : v.properties) {
    auto slot = standard_slot(p.name);
    if (!slot) continue;
    if (!scalar_is_float(p.type))
      throw InputError(path + ": property " + quote_bytes(p.name) + " has type " + scalar_ply_name(p.type) +
                       "; 3DGS properties must be float or double");
    present.insert(p.name);
    if (slot->attribute == Attribute::FRest) rest_indices.push_back(slot->component);
  }
  std::vector<std::string> missing;
  for (const char* n : {"x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0", "scale_1",
                        "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"})
    if (!present.count(n)) missing.push_back(n);
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    throw InputError(path + ": not a 3DGS scene: missing required vertex properties " + list);
  }
  VertexSchema s;
  int normals = int(present.count("nx") + present.count("ny") + present.count("nz"));
  if (normals != 0 && normals != 3)
    throw InputError(path + ": normals must be all of nx, ny, nz or none");
  s.has_normals = normals == 3;
  std::sort(rest_indices.begin(), rest_indices.end());
  const int k = static_cast<int>(rest_indices.size());
  int degree = -1;
  for (int d = 0; d < 4; ++d)
    if (kRestCountForDegree[d] == k) degree = d;
  if (degree < 0 || (k > 0 && rest_indices.back() != k - 1))
    throw InputError(path + ": found " + std::to_string(k) +
                     " f_rest properties; a 3DGS scene has f_rest_0 .. f_rest_{K-1} with K = 0, 9, 24 or 45");
  s.sh_degree = degree;
  return s;
}

// Allocates the scene and binds every file property to its destination.
std::vector<ColumnBinding> bind_columns(const PlyElementDecl& v, GaussianScene& scene) {
  std::vector<ColumnBinding> cols;
  size_t offset = 0;
  for (const auto& p : v.properties) {
    ColumnBinding c;
    c.name = p.name;
    c.src_offset = offset;
    c.src_type = p.type;
    offset += scalar_size(p.type);
    if (auto slot = standard_slot(p.name)) {
      const int width = attribute_width(scene, slot->attribute);
      // An empty scene's arrays are null, and offsetting a null pointer is undefined.
      if (scene.count > 0) c.dst = reinterpret_cast<uint8_t*>(attribute_data(scene, slot->attribute) + slot->component);
      c.dst_stride = sizeof(float) * static_cast<size_t>(width);
      c.to_float = true;
    } else {
      ExtraProperty e;
      e.name = p.name;
      e.type = p.type;
      e.data.resize(static_cast<size_t>(scene.count) * scalar_size(p.type));
      scene.extras.push_back(std::move(e));
      c.dst_stride = scalar_size(p.type);
    }
    cols.push_back(c);
  }
  // Extras were appended while binding; their buffers are stable only now.
  size_t extra = 0;
  for (auto& c : cols)
    if (!c.to_float) c.dst = scene.extras[extra++].data.data();
  return cols;
}

template <class T>
T load_value(const char* p, bool swap) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if (swap) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    std::reverse(b, b + sizeof(T));
    std::memcpy(&v, b, sizeof(T));
  }
  return v;
}

// Returns whether any converted (standard) value was NaN or Inf: a cheap
// screen on the exponent bits, so clean files skip the detailed check.
template <class T, bool ToFloat, bool Swap>
bool decode_column(const char* rows, size_t row_bytes, int64_t i0, int64_t i1, const ColumnBinding& c) {
  const char* src = rows + c.src_offset;
  uint32_t nonfinite = 0;
  for (int64_t i = i0; i < i1; ++i) {
    const T v = load_value<T>(src + static_cast<size_t>(i) * row_bytes, Swap);
    uint8_t* d = c.dst + static_cast<size_t>(i) * c.dst_stride;
    if constexpr (ToFloat) {
      const float f = static_cast<float>(v);
      uint32_t bits;
      std::memcpy(&bits, &f, sizeof bits);
      nonfinite |= (bits & 0x7f800000u) == 0x7f800000u;
      std::memcpy(d, &f, sizeof f);
    } else {
      std::memcpy(d, &v, sizeof v);
    }
  }
  return nonfinite != 0;
}

template <class T>
bool decode_typed(const char* rows, size_t row_bytes, int64_t i0, int64_t i1, const ColumnBinding& c, bool swap) {
  if (c.to_float) {
    return swap ? decode_column<T, true, true>(rows, row_bytes, i0, i1, c)
                : decode_column<T, true, false>(rows, row_bytes, i0, i1, c);
  }
  return swap ? decode_column<T, false, true>(rows, row_bytes, i0, i1, c)
              : decode_column<T, false, false>(rows, row_bytes, i0, i1, c);
}

bool decode_rows(const char* rows, size_t row_bytes, int64_t i0, int64_t i1, const ColumnBinding& c,
                 bool swap) {
  switch (c.src_type) {
    case ScalarType::Int8: return decode_typed<int8_t>(rows, row_bytes, i0, i1, c, swap);
    case ScalarType::UInt8: return decode_typed<uint8_t>(rows, row_bytes, i0, i1, c, swap);
    case ScalarType::Int16: return decode_typed<int16_t>(rows, row_bytes, i0, i1, c, swap);
    case ScalarType::UInt16: return decode_typed<uint16_t>(rows, row_bytes, i0, i1, c, swap);
    case ScalarType::Int32: return decode_typed<int32_t>(rows, row_bytes, i0, i1, c, swap);
    case ScalarType::UInt32: return decode_typed<uint32_t>(rows, row_bytes, i0, i1, c, swap);
    case ScalarType::Float32: return decode_typed<float>(rows, row_bytes, i0, i1, c, swap);
    case ScalarType::Float64: return decode_typed<double>(rows, row_bytes, i0, i1, c, swap);
  }
  return false;
}

void check_binary_size(const PlyElementDecl& v, size_t available, const std::string& path) {
  const size_t row = v.row_bytes();
  const unsigned __int128 need = static_cast<unsigned __int128>(v.count) * row;
  if (need > available)
    throw InputError(path + ": file is truncated: the header promises " + std::to_string(v.count) +
                     " vertices of " + std::to_string(row) + " bytes, but only " + std::to_string(available) +
                     " bytes follow the header");
}

// Rows are decoded in blocks that fit in cache: every property of a block,
// then the next block, so the file is streamed once; a decoded block's pages
// are released from the map, so the peak is the scene plus a few blocks rather
// than the scene plus the file. Returns whether any standard value may be non-finite.
bool decode_binary(const char* rows, const PlyElementDecl& v, const std::vector<ColumnBinding>& cols,
                   bool swap) {
  const size_t row_bytes = v.row_bytes();
  const int64_t block = 2048;
  const int64_t nblocks = (v.count + block - 1) / block;
  int suspicious = 0;
#pragma omp parallel for schedule(static) reduction(| : suspicious)
  for (int64_t b = 0; b < nblocks; ++b) {
    const int64_t i0 = b * block, i1 = std::min(v.count, i0 + block);
    for (const auto& c : cols) suspicious |= decode_rows(rows, row_bytes, i0, i1, c, swap) ? 1 : 0;
    MappedFile::release(rows + size_t(i0) * row_bytes, size_t(i1 - i0) * row_bytes);
  }
  return suspicious != 0;
}

class AsciiCursor {
 public:
  AsciiCursor(const char* b, const char* e, const std::string& path) : p_(b), e_(e), path_(path) {}

  template <class T>
  T next(int64_t row, const std::string& prop) {
    while (p_ < e_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\n' || *p_ == '\r')) ++p_;
    if (p_ == e_)
      throw InputError(path_ + ": file is truncated: ASCII data ends at vertex " + std::to_string(row) +
                       ", property " + quote_bytes(prop));
    const char* start = p_;
    while (p_ < e_ && !(*p_ == ' ' || *p_ == '\t' || *p_ == '\n' || *p_ == '\r')) ++p_;
    T v{};
    auto [ptr, ec] = std::from_chars(start, p_, v);
    if (ec != std::errc() || ptr != p_) {
      if (std::is_floating_point<T>::value && parse_special(start, p_, v)) return v;
      throw InputError(path_ + ": vertex " + std::to_string(row) + ", property " + quote_bytes(prop) + ": " +
                       quote_bytes(std::string_view(start, size_t(p_ - start)), 40) + " is not a valid number");
    }
    return v;
  }

 private:
  template <class T>
  static bool parse_special(const char* b, const char* e, T& v) {
    std::string s(b, e);
    std::transform(s.begin(), s.end(), s.begin(), ::tolower);
    if (s == "nan" || s == "-nan") { v = static_cast<T>(NAN); return true; }
    if (s == "inf" || s == "infinity") { v = static_cast<T>(INFINITY); return true; }
    if (s == "-inf" || s == "-infinity") { v = static_cast<T>(-INFINITY); return true; }
    return false;
  }
  const char* p_;
  const char* e_;
  const std::string& path_;
};

template <class T>
void store_ascii(AsciiCursor& in, int64_t i, const ColumnBinding& c) {
  using Parse = std::conditional_t<std::is_floating_point<T>::value, T, int64_t>;
  Parse v = in.next<Parse>(i, c.name);
  uint8_t* d = c.dst + static_cast<size_t>(i) * c.dst_stride;
  if (c.to_float) {
    float f = static_cast<float>(v);
    std::memcpy(d, &f, sizeof f);
  } else {
    T t = static_cast<T>(v);
    std::memcpy(d, &t, sizeof t);
  }
}

void decode_ascii(const char* b, const char* e, const PlyElementDecl& v,
                  const std::vector<ColumnBinding>& cols, const std::string& path) {
  AsciiCursor in(b, e, path);
  for (int64_t i = 0; i < v.count; ++i) {
    for (const auto& c : cols) {
      switch (c.src_type) {
        case ScalarType::Int8: store_ascii<int8_t>(in, i, c); break;
        case ScalarType::UInt8: store_ascii<uint8_t>(in, i, c); break;
        case ScalarType::Int16: store_ascii<int16_t>(in, i, c); break;
        case ScalarType::UInt16: store_ascii<uint16_t>(in, i, c); break;
        case ScalarType::Int32: store_ascii<int32_t>(in, i, c); break;
        case ScalarType::UInt32: store_ascii<uint32_t>(in, i, c); break;
        case ScalarType::Float32: store_ascii<float>(in, i, c); break;
        case ScalarType::Float64: store_ascii<double>(in, i, c); break;
      }
    }
  }
}

// Each value needs at least one character and one separator.
void check_ascii_size(const PlyElementDecl& v, size_t available, const std::string& path) {
  const unsigned __int128 min_bytes = static_cast<unsigned __int128>(v.count) * v.properties.size() * 2;
  if (min_bytes > available + 1)
    throw InputError(path + ": file is truncated: the header promises " + std::to_string(v.count) +
                     " vertices of " + std::to_string(v.properties.size()) + " values, but only " +
                     std::to_string(available) + " bytes of ASCII data follow the header");
}

const char* format_name(PlyFormat f) {
  switch (f) {
    case PlyFormat::Ascii: return "ascii";
    case PlyFormat::BinaryLittleEndian: return "binary_little_endian";
    case PlyFormat::BinaryBigEndian: return "binary_big_endian";
  }
  return "?";
}

GaussianScene read_ply_within(const std::string& path, const PlyReadOptions& options, PlyReadInfo* info_out,
                              DecodeBudget& budget) {
  MappedFile file(path);
  const PlyHeader h = parse_ply_header(file.data(), file.size(), path);
  reject_unsupported_variants(h, path);
  const PlyElementDecl& v = *h.find_element("vertex");
  const VertexSchema schema = classify_properties(v, path);
  // Only the vertex element may hold data (checked above), so it starts right after the header.
  const size_t available = file.size() - h.data_offset;
  if (h.format == PlyFormat::Ascii) check_ascii_size(v, available, path);
  else check_binary_size(v, available, path);

  budget.admit(v.count, schema.sh_degree, file.size());
  GaussianScene scene;
  scene.allocate(v.count, schema.sh_degree, schema.has_normals);
  const auto cols = bind_columns(v, scene);
  const char* body = file.data() + h.data_offset;
  bool suspicious = true;  // ASCII: always run the detailed check
  if (h.format == PlyFormat::Ascii) decode_ascii(body, file.data() + file.size(), v, cols, path);
  else suspicious = decode_binary(body, v, cols, h.format == PlyFormat::BinaryBigEndian);

  scene.layout.header_lines = h.header_lines;
  for (const auto& p : v.properties) scene.layout.vertex_properties.push_back({p.name, p.type});
  scene.layout.valid = true;

  PlyReadInfo info;
  info.format = format_name(h.format);
  if (suspicious) info.dropped_nonfinite = handle_nonfinite_rows(scene, options.drop_nonfinite, path);
  if (info_out) *info_out = info;
  return scene;
}

}  // namespace

GaussianScene read_ply(const std::string& path, const PlyReadOptions& options, PlyReadInfo* info_out) {
  DecodeBudget budget(path, "PLY", 0, options.max_gaussians);
  try {
    return read_ply_within(path, options, info_out, budget);
  } catch (const std::bad_alloc&) {
    budget.out_of_memory();
  }
}

}  // namespace arapgs
