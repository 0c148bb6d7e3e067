// Reading and writing a Gaussian scene in any of the supported formats
// (scene_format.hpp). Every reader returns the scene in the engine's convention
// (docs/conventions.md): the standard 3DGS PLY's attributes before activation, in
// the PLY's axes (x right, y down, z forward for captures), SH channel-major.
// Formats with other axes (SPZ stores x right, y up, z back) are converted on read
// and back on write, so a PLY converted to SPZ and back lands where it started.
// Every writer goes through a temporary name renamed into place (AtomicFile, or a
// temporary folder for a SOG folder): a failure leaves no file and no old file lost.
#pragma once

#include <cstdint>
#include <string>

#include "core/gaussian_scene.hpp"
#include "formats/scene_format.hpp"

namespace arapgs {

struct SceneReadOptions {
  bool drop_nonfinite = false;  // drop Gaussians with NaN/Inf instead of failing
  int lod_level = -1;           // SOG level-of-detail sets: the level to read; -1 = the finest
  // The memory rule (io/decode_budget.hpp): -1 applies it; N >= 0 accepts at most N
  // Gaussians whatever the file's size.
  int64_t max_gaussians = -1;
};

struct SceneReadInfo {
  SceneFormat format = SceneFormat::Ply;
  std::string detail;             // e.g. "binary_little_endian", "spz v4", "sog v2 (zip)"
  int64_t dropped_nonfinite = 0;  // Gaussians removed because of NaN/Inf
  int lod_levels = 0;             // SOG level-of-detail sets: how many the file has (0: not a LOD set)
};

GaussianScene read_scene(const std::string& path, const SceneReadOptions& options = {},
                         SceneReadInfo* info = nullptr);

struct SceneWriteOptions {
  SceneFormat format = SceneFormat::Ply;
  int sh_degree = -1;             // write at most this SH degree; -1 = the scene's own
  // PLY only
  bool ascii = false;
  bool keep_source_layout = true;
  // SPZ only: 3 (one gzip stream) or 4 (NGSP header, zstd streams)
  int spz_version = 4;
  // glTF only: quaternions as normalized signed shorts (docs/conventions.md has the bound)
  bool gltf_short_rotation = false;
  // glTF only: the primitive SPZ-compressed (KHR_gaussian_splatting_compression_spz_2, draft)
  bool gltf_spz = false;
};

void write_scene(const GaussianScene& scene, const std::string& path, const SceneWriteOptions& options);

}  // namespace arapgs
