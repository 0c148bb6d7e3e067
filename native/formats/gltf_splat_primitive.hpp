// One KHR_gaussian_splatting primitive read into the engine's attributes, still in glTF's
// axes and before its node's transform: POSITION as the means, ROTATION (x, y, z, w) as
// the quaternion (w, x, y, z) as stored, SCALE's linear values as their logs, OPACITY's
// linear value as its logit, SH_DEGREE_0 as f_dc and the higher degrees (m = -l..l, RGB
// each) channel-major into f_rest. The extension's SH basis and signs are the graphdeco
// rasterizer's (real SH with the Condon-Shortley phase, the same constants), so the
// coefficients are taken as they are.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "core/gaussian_scene.hpp"
#include "formats/gltf_buffers.hpp"

namespace arapgs::gltf {

// What a primitive holds, checked, before anything is allocated.
struct SplatPrimitive {
  const nlohmann::json* primitive = nullptr;
  std::string where;  // "meshes[0].primitives[1]"
  int64_t count = 0;
  int sh_degree = 0;
  std::string color_space;
  std::string kernel;
};

// Whether a primitive carries the extension.
bool is_splat_primitive(const nlohmann::json& primitive);

// What every splat primitive states, compressed or not: its mode checked (POINTS) and the
// extension's kernel and colorSpace read; count and degree are left to the caller. Throws
// InputError naming `path`.
SplatPrimitive splat_primitive_header(const nlohmann::json& primitive, const std::string& where,
                                      const std::string& path);

// Checks the primitive's mode, extension properties and attributes (every accessor located,
// every count equal, each SH degree complete). Throws InputError naming `path`.
SplatPrimitive inspect_splat_primitive(const nlohmann::json& doc, const GltfBuffers& buffers,
                                       const nlohmann::json& primitive, const std::string& where,
                                       const std::string& path);

// Reads the checked primitive into `scene` (allocated for its count and degree) from
// Gaussian `first` on. Scales below zero and opacities outside [0, 1] are refused; an
// opacity of exactly 0 or 1 becomes the logit of 2^-24 or 1 - 2^-24 (a scene holds no
// infinities).
void read_splat_primitive(const nlohmann::json& doc, const GltfBuffers& buffers, const SplatPrimitive& p,
                          GaussianScene& scene, int64_t first, const std::string& path);

}  // namespace arapgs::gltf
