// COLMAP binary model: cameras.bin, images.bin, points3D.bin (little-endian).
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "camera/colmap_camera_model.hpp"
#include "camera/colmap_model.hpp"
#include "core/errors.hpp"
#include "core/regular_file.hpp"

namespace arapgs {

namespace {

// Sequential reads from a whole file in memory; a read past the end names the
// file, the byte offset and what was being read.
class ByteReader {
 public:
  explicit ByteReader(const std::string& path) : path_(path) {
    require_regular_file(path);
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    if (!f) throw InputError(path + ": cannot open file");
    bytes_.resize(size_t(f.tellg()));
    f.seekg(0);
    if (!f.read(bytes_.data(), std::streamsize(bytes_.size()))) throw InputError(path + ": read failed");
  }

  template <class T>
  T get(const std::string& what) {
    T v;
    need(sizeof(T), what);
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }

  std::string get_cstring(const std::string& what) {
    const size_t end = bytes_.find('\0', pos_);
    if (end == std::string::npos) fail_truncated(what);
    std::string s = bytes_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return s;
  }

  // A count read from the file, checked against the bytes left so a corrupt
  // count cannot trigger a huge allocation.
  uint64_t get_count(size_t min_bytes_each, const std::string& what) {
    const uint64_t n = get<uint64_t>(what);
    if (min_bytes_each && n > remaining() / min_bytes_each)
      fail_truncated(what + " (" + std::to_string(n) + " entries)");
    return n;
  }

  size_t remaining() const { return bytes_.size() - pos_; }
  void expect_end() const {
    if (pos_ != bytes_.size())
      throw InputError(path_ + ": " + std::to_string(remaining()) + " unexpected bytes after the last entry");
  }
  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(path_ + ": at byte " + std::to_string(pos_) + ": " + message);
  }

 private:
  void need(size_t n, const std::string& what) {
    if (remaining() < n) fail_truncated(what);
  }
  [[noreturn]] void fail_truncated(const std::string& what) const {
    throw InputError(path_ + ": truncated file: ends at byte " + std::to_string(bytes_.size()) +
                     " while reading " + what);
  }

  std::string path_;
  std::string bytes_;
  size_t pos_ = 0;
};

ColmapCameraEntry read_camera(ByteReader& in, uint64_t index) {
  const std::string what = "camera " + std::to_string(index);
  ColmapCameraEntry c;
  c.id = in.get<int32_t>(what);
  const int32_t model_id = in.get<int32_t>(what);
  const ColmapCameraModel* model = find_colmap_model(model_id);
  if (!model)
    in.fail(what + ": unknown camera model id " + std::to_string(model_id) + " (known: " +
            known_colmap_models() + ", ids 0-11)");
  c.model = model->name;
  const uint64_t w = in.get<uint64_t>(what), h = in.get<uint64_t>(what);
  if (w == 0 || h == 0 || w > (1u << 20) || h > (1u << 20))
    in.fail(what + ": implausible image size " + std::to_string(w) + "x" + std::to_string(h));
  c.width = int(w);
  c.height = int(h);
  for (int k = 0; k < model->num_params; ++k) c.params.push_back(in.get<double>(what + " parameters"));
  return c;
}

ColmapImageEntry read_image(ByteReader& in, uint64_t index) {
  const std::string what = "image " + std::to_string(index);
  ColmapImageEntry im;
  im.id = in.get<int32_t>(what);
  for (int k = 0; k < 4; ++k) im.qvec[k] = in.get<double>(what + " quaternion");
  for (int k = 0; k < 3; ++k) im.tvec[k] = in.get<double>(what + " translation");
  im.camera_id = in.get<int32_t>(what);
  im.name = in.get_cstring(what + " name");
  const uint64_t n = in.get_count(24, what + " 2D points");
  im.points2d_xy.resize(n * 2);
  im.points2d_point3d.resize(n);
  for (uint64_t i = 0; i < n; ++i) {
    im.points2d_xy[2 * i] = in.get<double>(what + " 2D points");
    im.points2d_xy[2 * i + 1] = in.get<double>(what + " 2D points");
    im.points2d_point3d[i] = in.get<int64_t>(what + " 2D points");
  }
  return im;
}

void read_point(ByteReader& in, uint64_t index, ColmapPoints& p) {
  const std::string what = "point " + std::to_string(index);
  p.ids.push_back(int64_t(in.get<uint64_t>(what)));
  for (int k = 0; k < 3; ++k) p.xyz.push_back(in.get<double>(what));
  for (int k = 0; k < 3; ++k) p.rgb.push_back(in.get<uint8_t>(what));
  p.error.push_back(in.get<double>(what));
  const uint64_t n = in.get_count(8, what + " track");
  for (uint64_t i = 0; i < n; ++i) {
    p.track_image_ids.push_back(in.get<int32_t>(what + " track"));
    p.track_point2d_index.push_back(in.get<int32_t>(what + " track"));
  }
  p.track_offsets.push_back(int64_t(p.track_image_ids.size()));
}

}  // namespace

std::vector<ColmapCameraEntry> read_colmap_cameras_binary(const std::string& path) {
  ByteReader in(path);
  const uint64_t n = in.get_count(24, "the camera count");
  std::vector<ColmapCameraEntry> cameras;
  for (uint64_t i = 0; i < n; ++i) cameras.push_back(read_camera(in, i));
  in.expect_end();
  return cameras;
}

std::vector<ColmapImageEntry> read_colmap_images_binary(const std::string& path) {
  ByteReader in(path);
  const uint64_t n = in.get_count(73, "the image count");
  std::vector<ColmapImageEntry> images;
  images.reserve(n);
  for (uint64_t i = 0; i < n; ++i) images.push_back(read_image(in, i));
  in.expect_end();
  return images;
}

ColmapPoints read_colmap_points_binary(const std::string& path) {
  ByteReader in(path);
  const uint64_t n = in.get_count(51, "the point count");
  ColmapPoints points;
  points.ids.reserve(n);
  points.xyz.reserve(3 * n);
  points.rgb.reserve(3 * n);
  points.error.reserve(n);
  points.track_offsets.reserve(n + 1);
  for (uint64_t i = 0; i < n; ++i) read_point(in, i, points);
  in.expect_end();
  return points;
}

}  // namespace arapgs
