// The per-format readers and writers behind read_scene / write_scene
// (scene_file.hpp). Each reader returns a scene in the engine's convention, names
// `path` in every error and admits its count to the budget before allocating it; each writer takes a scene whose SH degree the
// format can hold (write_scene cuts it first) and writes through a temporary name.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/gaussian_scene.hpp"
#include "formats/scene_file.hpp"
#include "io/decode_budget.hpp"

namespace arapgs {

GaussianScene read_compressed_ply(const std::string& path, SceneReadInfo& info, DecodeBudget& budget);
void write_compressed_ply(const GaussianScene& scene, const std::string& path);

GaussianScene read_splat(const std::string& path, SceneReadInfo& info, DecodeBudget& budget);
void write_splat(const GaussianScene& scene, const std::string& path);

GaussianScene read_spz(const std::string& path, SceneReadInfo& info, DecodeBudget& budget);
// SPZ bytes in memory (a whole file's, or a glTF buffer view's), named `path` in errors.
GaussianScene decode_spz_bytes(const uint8_t* data, size_t size, const std::string& path, SceneReadInfo& info,
                               DecodeBudget& budget);
void write_spz(const GaussianScene& scene, const std::string& path, int version);
// The bytes of an SPZ file of `scene` (version 2, 3 or 4; v2 only inside glTF), `path` named in errors.
std::vector<uint8_t> encode_spz_bytes(const GaussianScene& scene, const std::string& path, int version);

GaussianScene read_sog(const std::string& path, int lod_level, SceneReadInfo& info, DecodeBudget& budget);
void write_sog(const GaussianScene& scene, const std::string& path);

// glTF 2.0 with KHR_gaussian_splatting: a .glb, or a .gltf with its .bin beside it
// (data URIs are read, not written). `short_rotation` stores quaternions as normalized
// signed shorts instead of floats.
// `spz` writes the primitive compressed with KHR_gaussian_splatting_compression_spz_2 (draft): one
// SPZ version 2 blob (the version the draft names) in a buffer view.
struct GltfWriteOptions {
  bool short_rotation = false;
  bool spz = false;
};
GaussianScene read_gltf(const std::string& path, SceneReadInfo& info, DecodeBudget& budget);
void write_gltf(const GaussianScene& scene, const std::string& path, const GltfWriteOptions& options);

// The highest SH degree each format holds (PLY 3, .splat 0, SPZ 3 in v3 and 4 in
// v4 where the scene could hold it, compressed PLY 3, SOG 3).
int max_sh_degree(SceneFormat format);

}  // namespace arapgs
