#include "formats/gltf_splat_primitive.hpp"

#include <atomic>
#include <cmath>

#include "core/quoted.hpp"
#include "formats/gltf_accessor.hpp"
#include "formats/gltf_json.hpp"
#include "formats/gltf_splat_names.hpp"

namespace arapgs::gltf {
namespace {

constexpr double kOpacityEdge = 1.0 / 16777216.0;  // 2^-24

const std::initializer_list<Encoding> kPositionEncodings = {{kFloat, false}};
const std::initializer_list<Encoding> kRotationEncodings = {{kFloat, false}, {kByte, true}, {kShort, true}};
const std::initializer_list<Encoding> kScaleEncodings = {
    {kFloat, false}, {kUnsignedByte, false}, {kUnsignedByte, true}, {kUnsignedShort, false}, {kUnsignedShort, true}};
const std::initializer_list<Encoding> kOpacityEncodings = {{kFloat, false}, {kUnsignedByte, true}, {kUnsignedShort, true}};
const std::initializer_list<Encoding> kShEncodings = {{kFloat, false}};

const json& attributes_of(const json& primitive, const std::string& path, const std::string& where) {
  const json& a = member(primitive, "attributes", path, where);
  if (!a.is_object()) fail(path, "'" + where + ".attributes' must be a JSON object");
  return a;
}

int64_t attribute_index(const json& attributes, const std::string& name, const std::string& path,
                        const std::string& where, bool required) {
  auto it = attributes.find(name);
  if (it == attributes.end()) {
    if (required) fail(path, where + " has no " + name + " attribute (the extension requires it)");
    return -1;
  }
  return integer(*it, path, where + ".attributes." + name, 0, int64_t(1) << 40);
}

AccessorView locate(const json& doc, const GltfBuffers& buffers, const SplatPrimitive& p, const std::string& name,
                    int components, std::initializer_list<Encoding> allowed, const std::string& path) {
  const json& attributes = attributes_of(*p.primitive, path, p.where);
  const int64_t index = attribute_index(attributes, name, path, p.where, true);
  AccessorView v = locate_accessor(doc, buffers, index, name, components, allowed, path);
  if (v.count != p.count)
    fail(path, p.where + ": " + name + " has " + std::to_string(v.count) + " elements, but POSITION has " +
                   std::to_string(p.count));
  return v;
}

}  // namespace

bool is_splat_primitive(const json& primitive) {
  if (!primitive.is_object()) return false;
  auto ext = primitive.find("extensions");
  return ext != primitive.end() && ext->is_object() && ext->contains(kSplatExtension);
}

SplatPrimitive splat_primitive_header(const json& primitive, const std::string& where, const std::string& path) {
  SplatPrimitive p;
  p.primitive = &primitive;
  p.where = where;
  const int64_t mode = integer_member(primitive, "mode", path, where, 0, 6, 4);
  if (mode != kPoints)
    fail(path, where + " has mode " + std::to_string(mode) + "; a Gaussian splat primitive must be POINTS (0)");
  const json& ext = member(member(primitive, "extensions", path, where), kSplatExtension, path, where + ".extensions");
  const std::string ext_where = where + ".extensions." + kSplatExtension;
  p.kernel = string_value(member(ext, "kernel", path, ext_where), path, ext_where + ".kernel");
  p.color_space = string_value(member(ext, "colorSpace", path, ext_where), path, ext_where + ".colorSpace");
  return p;
}

SplatPrimitive inspect_splat_primitive(const json& doc, const GltfBuffers& buffers, const json& primitive,
                                       const std::string& where, const std::string& path) {
  SplatPrimitive p = splat_primitive_header(primitive, where, path);
  const json& attributes = attributes_of(primitive, path, where);
  const int64_t position = attribute_index(attributes, kPosition, path, where, true);
  p.count = locate_accessor(doc, buffers, position, kPosition, 3, kPositionEncodings, path).count;
  locate(doc, buffers, p, kRotation, 4, kRotationEncodings, path);
  locate(doc, buffers, p, kScale, 3, kScaleEncodings, path);
  locate(doc, buffers, p, kOpacity, 1, kOpacityEncodings, path);
  locate(doc, buffers, p, sh_attribute(0, 0), 3, kShEncodings, path);
  // Degrees 1..3, each complete, none above a missing one.
  p.sh_degree = 0;
  for (int l = 1; l <= 3; ++l) {
    int present = 0;
    for (int n = 0; n < 2 * l + 1; ++n) present += attributes.contains(sh_attribute(l, n));
    if (present == 0) break;
    if (present != 2 * l + 1)
      fail(path, where + " defines " + std::to_string(present) + " of the " + std::to_string(2 * l + 1) +
                     " coefficients of SH degree " + std::to_string(l) + " (each degree must be complete)");
    for (int n = 0; n < 2 * l + 1; ++n) locate(doc, buffers, p, sh_attribute(l, n), 3, kShEncodings, path);
    p.sh_degree = l;
  }
  for (int l = p.sh_degree + 2; l <= 3; ++l)
    for (int n = 0; n < 2 * l + 1; ++n)
      if (attributes.contains(sh_attribute(l, n)))
        fail(path, where + " defines SH degree " + std::to_string(l) + " without degree " +
                       std::to_string(p.sh_degree + 1) + " (lower degrees must be defined)");
  return p;
}

void read_splat_primitive(const json& doc, const GltfBuffers& buffers, const SplatPrimitive& p, GaussianScene& scene,
                          int64_t first, const std::string& path) {
  const size_t f = size_t(first);
  const int m = scene.sh_rest_per_channel();
  {
    const size_t slots[3] = {0, 1, 2};
    const json& attributes = attributes_of(*p.primitive, path, p.where);
    const AccessorView pos = locate_accessor(doc, buffers, attribute_index(attributes, kPosition, path, p.where, true),
                                             kPosition, 3, kPositionEncodings, path);
    read_accessor(pos, scene.means.data() + 3 * f, 3, slots);
    read_accessor(locate(doc, buffers, p, kScale, 3, kScaleEncodings, path), scene.log_scales.data() + 3 * f, 3, slots);
    read_accessor(locate(doc, buffers, p, sh_attribute(0, 0), 3, kShEncodings, path), scene.f_dc.data() + 3 * f, 3,
                  slots);
    const size_t wxyz[4] = {1, 2, 3, 0};  // glTF's x, y, z, w into the engine's w, x, y, z
    read_accessor(locate(doc, buffers, p, kRotation, 4, kRotationEncodings, path), scene.rotations.data() + 4 * f, 4,
                  wxyz);
    read_accessor(locate(doc, buffers, p, kOpacity, 1, kOpacityEncodings, path), scene.opacity.data() + f, 1, slots);
    int k = 0;
    for (int l = 1; l <= p.sh_degree; ++l)
      for (int n = 0; n < 2 * l + 1; ++n, ++k) {
        const size_t rgb[3] = {size_t(0 * m + k), size_t(1 * m + k), size_t(2 * m + k)};
        read_accessor(locate(doc, buffers, p, sh_attribute(l, n), 3, kShEncodings, path),
                      scene.f_rest.data() + f * 3 * m, size_t(3 * m), rgb);
      }
    // A scene of lower degree than the whole (several primitives): its higher bands are 0.
    for (int64_t i = 0; i < p.count && k < m; ++i)
      for (int c = 0; c < 3; ++c)
        for (int j = k; j < m; ++j) scene.f_rest[(f + size_t(i)) * 3 * m + size_t(c * m + j)] = 0.0f;
  }
  std::atomic<int64_t> negative_scale{-1}, bad_opacity{-1};
  float* ls = scene.log_scales.data() + 3 * f;
  float* op = scene.opacity.data() + f;
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < p.count; ++i) {
    for (int a = 0; a < 3; ++a) {
      const double s = ls[3 * i + a];
      if (s < 0) negative_scale.store(i);
      ls[3 * i + a] = float(std::log(s));  // 0 gives -inf, which the non-finite rule then names
    }
    double o = op[i];
    if (o < 0 || o > 1) bad_opacity.store(i);
    if (!std::isnan(o)) o = std::fmin(1.0 - kOpacityEdge, std::fmax(kOpacityEdge, o));  // NaN stays NaN
    op[i] = float(std::log(o / (1.0 - o)));
  }
  if (negative_scale.load() >= 0)
    fail(path, p.where + ": splat " + std::to_string(negative_scale.load()) +
                   " has a negative SCALE (the extension requires scales >= 0)");
  if (bad_opacity.load() >= 0)
    fail(path, p.where + ": splat " + std::to_string(bad_opacity.load()) +
                   " has an OPACITY outside [0, 1] (the extension calls such values invalid)");
}

}  // namespace arapgs::gltf
