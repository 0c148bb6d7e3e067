// Writing glTF 2.0 splats (KHR_gaussian_splatting): one POINTS primitive on one node with
// no transform, its attributes in one buffer, one buffer view each (4-byte aligned): a
// .glb (the buffer as its BIN chunk) or a .gltf with the buffer in NAME.bin beside it.
// Attributes are float, rotation optionally normalized signed short; glTF's axes from the
// engine's by the exact flip of gltf_splat_names.hpp. Also written: COLOR_0 (unsigned
// byte normalized RGBA), the extension's fallback for viewers without it (the DC colour
// clamped to [0, 1] and decoded from sRGB to linear, opacity as alpha), and POSITION's
// min/max, which glTF requires. Each attribute is computed into one reused buffer and
// written out before the next, so the writer holds one attribute at a time.
// With GltfWriteOptions::spz the primitive is KHR_gaussian_splatting_compression_spz_2 (draft):
// one SPZ version 2 blob (formats/spz_write.cpp, SPZ's own axes inside, as the draft's LUF
// pack option gives) in buffer view 0, the attributes' accessors without buffer views.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "core/sh_basis.hpp"
#include "formats/format_io.hpp"
#include "formats/glb_container.hpp"
#include "formats/gltf_accessor.hpp"
#include "formats/gltf_splat_names.hpp"
#include "io/atomic_file.hpp"

namespace arapgs {
namespace {

using nlohmann::json;
using namespace gltf;

constexpr int kArrayBuffer = 34962;

// One attribute of the primitive as the file stores it.
struct Segment {
  std::string semantic;
  int component_type;
  bool normalized;
  int components;
  size_t bytes;  // count * components * component size
};

size_t component_size(int type) { return type == kFloat ? 4 : type == kShort ? 2 : 1; }

std::vector<Segment> segments_for(const GaussianScene& s, bool short_rotation) {
  const size_t n = size_t(s.count);
  auto seg = [&](std::string name, int type, bool norm, int k) {
    return Segment{std::move(name), type, norm, k, n * size_t(k) * component_size(type)};
  };
  std::vector<Segment> out = {seg(kPosition, kFloat, false, 3),
                              seg("COLOR_0", kUnsignedByte, true, 4),
                              seg(kRotation, short_rotation ? kShort : kFloat, short_rotation, 4),
                              seg(kScale, kFloat, false, 3),
                              seg(kOpacity, kFloat, false, 1),
                              seg(sh_attribute(0, 0), kFloat, false, 3)};
  for (int l = 1; l <= s.sh_degree; ++l)
    for (int c = 0; c < 2 * l + 1; ++c) out.push_back(seg(sh_attribute(l, c), kFloat, false, 3));
  return out;
}

double srgb_to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

// The quaternion (w, x, y, z) glTF stores: unit, x y z w. One within 2^-20 of unit length
// is kept as it is (a quaternion read from glTF goes back bit for bit); another is divided
// by its length; a zero one becomes the identity.
void unit_quaternion(const float* q, double out[4]) {
  const double n2 = double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] + double(q[3]) * q[3];
  const double scale = std::abs(n2 - 1.0) <= 1.0 / (1 << 20) ? 1.0 : n2 > 0 ? 1.0 / std::sqrt(n2) : 0.0;
  if (scale == 0.0) {
    out[0] = 0, out[1] = 0, out[2] = 0, out[3] = 1;
    return;
  }
  out[0] = q[1] * scale, out[1] = q[2] * scale, out[2] = q[3] * scale, out[3] = q[0] * scale;
}

// Fills `buffer` with segment `index`'s bytes (the engine's axes turned into glTF's).
void encode_segment(const GaussianScene& s, size_t index, const Segment& seg, std::vector<uint8_t>& buffer) {
  buffer.resize(seg.bytes);
  const int64_t n = s.count;
  const spz::AxisChange axes = gltf_axes_change();
  const float* f = axes.flip;
  float* out = reinterpret_cast<float*>(buffer.data());
  const int m = s.sh_rest_per_channel();
  switch (index) {
    case 0:
#pragma omp parallel for schedule(static)
      for (int64_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) out[3 * i + a] = s.means[3 * size_t(i) + a] * f[a];
      return;
    case 1: {
      uint8_t* rgba = buffer.data();
#pragma omp parallel for schedule(static)
      for (int64_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) {
          const double v = std::clamp(0.5 + sh::kC0 * s.f_dc[3 * size_t(i) + c], 0.0, 1.0);
          rgba[4 * i + c] = uint8_t(std::lround(srgb_to_linear(v) * 255.0));
        }
        rgba[4 * i + 3] = uint8_t(std::lround(sigmoid(s.opacity[size_t(i)]) * 255.0));
      }
      return;
    }
    case 2: {
      // The flip conjugates the rotation: x and y change sign with the axes (spz_axes.hpp).
      const double qf[3] = {f[1] * f[2], f[0] * f[2], f[0] * f[1]};
      const bool quantized = seg.component_type == kShort;
      int16_t* shorts = reinterpret_cast<int16_t*>(buffer.data());
#pragma omp parallel for schedule(static)
      for (int64_t i = 0; i < n; ++i) {
        double q[4];
        unit_quaternion(&s.rotations[4 * size_t(i)], q);
        for (int c = 0; c < 3; ++c) q[c] *= qf[c];
        for (int c = 0; c < 4; ++c) {
          if (quantized)
            shorts[4 * i + c] = int16_t(std::lround(std::clamp(q[c], -1.0, 1.0) * 32767.0));
          else
            out[4 * i + c] = float(q[c]);
        }
      }
      return;
    }
    case 3:
#pragma omp parallel for schedule(static)
      for (int64_t i = 0; i < 3 * n; ++i) out[i] = float(std::exp(double(s.log_scales[size_t(i)])));
      return;
    case 4:
#pragma omp parallel for schedule(static)
      for (int64_t i = 0; i < n; ++i) out[i] = float(sigmoid(s.opacity[size_t(i)]));
      return;
    case 5: std::memcpy(out, s.f_dc.data(), seg.bytes); return;
    default: {
      const int k = int(index) - 6;  // the coefficient, band 1 first
      const float sign = spz::sh_flip_sign(k, f);
#pragma omp parallel for schedule(static)
      for (int64_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) out[3 * i + c] = s.f_rest[size_t(i) * 3 * m + size_t(c * m + k)] * sign;
      return;
    }
  }
}

json position_bounds(const GaussianScene& s, bool max) {
  const spz::AxisChange axes = gltf_axes_change();
  const float* f = axes.flip;
  json out = json::array();
  for (int a = 0; a < 3; ++a) {
    float v = max ? -INFINITY : INFINITY;
    for (int64_t i = 0; i < s.count; ++i) {
      const float p = s.means[3 * size_t(i) + a] * f[a];
      v = max ? std::max(v, p) : std::min(v, p);
    }
    out.push_back(double(v));
  }
  return out;
}

// The document around one splat primitive: one scene, one node, one mesh, one buffer (the .bin or
// the GLB's BIN chunk). `spz_view` >= 0 names the buffer view of an SPZ-compressed primitive.
std::string splat_document(json attributes, json accessors, json views, size_t bin_bytes, const std::string& bin_uri,
                           int spz_view) {
  json buffer = {{"byteLength", bin_bytes}};
  if (!bin_uri.empty()) buffer["uri"] = bin_uri;
  json splat = {{"kernel", "ellipse"},
                {"colorSpace", "srgb_rec709_display"},
                {"projection", "perspective"},
                {"sortingMethod", "cameraDistance"}};
  json used = {kSplatExtension};
  if (spz_view >= 0) {
    splat["extensions"] = {{kSpzExtension, {{"bufferView", spz_view}}}};
    used.push_back(kSpzExtension);
  }
  json doc = {
      {"asset", {{"version", "2.0"}, {"generator", "ARAP-GS"}}},
      {"extensionsUsed", used},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"meshes",
       {{{"primitives",
          {{{"attributes", std::move(attributes)},
            {"mode", kPoints},
            {"extensions", {{kSplatExtension, std::move(splat)}}}}}}}}},
      {"buffers", {buffer}},
      {"bufferViews", std::move(views)},
      {"accessors", std::move(accessors)},
  };
  if (spz_view >= 0) doc["extensionsRequired"] = {kSpzExtension};  // no uncompressed fallback: a reader must decode it
  return doc.dump();
}

std::string document(const GaussianScene& s, const std::vector<Segment>& segments, const std::string& bin_uri,
                     size_t bin_bytes) {
  json views = json::array(), accessors = json::array(), attributes = json::object();
  size_t offset = 0;
  for (size_t i = 0; i < segments.size(); ++i) {
    const Segment& seg = segments[i];
    views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", seg.bytes}, {"target", kArrayBuffer}});
    json accessor = {{"bufferView", i},
                     {"componentType", seg.component_type},
                     {"count", s.count},
                     {"type", seg.components == 1 ? "SCALAR" : seg.components == 3 ? "VEC3" : "VEC4"}};
    if (seg.normalized) accessor["normalized"] = true;
    if (i == 0) accessor["min"] = position_bounds(s, false), accessor["max"] = position_bounds(s, true);
    accessors.push_back(std::move(accessor));
    attributes[seg.semantic] = i;
    offset += padded4(seg.bytes);
  }
  return splat_document(std::move(attributes), std::move(accessors), std::move(views), bin_bytes, bin_uri, -1);
}

// The document of an SPZ-compressed primitive: accessors that describe the decoded attributes
// (float; POSITION with the bounds glTF requires) and no buffer view of their own.
std::string spz_document(const GaussianScene& s, const std::string& bin_uri, size_t blob_bytes) {
  json accessors = json::array(), attributes = json::object();
  auto add = [&](const std::string& semantic, const char* type) {
    json accessor = {{"componentType", kFloat}, {"count", s.count}, {"type", type}};
    if (accessors.empty()) accessor["min"] = position_bounds(s, false), accessor["max"] = position_bounds(s, true);
    attributes[semantic] = accessors.size();
    accessors.push_back(std::move(accessor));
  };
  add(kPosition, "VEC3");
  add(kRotation, "VEC4");
  add(kScale, "VEC3");
  add(kOpacity, "SCALAR");
  add(sh_attribute(0, 0), "VEC3");
  for (int l = 1; l <= s.sh_degree; ++l)
    for (int c = 0; c < 2 * l + 1; ++c) add(sh_attribute(l, c), "VEC3");
  json views = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", blob_bytes}}};
  return splat_document(std::move(attributes), std::move(accessors), std::move(views), blob_bytes, bin_uri, 0);
}

void check_writable(const GaussianScene& s, const std::string& path) {
  if (s.count == 0)
    throw InputError(path + ": a glTF file of 0 splats cannot be written (glTF accessors hold at least one element)");
  auto finite = [&](const Array<float>& a, const char* what) {
    for (size_t i = 0; i < a.size(); ++i)
      if (!std::isfinite(a[i]))
        throw InputError(path + ": the scene has a non-finite " + std::string(what) + " (Gaussian " +
                         std::to_string(i / std::max<size_t>(1, a.size() / size_t(s.count))) + "); nothing written");
  };
  finite(s.means, "position");
  finite(s.f_dc, "colour");
  finite(s.opacity, "opacity");
  finite(s.log_scales, "scale");
  finite(s.rotations, "rotation");
  finite(s.f_rest, "SH coefficient");
}

bool ends_with_gltf(const std::string& path) {
  if (path.size() < 5) return false;
  std::string tail = path.substr(path.size() - 5);
  for (char& c : tail) c = char(std::tolower(static_cast<unsigned char>(c)));
  return tail == ".gltf";
}

std::string basename_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// "scene.gltf" -> "scene.bin"; the name written into the .gltf, percent-encoding what a
// URI may not hold as it is.
std::string bin_name(const std::string& gltf_path) { return gltf_path.substr(0, gltf_path.size() - 5) + ".bin"; }

std::string uri_of(const std::string& name) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : name) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out.push_back(char(c));
    } else {
      out.push_back('%'), out.push_back(hex[c >> 4]), out.push_back(hex[c & 15]);
    }
  }
  return out;
}

// A .gltf and its .bin: the JSON is written under its temporary name before either is renamed
// into place, so a failure while writing (a full disk) leaves the old pair whole; the .bin goes
// in first, so a .gltf never names a .bin that is not complete.
void commit_pair(AtomicFile& bin, const std::string& gltf_path, const std::string& text) {
  AtomicFile json_file(gltf_path);
  json_file.write(text.data(), text.size());
  bin.commit();
  json_file.commit();
}

}  // namespace

void write_gltf(const GaussianScene& scene, const std::string& path, const GltfWriteOptions& options) {
  check_writable(scene, path);
  if (options.spz) {
    const std::vector<uint8_t> blob = encode_spz_bytes(scene, path, 2);
    if (!ends_with_gltf(path)) {
      GlbWriter glb(path, spz_document(scene, "", blob.size()), padded4(blob.size()));
      glb.write_piece(blob.data(), blob.size());
      glb.commit();
      return;
    }
    const std::string bin_path = bin_name(path);
    AtomicFile bin(bin_path);
    bin.write(blob.data(), blob.size());
    const std::string text = spz_document(scene, uri_of(basename_of(bin_path)), blob.size());
    commit_pair(bin, path, text);
    return;
  }
  const std::vector<Segment> segments = segments_for(scene, options.short_rotation);
  size_t bin_bytes = 0;
  for (const Segment& s : segments) bin_bytes += padded4(s.bytes);
  std::vector<uint8_t> buffer;
  if (!ends_with_gltf(path)) {
    const std::string text = document(scene, segments, "", bin_bytes);
    GlbWriter glb(path, text, bin_bytes);
    for (size_t i = 0; i < segments.size(); ++i) {
      encode_segment(scene, i, segments[i], buffer);
      glb.write_piece(buffer.data(), buffer.size());
    }
    glb.commit();
    return;
  }
  // .gltf: the buffer, then the JSON, each under a temporary name until both are written.
  const std::string bin_path = bin_name(path);
  AtomicFile bin(bin_path);
  const char zeros[4] = {0, 0, 0, 0};
  for (size_t i = 0; i < segments.size(); ++i) {
    encode_segment(scene, i, segments[i], buffer);
    bin.write(buffer.data(), buffer.size());
    bin.write(zeros, padded4(buffer.size()) - buffer.size());
  }
  commit_pair(bin, path, document(scene, segments, uri_of(basename_of(bin_path)), bin_bytes));
}

}  // namespace arapgs
