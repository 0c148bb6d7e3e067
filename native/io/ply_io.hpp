// Reading and writing Gaussian scenes as standard 3DGS PLY files.
//
// Reading parses properties by name (any order, float or double; unknown
// properties kept as extras), supports binary little/big-endian and ASCII, and
// validates sizes against the file before allocating anything. Writing
// reproduces the source layout when the scene has one (so an unchanged scene
// read from a standard binary file is written back byte for byte), otherwise
// the standard layout; it goes through a temporary file and a rename.
#pragma once

#include <cstdint>
#include <string>

#include "core/gaussian_scene.hpp"

namespace arapgs {

struct PlyReadOptions {
  bool drop_nonfinite = false;  // drop Gaussians with NaN/Inf instead of failing
  int64_t max_gaussians = -1;   // >= 0: refuse a file of more Gaussians (io/decode_budget.hpp)
};

struct PlyReadInfo {
  std::string format;             // "binary_little_endian", "binary_big_endian", "ascii"
  int64_t dropped_nonfinite = 0;  // Gaussians removed because of NaN/Inf
};

GaussianScene read_ply(const std::string& path, const PlyReadOptions& options = {},
                       PlyReadInfo* info = nullptr);

struct PlyWriteOptions {
  bool ascii = false;             // write ASCII instead of binary little-endian
  bool keep_source_layout = true; // reuse the source file's property order, types and comments
};

void write_ply(const GaussianScene& scene, const std::string& path,
               const PlyWriteOptions& options = {});

}  // namespace arapgs
