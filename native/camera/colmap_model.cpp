// Reading a whole COLMAP model and checking its internal references.
#include "camera/colmap_model.hpp"

#include <filesystem>
#include <unordered_map>
#include <unordered_set>

#include "core/errors.hpp"

namespace arapgs {

namespace fs = std::filesystem;

namespace {

// "<folder>/<stem>.bin" when it exists, else "<folder>/<stem>.txt" when that does, else "".
std::string model_file(const std::string& folder, const char* stem, bool binary) {
  const fs::path p = fs::path(folder) / (std::string(stem) + (binary ? ".bin" : ".txt"));
  return fs::exists(p) ? p.string() : std::string();
}

void check_unique_ids(const ColmapModel& m, const std::string& cameras_path,
                      const std::string& images_path) {
  std::unordered_set<int32_t> seen;
  for (const auto& c : m.cameras)
    if (!seen.insert(c.id).second)
      throw InputError(cameras_path + ": camera id " + std::to_string(c.id) + " appears twice");
  seen.clear();
  for (const auto& im : m.images)
    if (!seen.insert(im.id).second)
      throw InputError(images_path + ": image id " + std::to_string(im.id) + " appears twice");
}

void check_image_cameras(const ColmapModel& m, const std::string& images_path) {
  std::unordered_set<int32_t> camera_ids;
  for (const auto& c : m.cameras) camera_ids.insert(c.id);
  for (const auto& im : m.images)
    if (!camera_ids.count(im.camera_id))
      throw InputError(images_path + ": image " + std::to_string(im.id) + " ('" + im.name +
                       "') uses camera " + std::to_string(im.camera_id) +
                       ", which the cameras file does not define");
}

// Every observation in a track must name an existing image and, when that image
// lists its 2D points, one of them.
void check_tracks(const ColmapModel& m, const std::string& points_path) {
  std::unordered_map<int32_t, const ColmapImageEntry*> by_id;
  for (const auto& im : m.images) by_id[im.id] = &im;
  const ColmapPoints& p = m.points;
  for (size_t i = 0; i < p.size(); ++i)
    for (int64_t k = p.track_offsets[i]; k < p.track_offsets[i + 1]; ++k) {
      auto it = by_id.find(p.track_image_ids[k]);
      const std::string where = points_path + ": point " + std::to_string(p.ids[i]) + " is tracked in image " +
                                std::to_string(p.track_image_ids[k]);
      if (it == by_id.end()) throw InputError(where + ", which the images file does not have");
      const size_t n2d = it->second->points2d_point3d.size();
      const int32_t idx = p.track_point2d_index[k];
      if (n2d && (idx < 0 || size_t(idx) >= n2d))
        throw InputError(where + " at 2D point " + std::to_string(idx) + ", but that image has " +
                         std::to_string(n2d) + " 2D points");
    }
}

}  // namespace

bool is_colmap_folder(const std::string& folder) {
  for (bool binary : {true, false})
    if (!model_file(folder, "cameras", binary).empty() && !model_file(folder, "images", binary).empty())
      return true;
  return false;
}

ColmapModel read_colmap_model(const std::string& folder, bool with_points) {
  if (!fs::is_directory(folder)) throw InputError(folder + ": not a folder (expected a COLMAP sparse model)");
  ColmapModel m;
  m.folder = folder;
  m.binary = !model_file(folder, "cameras", true).empty() && !model_file(folder, "images", true).empty();
  const std::string cameras_path = model_file(folder, "cameras", m.binary);
  const std::string images_path = model_file(folder, "images", m.binary);
  if (cameras_path.empty() || images_path.empty())
    throw InputError(folder + ": not a COLMAP model: needs cameras.bin and images.bin, or cameras.txt and images.txt");
  m.cameras = m.binary ? read_colmap_cameras_binary(cameras_path) : read_colmap_cameras_text(cameras_path);
  m.images = m.binary ? read_colmap_images_binary(images_path) : read_colmap_images_text(images_path);
  if (m.images.empty()) throw InputError(images_path + ": the model has no images");
  check_unique_ids(m, cameras_path, images_path);
  check_image_cameras(m, images_path);
  if (with_points) {
    const std::string points_path = model_file(folder, "points3D", m.binary);
    if (points_path.empty())
      throw InputError(folder + ": points3D" + (m.binary ? ".bin" : ".txt") + " not found");
    m.points = m.binary ? read_colmap_points_binary(points_path) : read_colmap_points_text(points_path);
    check_tracks(m, points_path);
  }
  return m;
}

}  // namespace arapgs
