#include "formats/scene_file.hpp"

#include <algorithm>

#include "core/errors.hpp"
#include "formats/format_io.hpp"
#include "io/nonfinite_rows.hpp"
#include "io/decode_budget.hpp"
#include "io/ply_io.hpp"

namespace arapgs {

int max_sh_degree(SceneFormat format) {
  switch (format) {
    case SceneFormat::Splat: return 0;
    default: return 3;
  }
}

namespace {

const char* budget_name(SceneFormat format) {
  switch (format) {
    case SceneFormat::Ply: return "PLY";
    case SceneFormat::CompressedPly: return "compressed PLY";
    case SceneFormat::Splat: return ".splat";
    case SceneFormat::Spz: return "SPZ";
    case SceneFormat::Sog: return "SOG";
    case SceneFormat::Gltf: return "glTF";
  }
  return "splat";
}

// The compressed formats decode to a multiple of their size; the others store a fixed
// number of bytes per Gaussian (io/decode_budget.hpp).
double decode_ratio(SceneFormat format) {
  // glTF: its float attributes are backed by the file's bytes, but one mesh may be placed
  // by many nodes, each placement read as its own Gaussians.
  return format == SceneFormat::Spz || format == SceneFormat::Sog || format == SceneFormat::Gltf
             ? kCompressedDecodeRatio
             : 0;
}

GaussianScene read_as(SceneFormat format, const std::string& path, const SceneReadOptions& options,
                      SceneReadInfo& info) {
  info = SceneReadInfo{};
  info.format = format;
  if (format == SceneFormat::Ply) {
    PlyReadInfo ply;
    GaussianScene scene = read_ply(path, PlyReadOptions{options.drop_nonfinite, options.max_gaussians}, &ply);
    info.detail = ply.format;
    info.dropped_nonfinite = ply.dropped_nonfinite;
    return scene;
  }
  DecodeBudget budget(path, budget_name(format), decode_ratio(format), options.max_gaussians);
  GaussianScene scene;
  try {
    switch (format) {
      case SceneFormat::Ply: break;
      case SceneFormat::CompressedPly: scene = read_compressed_ply(path, info, budget); break;
      case SceneFormat::Splat: scene = read_splat(path, info, budget); break;
      case SceneFormat::Spz: scene = read_spz(path, info, budget); break;
      case SceneFormat::Sog: scene = read_sog(path, options.lod_level, info, budget); break;
      case SceneFormat::Gltf: scene = read_gltf(path, info, budget); break;
    }
  } catch (const std::bad_alloc&) {
    budget.out_of_memory();
  }
  info.dropped_nonfinite = handle_nonfinite_rows(scene, options.drop_nonfinite, path);
  return scene;
}

}  // namespace

GaussianScene read_scene(const std::string& path, const SceneReadOptions& options, SceneReadInfo* info_out) {
  if (options.max_gaussians < -1)
    throw InputError("max_gaussians: expected a count >= 0 (or -1 for the memory rule), got " +
                     std::to_string(options.max_gaussians));
  const SceneFormat format = detect_scene_format(path);
  SceneReadInfo info;
  GaussianScene scene;
  try {
    scene = read_as(format, path, options, info);
  } catch (const InputError&) {
    // .splat has no magic: a record whose first bytes happen to spell another format's
    // magic (gzip's 1f 8b is about 1 in 65,536 files) is still a .splat file when the
    // name and the size say so and that format cannot read it.
    if (format == SceneFormat::Splat || !looks_like_splat_file(path)) throw;
    scene = read_as(SceneFormat::Splat, path, options, info);
  }
  if (info_out) *info_out = info;
  return scene;
}

void write_scene(const GaussianScene& scene, const std::string& path, const SceneWriteOptions& options) {
  scene.check_consistent("write_scene");
  if (options.sh_degree < -1 || options.sh_degree > 3)
    throw InputError("sh_degree: expected -1 (keep) or 0 to 3, got " + std::to_string(options.sh_degree));
  int degree = options.sh_degree < 0 ? scene.sh_degree : std::min(options.sh_degree, scene.sh_degree);
  degree = std::min(degree, max_sh_degree(options.format));
  const bool cut = degree != scene.sh_degree;
  const GaussianScene cut_scene = cut ? with_sh_degree(scene, degree) : GaussianScene{};
  const GaussianScene& s = cut ? cut_scene : scene;
  switch (options.format) {
    case SceneFormat::Ply:
      write_ply(s, path, PlyWriteOptions{options.ascii, options.keep_source_layout});
      break;
    case SceneFormat::CompressedPly: write_compressed_ply(s, path); break;
    case SceneFormat::Splat: write_splat(s, path); break;
    case SceneFormat::Spz:
      if (options.spz_version != 3 && options.spz_version != 4)
        throw InputError("spz_version: expected 3 or 4, got " + std::to_string(options.spz_version));
      write_spz(s, path, options.spz_version);
      break;
    case SceneFormat::Sog: write_sog(s, path); break;
    case SceneFormat::Gltf: write_gltf(s, path, GltfWriteOptions{options.gltf_short_rotation, options.gltf_spz}); break;
  }
}

}  // namespace arapgs
