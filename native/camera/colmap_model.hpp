// A COLMAP sparse model (cameras, images, points3D), text or binary, as stored.
//
// Poses are COLMAP's: world-to-camera, qvec (w, x, y, z) and tvec, OpenCV axes.
// 2D points are in pixels with the centre of the top-left pixel at (0.5, 0.5).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace arapgs {

struct ColmapCameraEntry {
  int32_t id = 0;
  std::string model;  // COLMAP model name
  int width = 0, height = 0;
  std::vector<double> params;
};

struct ColmapImageEntry {
  int32_t id = 0;
  Eigen::Vector4d qvec{1, 0, 0, 0};  // world-to-camera rotation, w x y z
  Eigen::Vector3d tvec{0, 0, 0};     // world-to-camera translation
  int32_t camera_id = 0;
  std::string name;
  std::vector<double> points2d_xy;        // (K*2) pixel x, y of each keypoint
  std::vector<int64_t> points2d_point3d;  // (K) id of its 3D point, -1 when none
};

// Points in file order; the track of point i is
// track_image_ids/track_point2d_index[track_offsets[i] .. track_offsets[i+1]).
struct ColmapPoints {
  std::vector<int64_t> ids;          // (N)
  std::vector<double> xyz;           // (N*3) world position
  std::vector<uint8_t> rgb;          // (N*3) colour
  std::vector<double> error;         // (N) mean reprojection error in pixels
  std::vector<int64_t> track_offsets{0};   // (N+1)
  std::vector<int32_t> track_image_ids;    // image id of each observation
  std::vector<int32_t> track_point2d_index;  // index into that image's points2d
  size_t size() const { return ids.size(); }
};

struct ColmapModel {
  std::vector<ColmapCameraEntry> cameras;  // file order
  std::vector<ColmapImageEntry> images;    // file order
  ColmapPoints points;
  bool binary = false;
  std::string folder;
};

// Reads <folder>/cameras, images (and points3D when `with_points`) in binary
// (.bin, preferred when both exist) or text (.txt) form. Checks the model's
// internal references (image -> camera, track -> image/keypoint). Throws
// InputError naming the file (and line, for text) and the problem.
ColmapModel read_colmap_model(const std::string& folder, bool with_points = true);

// True when `folder` holds a COLMAP model (cameras + images, .bin or .txt).
bool is_colmap_folder(const std::string& folder);

// The individual readers, used by read_colmap_model.
std::vector<ColmapCameraEntry> read_colmap_cameras_text(const std::string& path);
std::vector<ColmapImageEntry> read_colmap_images_text(const std::string& path);
ColmapPoints read_colmap_points_text(const std::string& path);
std::vector<ColmapCameraEntry> read_colmap_cameras_binary(const std::string& path);
std::vector<ColmapImageEntry> read_colmap_images_binary(const std::string& path);
ColmapPoints read_colmap_points_binary(const std::string& path);

}  // namespace arapgs
