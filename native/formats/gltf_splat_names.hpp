// The names KHR_gaussian_splatting gives a splat primitive's attributes and properties
// (KhronosGroup/glTF, extensions/2.0/Khronos/KHR_gaussian_splatting, Release Candidate),
// and the axes the engine maps glTF's onto (docs/conventions.md, "glTF"):
//   glTF is right-handed, +Y up, +Z the asset's front, -X its right: LUF in SPZ's naming;
//   the engine keeps the 3DGS PLY's RDF. The two differ by the 180-degree turn about z,
//   (x, y, z) -> (-x, -y, z), its own inverse, which is what splat-transform applies
//   (its Transform.PLY, Euler (0, 0, 180)) when it writes GLB.
#pragma once

#include <string>

#include "formats/spz_axes.hpp"

namespace arapgs::gltf {

inline constexpr const char* kSplatExtension = "KHR_gaussian_splatting";
inline constexpr const char* kSpzExtension = "KHR_gaussian_splatting_compression_spz_2";
inline constexpr const char* kPosition = "POSITION";
inline constexpr const char* kRotation = "KHR_gaussian_splatting:ROTATION";
inline constexpr const char* kScale = "KHR_gaussian_splatting:SCALE";
inline constexpr const char* kOpacity = "KHR_gaussian_splatting:OPACITY";
inline constexpr int kPoints = 0;  // primitive.mode

// "KHR_gaussian_splatting:SH_DEGREE_l_COEF_n".
inline std::string sh_attribute(int degree, int coefficient) {
  return "KHR_gaussian_splatting:SH_DEGREE_" + std::to_string(degree) + "_COEF_" + std::to_string(coefficient);
}

// The engine's RDF <-> glTF's LUF: the flip diag(-1, -1, 1) (spz_axes.hpp applies it to
// positions, quaternions and SH: every component only changes sign, so it is exact).
inline spz::AxisChange gltf_axes_change() {
  spz::AxisChange c;
  c.flip[0] = -1, c.flip[1] = -1, c.flip[2] = 1;
  return c;
}

}  // namespace arapgs::gltf
