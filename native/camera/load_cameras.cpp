#include "camera/load_cameras.hpp"

#include <filesystem>

#include "camera/colmap_cameras.hpp"
#include "camera/colmap_model.hpp"
#include "camera/gs_cameras_json.hpp"
#include "camera/json_file.hpp"
#include "camera/nerf_transforms.hpp"
#include "core/errors.hpp"

namespace arapgs {

namespace fs = std::filesystem;

namespace {

bool is_colmap_file_name(const fs::path& p) {
  const std::string n = p.filename().string();
  for (const char* stem : {"cameras", "images", "points3D"})
    for (const char* ext : {".txt", ".bin"})
      if (n == std::string(stem) + ext) return true;
  return false;
}

std::string detect_json(const std::string& path) {
  const Json root = read_json_file(path);
  if (root.is_object() && root.contains("frames")) return "nerf-transforms";
  if (root.is_array()) return "3dgs-cameras";
  throw InputError(path + ": not a camera file: expected a transforms.json object with 'frames' or a "
                   "3DGS cameras.json list");
}

std::string detect_folder(const fs::path& dir, std::string* resolved) {
  if (is_colmap_folder(dir.string())) return *resolved = dir.string(), "colmap";
  for (const char* sub : {"sparse/0", "sparse"})
    if (is_colmap_folder((dir / sub).string())) return *resolved = (dir / sub).string(), "colmap";
  for (const char* name : {"transforms.json", "transforms_train.json", "cameras.json"})
    if (fs::is_regular_file(dir / name)) return *resolved = (dir / name).string(), detect_json(*resolved);
  throw InputError(dir.string() + ": no cameras found: expected a COLMAP model (cameras/images .txt or .bin, "
                   "here or in sparse/0), transforms.json or cameras.json");
}

std::string default_images_dir(const CameraSet& set, const std::string& resolved) {
  const fs::path p(resolved);
  if (set.format.rfind("colmap", 0) == 0) {
    for (const fs::path& candidate : {p / ".." / ".." / "images", p / ".." / "images"})
      if (fs::is_directory(candidate)) return candidate.lexically_normal().string();
    return (p / ".." / ".." / "images").lexically_normal().string();
  }
  return p.parent_path().string();
}

void find_images(CameraSet& set, const std::string& folder) {
  for (size_t i = 0; i < set.cameras.size(); ++i)
    if (set.image_paths[i].empty()) set.image_paths[i] = find_image_file(folder, set.cameras[i].name);
}

void require_images(const CameraSet& set, const std::string& folder, const ImageSizeReader& image_size) {
  std::string missing;
  size_t count = 0;
  for (size_t i = 0; i < set.cameras.size(); ++i)
    if (set.image_paths[i].empty() && count++ < 5) missing += (missing.empty() ? "" : ", ") + set.cameras[i].name;
  if (count)
    throw InputError(set.source + ": " + std::to_string(count) + " of " + std::to_string(set.cameras.size()) +
                     " images not found in " + folder + " (" + missing + (count > 5 ? ", ..." : "") + ")");
  if (!image_size) return;
  for (size_t i = 0; i < set.cameras.size(); ++i) {
    const auto [w, h] = image_size(set.image_paths[i]);
    const Camera& c = set.cameras[i];
    if (w != c.width || h != c.height)
      throw InputError(set.image_paths[i] + ": image is " + std::to_string(w) + "x" + std::to_string(h) +
                       " but its camera in " + set.source + " is " + std::to_string(c.width) + "x" +
                       std::to_string(c.height) + " (inconsistent sizes)");
  }
}

}  // namespace

std::string detect_camera_format(const std::string& path, std::string* resolved) {
  std::string local;
  std::string& out = resolved ? *resolved : local;
  const fs::path p(path);
  if (!fs::exists(p)) throw InputError(path + ": not found");
  if (fs::is_directory(p)) return detect_folder(p, &out);
  if (is_colmap_file_name(p)) return detect_folder(p.parent_path().empty() ? "." : p.parent_path(), &out);
  out = path;
  return detect_json(path);
}

CameraSet load_cameras(const std::string& path, const CameraLoadOptions& options) {
  std::string resolved;
  const std::string format = detect_camera_format(path, &resolved);
  CameraSet set;
  if (format == "colmap") set = cameras_from_colmap(read_colmap_model(resolved, false));
  else if (format == "nerf-transforms") set = read_nerf_transforms(resolved, options.images_dir, options.image_size);
  else set = read_3dgs_cameras_json(resolved);
  const std::string folder = options.images_dir.empty() ? default_images_dir(set, resolved) : options.images_dir;
  find_images(set, folder);
  if (options.require_images) require_images(set, folder, options.image_size);
  return set;
}

}  // namespace arapgs
