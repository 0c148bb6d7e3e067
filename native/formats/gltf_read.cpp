// Reading glTF 2.0 splats (KHR_gaussian_splatting): a .glb, or a .gltf whose buffers are
// files beside it or base64 data URIs. Every splat primitive of every mesh the scene's
// nodes place is read, moved by its node's global matrix (positions, quaternions, scales
// and SH, deform/scene_transform), and the primitives are joined into one scene (a
// primitive of lower SH degree gets zeros in the bands it lacks); glTF's axes are then
// turned into the engine's (gltf_splat_names.hpp). Counts are admitted to the memory rule
// before anything is allocated: a mesh placed by many nodes is read once per node.
#include <Eigen/Core>
#include <algorithm>
#include <cstring>
#include <memory>
#include <set>

#include "core/json_document.hpp"
#include "core/quoted.hpp"
#include "deform/scene_transform.hpp"
#include "formats/format_io.hpp"
#include "formats/glb_container.hpp"
#include "formats/gltf_buffers.hpp"
#include "formats/gltf_json.hpp"
#include "formats/gltf_nodes.hpp"
#include "formats/gltf_splat_names.hpp"
#include "formats/gltf_splat_primitive.hpp"
#include "formats/gltf_spz.hpp"
#include "io/mapped_file.hpp"

namespace arapgs {
namespace {

using namespace gltf;

// The extensions this reader understands; a file that requires another is refused.
const std::set<std::string> kKnownExtensions = {kSplatExtension, kSpzExtension};

void check_asset(const json& doc, const std::string& path) {
  if (!doc.is_object()) fail(path, "the glTF JSON is not an object");
  const json& asset = member(doc, "asset", path, "");
  const std::string& version = string_value(member(asset, "version", path, "asset"), path, "asset.version");
  if (version.compare(0, 2, "2.") != 0) fail(path, "glTF version " + quote_bytes(version) + " (this reader takes 2.x)");
  if (const json* required = find_member(doc, "extensionsRequired", path, "(top level)")) {
    if (!required->is_array()) fail(path, "'extensionsRequired' must be an array");
    for (const json& e : *required) {
      const std::string& name = string_value(e, path, "extensionsRequired");
      if (!kKnownExtensions.count(name))
        fail(path, "requires the extension " + quote_bytes(name) + ", which this reader does not know");
    }
  }
}

struct Placed {
  SplatPrimitive primitive;
  const MeshInstance* instance;
  std::shared_ptr<GaussianScene> decoded;  // an SPZ-compressed primitive, decoded (glTF's axes)
};

std::string placement(const Placed& p) {
  return p.instance->node >= 0 ? "nodes[" + std::to_string(p.instance->node) + "]" : "(no node)";
}

bool is_identity(const Eigen::Matrix4d& m) { return m == Eigen::Matrix4d::Identity(); }

// Copies every row of `part` (the same SH degree) into `scene` from row `first` on.
void append_rows(GaussianScene& scene, const GaussianScene& part, int64_t first) {
  const size_t f = size_t(first), n = size_t(part.count), r = size_t(3 * scene.sh_rest_per_channel());
  std::memcpy(scene.means.data() + 3 * f, part.means.data(), n * 3 * sizeof(float));
  std::memcpy(scene.f_dc.data() + 3 * f, part.f_dc.data(), n * 3 * sizeof(float));
  std::memcpy(scene.opacity.data() + f, part.opacity.data(), n * sizeof(float));
  std::memcpy(scene.log_scales.data() + 3 * f, part.log_scales.data(), n * 3 * sizeof(float));
  std::memcpy(scene.rotations.data() + 4 * f, part.rotations.data(), n * 4 * sizeof(float));
  if (r) std::memcpy(scene.f_rest.data() + r * f, part.f_rest.data(), n * r * sizeof(float));
}

}  // namespace

GaussianScene read_gltf(const std::string& path, SceneReadInfo& info, DecodeBudget& budget) {
  MappedFile file(path);
  const auto* bytes = reinterpret_cast<const uint8_t*>(file.data());
  const bool glb = file.size() >= 4 && std::memcmp(bytes, "glTF", 4) == 0;
  GlbChunks chunks;
  if (glb) {
    chunks = parse_glb(bytes, file.size(), path);
  } else {
    chunks.json = file.data();
    chunks.json_size = file.size();
  }
  const json doc = parse_json_document(chunks.json, chunks.json_size, path);
  check_asset(doc, path);
  const GltfBuffers buffers(doc, path, chunks.bin, chunks.bin_size);
  const std::vector<MeshInstance> instances = mesh_instances(doc, path);

  std::vector<Placed> placed;
  int64_t total = 0;
  int degree = 0, other_primitives = 0;
  std::set<std::string> color_spaces;
  for (const MeshInstance& instance : instances) {
    const std::string mesh_where = at("meshes", instance.mesh);
    const json& mesh = indexed(doc, "meshes", instance.mesh, path, mesh_where);
    const json& primitives = member(mesh, "primitives", path, mesh_where);
    if (!primitives.is_array()) fail(path, "'" + mesh_where + ".primitives' must be an array");
    for (size_t k = 0; k < primitives.size(); ++k) {
      const std::string where = mesh_where + "." + at("primitives", int64_t(k));
      if (!is_splat_primitive(primitives[k])) {
        ++other_primitives;
        continue;
      }
      Placed p;
      p.instance = &instance;
      if (is_spz_primitive(primitives[k])) {
        // A mesh placed twice is decoded once per placement; the memory rule counts both.
        p.primitive = decode_spz_primitive(doc, buffers, primitives[k], where, path, budget, p.decoded);
      } else {
        p.primitive = inspect_splat_primitive(doc, buffers, primitives[k], where, path);
      }
      if (total > (int64_t(1) << 40) - p.primitive.count) fail(path, "more than 2^40 splats in all");
      total += p.primitive.count;
      degree = std::max(degree, p.primitive.sh_degree);
      color_spaces.insert(p.primitive.color_space);
      placed.push_back(std::move(p));
    }
  }
  if (placed.empty())
    fail(path, "no KHR_gaussian_splatting primitive in the scene (" + std::to_string(other_primitives) +
                   " other primitives); not a glTF splat file");
  if (color_spaces.size() > 1)
    fail(path, "its splat primitives name different colorSpace values, which one scene cannot hold");
  budget.admit(total, degree, file.size() + buffers.extra_bytes());

  GaussianScene scene;
  scene.allocate(total, degree, false);
  int64_t first = 0;
  for (const Placed& p : placed) {
    GaussianScene part;
    const bool moved = !is_identity(p.instance->world);
    const bool alone = placed.size() == 1;
    GaussianScene& target = alone ? scene : part;
    if (p.decoded) {
      target = p.decoded->sh_degree == degree ? std::move(*p.decoded) : with_sh_degree(*p.decoded, degree);
    } else {
      if (!alone) part.allocate(p.primitive.count, degree, false);
      read_splat_primitive(doc, buffers, p.primitive, target, alone ? first : 0, path);
    }
    if (moved) {
      try {
        transform_scene(target, p.instance->world);
      } catch (const InputError& e) {
        fail(path, placement(p) + " (placing " + p.primitive.where + "): " + e.what());
      }
    }
    if (!alone) append_rows(scene, part, first);
    first += p.primitive.count;
  }
  spz::change_axes(scene, gltf_axes_change());
  const bool compressed = std::any_of(placed.begin(), placed.end(), [](const Placed& p) { return bool(p.decoded); });
  info.detail = std::string(glb ? "glb" : "gltf") + ", " + std::to_string(placed.size()) + " splat primitive" +
                (placed.size() == 1 ? "" : "s") + ", colorSpace " + *color_spaces.begin() +
                (*color_spaces.begin() == "srgb_rec709_display"
                     ? ""
                     : " (the coefficients are kept as stored; the engine's renderer shows them as sRGB)") +
                (compressed ? std::string(", ") + kSpzExtension : "");
  return scene;
}

}  // namespace arapgs
