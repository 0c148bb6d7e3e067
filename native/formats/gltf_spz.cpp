#include "formats/gltf_spz.hpp"

#include "formats/format_io.hpp"
#include "formats/gltf_json.hpp"
#include "formats/gltf_splat_names.hpp"

namespace arapgs::gltf {
namespace {

const json& splat_extension(const json& primitive) { return primitive.at("extensions").at(kSplatExtension); }

// The bytes of bufferViews[index], checked against its buffer.
BufferBytes view_bytes(const json& doc, const GltfBuffers& buffers, int64_t index, const std::string& path,
                       const std::string& referrer) {
  const std::string where = at("bufferViews", index);
  const json& view = indexed(doc, "bufferViews", index, path, referrer);
  const int64_t buffer_index = integer(member(view, "buffer", path, where), path, where + ".buffer", 0, int64_t(1) << 40);
  if (size_t(buffer_index) >= buffers.count())
    fail(path, "'" + where + ".buffer' refers to buffers[" + std::to_string(buffer_index) + "], but the file has " +
                   std::to_string(buffers.count()));
  const BufferBytes& buffer = buffers[size_t(buffer_index)];
  const int64_t offset = integer_member(view, "byteOffset", path, where, 0, int64_t(1) << 50, 0);
  const int64_t length = integer(member(view, "byteLength", path, where), path, where + ".byteLength", 1, int64_t(1) << 50);
  if (uint64_t(offset) + uint64_t(length) > buffer.size)
    fail(path, where + " spans bytes " + std::to_string(offset) + ".." + std::to_string(offset + length) +
                   " of buffers[" + std::to_string(buffer_index) + "], which holds " + std::to_string(buffer.size));
  return BufferBytes{buffer.data + size_t(offset), size_t(length)};
}

}  // namespace

bool is_spz_primitive(const json& primitive) {
  if (!is_splat_primitive(primitive)) return false;
  const json& ext = splat_extension(primitive);
  if (!ext.is_object()) return false;
  auto nested = ext.find("extensions");
  return nested != ext.end() && nested->is_object() && nested->contains(kSpzExtension);
}

SplatPrimitive decode_spz_primitive(const json& doc, const GltfBuffers& buffers, const json& primitive,
                                    const std::string& where, const std::string& path, DecodeBudget& budget,
                                    std::shared_ptr<GaussianScene>& decoded) {
  SplatPrimitive p = splat_primitive_header(primitive, where, path);
  const std::string ext_where = where + ".extensions." + kSplatExtension;
  const json& ext = splat_extension(primitive);
  const std::string spz_where = ext_where + ".extensions." + kSpzExtension;
  const json& spz = ext.at("extensions").at(kSpzExtension);
  const int64_t view = integer(member(spz, "bufferView", path, spz_where), path, spz_where + ".bufferView", 0,
                               int64_t(1) << 40);
  const BufferBytes blob = view_bytes(doc, buffers, view, path, spz_where + ".bufferView");
  SceneReadInfo spz_info;
  DecodeBudget blob_budget(path, "SPZ", kCompressedDecodeRatio, budget.max_gaussians());
  try {
    decoded = std::make_shared<GaussianScene>(decode_spz_bytes(blob.data, blob.size, path, spz_info, blob_budget));
  } catch (const InputError& e) {
    const std::string text = e.what();
    const std::string own = text.compare(0, path.size() + 2, path + ": ") == 0 ? text.substr(path.size() + 2) : text;
    fail(path, where + "'s SPZ data (" + at("bufferViews", view) + "): " + own);
  }
  spz::change_axes(*decoded, gltf_axes_change());  // the engine's axes -> glTF's (the node applies there)
  p.count = decoded->count;
  p.sh_degree = decoded->sh_degree;
  // The accessors describe the decoded attributes: their counts must agree with the blob's.
  const json& attributes = member(primitive, "attributes", path, where);
  if (attributes.is_object() && attributes.contains(kPosition)) {
    const int64_t index = integer(attributes[kPosition], path, where + ".attributes.POSITION", 0, int64_t(1) << 40);
    const json& accessor = indexed(doc, "accessors", index, path, where + ".attributes.POSITION");
    const int64_t count = integer_member(accessor, "count", path, at("accessors", index), 0, int64_t(1) << 40, p.count);
    if (count != p.count)
      fail(path, where + ": POSITION's accessor has " + std::to_string(count) + " elements, but the SPZ data holds " +
                     std::to_string(p.count) + " splats");
  }
  return p;
}

}  // namespace arapgs::gltf
