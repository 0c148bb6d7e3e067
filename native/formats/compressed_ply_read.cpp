// Reading a PlayCanvas / SuperSplat compressed PLY (compressed_ply_layout.hpp)
// into a GaussianScene. Properties are found by name; every count is checked
// against the others and against the bytes the file holds before anything is
// allocated, so a lying header fails with a message instead of a huge allocation.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/errors.hpp"
#include "core/quoted.hpp"
#include "core/sh_basis.hpp"
#include "formats/compressed_ply_layout.hpp"
#include "formats/format_io.hpp"
#include "io/mapped_file.hpp"
#include "io/ply_header.hpp"

namespace arapgs {

namespace {

using namespace compressed_ply;

// One element's rows in the file, and where its properties sit in a row.
struct ElementRows {
  const uint8_t* rows = nullptr;
  size_t row_bytes = 0;
  std::vector<size_t> offsets;  // per requested property, bytes into a row
};

struct CompressedBody {
  int64_t chunks = 0;
  int64_t splats = 0;
  bool colour_bounds = false;
  int sh_columns = 0;  // 0, 9, 24 or 45
  ElementRows chunk, vertex, sh;
};

const char* format_word(PlyFormat f) {
  switch (f) {
    case PlyFormat::Ascii: return "ascii";
    case PlyFormat::BinaryLittleEndian: return "binary_little_endian";
    case PlyFormat::BinaryBigEndian: return "binary_big_endian";
  }
  return "?";
}

void check_elements(const PlyHeader& h, const std::string& path) {
  if (h.format != PlyFormat::BinaryLittleEndian)
    throw InputError(path + ": compressed PLY must be binary_little_endian, but this file is " +
                     format_word(h.format));
  for (const auto& e : h.elements) {
    if (e.name != "chunk" && e.name != "vertex" && e.name != "sh")
      throw InputError(path + ": compressed PLY has only chunk, vertex and sh elements, but this file has " +
                       quote_bytes(e.name));
    if (e.has_list())
      throw InputError(path + ": compressed PLY element " + quote_bytes(e.name) + " has a list property");
    if (h.find_element(e.name) != &e)
      throw InputError(path + ": compressed PLY declares the element " + quote_bytes(e.name) + " twice");
  }
  if (!h.find_element("vertex")) throw InputError(path + ": compressed PLY has no 'vertex' element");
}

// The row offset of property `name` of element `e`, which must have type `type`.
size_t property_offset(const PlyElementDecl& e, const std::string& name, ScalarType type, const std::string& path) {
  size_t offset = 0;
  for (const auto& p : e.properties) {
    if (p.name == name) {
      if (p.type != type)
        throw InputError(path + ": compressed PLY property " + quote_bytes(e.name + "." + name) + " has type " +
                         scalar_ply_name(p.type) + "; expected " + scalar_ply_name(type));
      return offset;
    }
    offset += scalar_size(p.type);
  }
  throw InputError(path + ": compressed PLY element " + quote_bytes(e.name) + " lacks the property " + quote_bytes(name));
}

void bind_chunk_properties(const PlyElementDecl& e, CompressedBody& body, const std::string& path) {
  body.colour_bounds = e.find("min_r") >= 0;
  const int count = body.colour_bounds ? kChunkFloats : kChunkBoundCount;
  for (int i = 0; i < count; ++i)
    body.chunk.offsets.push_back(property_offset(e, kChunkProperties[i], ScalarType::Float32, path));
}

void bind_vertex_properties(const PlyElementDecl& e, CompressedBody& body, const std::string& path) {
  for (const char* name : kPackedFields)
    body.vertex.offsets.push_back(property_offset(e, name, ScalarType::UInt32, path));
}

// The sh element's f_rest_0 .. f_rest_{K-1}, uint8, K = 9, 24 or 45.
void bind_sh_properties(const PlyElementDecl& e, CompressedBody& body, const std::string& path) {
  const int k = static_cast<int>(e.properties.size());
  if (k != 9 && k != 24 && k != 45)
    throw InputError(path + ": compressed PLY element 'sh' has " + std::to_string(k) +
                     " properties; expected 9, 24 or 45 (SH degree 1, 2 or 3)");
  for (int i = 0; i < k; ++i)
    body.sh.offsets.push_back(property_offset(e, "f_rest_" + std::to_string(i), ScalarType::UInt8, path));
  body.sh_columns = k;
}

void check_counts(const CompressedBody& body, const PlyElementDecl* sh, const std::string& path) {
  const int64_t needed = body.splats / kChunkSplats + (body.splats % kChunkSplats != 0);
  if (body.chunks != needed)
    throw InputError(path + ": compressed PLY with " + std::to_string(body.splats) + " vertices needs " +
                     std::to_string(needed) + " chunks of " + std::to_string(kChunkSplats) + ", but declares " +
                     std::to_string(body.chunks));
  if (sh && sh->count != body.splats)
    throw InputError(path + ": compressed PLY has " + std::to_string(sh->count) + " sh rows for " +
                     std::to_string(body.splats) + " vertices");
}

// Points each element at its rows, in the header's order, once the file is known to hold them all.
void locate_rows(const PlyHeader& h, const uint8_t* data, size_t file_size, CompressedBody& body,
                 const std::string& path) {
  unsigned __int128 need = 0;
  for (const auto& e : h.elements) need += static_cast<unsigned __int128>(e.count) * e.row_bytes();
  const size_t available = file_size - h.data_offset;
  if (need > available) {
    std::string promised;
    for (const auto& e : h.elements)
      promised += (promised.empty() ? "" : ", ") + std::to_string(e.count) + " " + e.name + " rows of " +
                  std::to_string(e.row_bytes()) + " bytes";
    throw InputError(path + ": file is truncated: the header promises " + promised + ", but only " +
                     std::to_string(available) + " bytes follow the header");
  }
  size_t offset = h.data_offset;
  for (const auto& e : h.elements) {
    ElementRows* rows = e.name == "chunk" ? &body.chunk : e.name == "vertex" ? &body.vertex : &body.sh;
    rows->rows = data + offset;
    rows->row_bytes = e.row_bytes();
    offset += static_cast<size_t>(e.count) * e.row_bytes();
  }
}

CompressedBody describe_body(const PlyHeader& h, const uint8_t* data, size_t file_size, const std::string& path) {
  check_elements(h, path);
  const PlyElementDecl* chunk = h.find_element("chunk");
  const PlyElementDecl* vertex = h.find_element("vertex");
  const PlyElementDecl* sh = h.find_element("sh");
  if (!chunk) throw InputError(path + ": compressed PLY has no 'chunk' element");
  CompressedBody body;
  body.chunks = chunk->count;
  body.splats = vertex->count;
  bind_chunk_properties(*chunk, body, path);
  bind_vertex_properties(*vertex, body, path);
  if (sh) bind_sh_properties(*sh, body, path);
  check_counts(body, sh, path);
  locate_rows(h, data, file_size, body, path);
  return body;
}

template <class T>
T load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// a·(1 − t) + b·t, in double as splat-transform computes it.
double lerp(double a, double b, double t) { return a * (1 - t) + b * t; }

// The chunk's 18 bounds; without colour bounds the colour lerps over [0, 1].
void load_chunk_bounds(const CompressedBody& body, int64_t c, double bounds[kChunkFloats]) {
  const uint8_t* row = body.chunk.rows + static_cast<size_t>(c) * body.chunk.row_bytes;
  for (size_t i = 0; i < body.chunk.offsets.size(); ++i) bounds[i] = load<float>(row + body.chunk.offsets[i]);
  if (!body.colour_bounds)
    for (int i = 0; i < 3; ++i) bounds[kColourMin + i] = 0.0, bounds[kColourMax + i] = 1.0;
}

// Opacity from its 8-bit alpha; the end bytes get finite logits (compressed_ply_layout.hpp).
float opacity_from_alpha(double alpha) {
  const double a = std::clamp(alpha, kAlphaEpsilon, 1.0 - kAlphaEpsilon);
  return static_cast<float>(-std::log(1 / a - 1));
}

void decode_splat(const uint32_t packed[4], const double bounds[kChunkFloats], int64_t i, GaussianScene& scene) {
  double t[4];
  unpack_11_10_11(packed[0], t);
  for (int a = 0; a < 3; ++a)
    scene.means[3 * i + a] = static_cast<float>(lerp(bounds[kPositionMin + a], bounds[kPositionMax + a], t[a]));
  unpack_rotation(packed[1], &scene.rotations[4 * i]);
  unpack_11_10_11(packed[2], t);
  for (int a = 0; a < 3; ++a)
    scene.log_scales[3 * i + a] = static_cast<float>(lerp(bounds[kScaleMin + a], bounds[kScaleMax + a], t[a]));
  unpack_8888(packed[3], t);
  for (int a = 0; a < 3; ++a) {
    const double colour = lerp(bounds[kColourMin + a], bounds[kColourMax + a], t[a]);
    scene.f_dc[3 * i + a] = static_cast<float>((colour - 0.5) / sh::kC0);
  }
  scene.opacity[i] = opacity_from_alpha(t[3]);
}

void decode_sh(const CompressedBody& body, int64_t i, GaussianScene& scene) {
  const uint8_t* row = body.sh.rows + static_cast<size_t>(i) * body.sh.row_bytes;
  float* out = &scene.f_rest[static_cast<size_t>(i) * body.sh_columns];
  for (int k = 0; k < body.sh_columns; ++k) out[k] = unpack_sh(row[body.sh.offsets[k]]);
}

void decode_chunk(const CompressedBody& body, int64_t c, GaussianScene& scene) {
  double bounds[kChunkFloats];
  load_chunk_bounds(body, c, bounds);
  const int64_t i1 = std::min(body.splats, (c + 1) * kChunkSplats);
  for (int64_t i = c * kChunkSplats; i < i1; ++i) {
    const uint8_t* row = body.vertex.rows + static_cast<size_t>(i) * body.vertex.row_bytes;
    uint32_t packed[kPackedFieldCount];
    for (int f = 0; f < kPackedFieldCount; ++f) packed[f] = load<uint32_t>(row + body.vertex.offsets[f]);
    decode_splat(packed, bounds, i, scene);
    if (body.sh_columns) decode_sh(body, i, scene);
  }
}

int sh_degree_for_columns(int columns) { return columns == 0 ? 0 : columns == 9 ? 1 : columns == 24 ? 2 : 3; }

}  // namespace

GaussianScene read_compressed_ply(const std::string& path, SceneReadInfo& info, DecodeBudget& budget) {
  MappedFile file(path);
  const PlyHeader h = parse_ply_header(file.data(), file.size(), path);
  const CompressedBody body =
      describe_body(h, reinterpret_cast<const uint8_t*>(file.data()), file.size(), path);

  budget.admit(body.splats, sh_degree_for_columns(body.sh_columns), file.size());
  GaussianScene scene;
  scene.allocate(body.splats, sh_degree_for_columns(body.sh_columns), false);
#pragma omp parallel for schedule(static)
  for (int64_t c = 0; c < body.chunks; ++c) decode_chunk(body, c, scene);

  info.detail = std::string("binary_little_endian, ") + std::to_string(body.chunks) + " chunks" +
                (body.colour_bounds ? ", colour bounds" : "");
  return scene;
}

}  // namespace arapgs
