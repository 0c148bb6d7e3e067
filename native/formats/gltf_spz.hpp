// KHR_gaussian_splatting_compression_spz_2 (draft; KhronosGroup/glTF at 3d2ae78): a splat
// primitive whose data is one SPZ blob in a buffer view, named by the extension object nested
// in the primitive's KHR_gaussian_splatting object ({"bufferView": N}); the primitive's
// accessors describe the decoded attributes and have no buffer view. The blob is an ordinary
// SPZ file (the draft: pack and unpack with LUF, glTF's axes, as the SPZ library's options, so
// the blob keeps SPZ's own axes): it is decoded by the SPZ reader (formats/spz_read.cpp) into
// the engine's axes and turned into glTF's, where its node's transform applies.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "core/gaussian_scene.hpp"
#include "formats/gltf_buffers.hpp"
#include "formats/gltf_splat_primitive.hpp"
#include "io/decode_budget.hpp"

namespace arapgs::gltf {

// Whether the primitive's KHR_gaussian_splatting object holds the SPZ extension.
bool is_spz_primitive(const nlohmann::json& primitive);

// Decodes the primitive's SPZ blob (its count admitted to `budget` against the blob's bytes)
// into glTF's axes; the SplatPrimitive's count, degree, colour space and kernel come from it
// and the extension object. Throws InputError naming `path` and the primitive.
SplatPrimitive decode_spz_primitive(const nlohmann::json& doc, const GltfBuffers& buffers,
                                    const nlohmann::json& primitive, const std::string& where,
                                    const std::string& path, DecodeBudget& budget,
                                    std::shared_ptr<GaussianScene>& decoded);

}  // namespace arapgs::gltf
