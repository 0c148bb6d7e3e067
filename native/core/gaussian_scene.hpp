// The Gaussian scene container: every attribute of a 3DGS scene, as stored in
// the standard PLY (before activation), in per-attribute arrays.
//
// Frames and conventions (see docs/conventions.md):
//   means       N x 3   world position (the file's own axes)
//   normals     N x 3   only when has_normals (usually zeros)
//   f_dc        N x 3   SH band 0, RGB
//   f_rest      N x 3M  SH bands 1..deg, channel-major per Gaussian: [c*M + k],
//                       M = (deg+1)^2 - 1, the PLY order f_rest_0..f_rest_{3M-1}
//   opacity     N       logit of opacity
//   log_scales  N x 3   log of the standard deviations along the local axes
//   rotations   N x 4   quaternion w, x, y, z, as stored (possibly un-normalised)
//   extras              further per-Gaussian properties, kept verbatim
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/array.hpp"
#include "core/scalar_type.hpp"

namespace arapgs {

// A per-Gaussian property the engine does not interpret, kept byte for byte.
struct ExtraProperty {
  std::string name;
  ScalarType type = ScalarType::Float32;
  Array<uint8_t> data;  // count * scalar_size(type) bytes, little-endian
};

// How a scene was laid out in its source file, so that writing it back
// reproduces that file (property order, types, comments).
struct PlyLayout {
  struct Property {
    std::string name;
    ScalarType type;
  };
  std::vector<std::string> header_lines;     // "comment ..." / "obj_info ..." lines, in order
  std::vector<Property> vertex_properties;   // in file order
  bool valid = false;
};

struct GaussianScene {
  int64_t count = 0;
  int sh_degree = 0;
  bool has_normals = false;

  Array<float> means;
  Array<float> normals;
  Array<float> f_dc;
  Array<float> f_rest;
  Array<float> opacity;
  Array<float> log_scales;
  Array<float> rotations;
  std::vector<ExtraProperty> extras;

  PlyLayout layout;  // empty for scenes not read from a file

  // Number of SH coefficients per channel beyond band 0: 0, 3, 8 or 15.
  int sh_rest_per_channel() const { return (sh_degree + 1) * (sh_degree + 1) - 1; }

  // Allocates every array for `n` Gaussians (contents uninitialised).
  void allocate(int64_t n, int degree, bool normals_present);

  // Bytes held by the per-Gaussian arrays.
  size_t memory_bytes() const;

  // Keeps the Gaussians whose flag is true, in order (for dropping bad rows).
  void keep_rows(const std::vector<uint8_t>& keep);

  // Throws InputError naming `what` if arrays and count disagree.
  void check_consistent(const std::string& what) const;
};

// A copy of `scene` holding SH bands 0..`degree`: bands above it dropped, bands it lacks added as
// zeros. Normals and extras are kept; the layout is not (the source file's f_rest properties no
// longer match).
GaussianScene with_sh_degree(const GaussianScene& scene, int degree);

}  // namespace arapgs
