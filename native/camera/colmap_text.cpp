// COLMAP text model: cameras.txt, images.txt, points3D.txt.
#include <string>

#include "camera/colmap_camera_model.hpp"
#include "camera/colmap_model.hpp"
#include "camera/text_lines.hpp"
#include "core/quoted.hpp"

namespace arapgs {

namespace {

ColmapCameraEntry parse_camera_line(const TextLines& in, const std::string& line) {
  const auto t = split_tokens(line);
  if (t.size() < 4) in.fail("expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[], got " + quote_bytes(line));
  ColmapCameraEntry c;
  c.id = static_cast<int32_t>(in.to_int(t[0], "CAMERA_ID"));
  c.model = std::string(t[1]);
  const ColmapCameraModel* model = find_colmap_model(c.model);
  if (!model)
    in.fail("unknown camera model " + quote_bytes(c.model) + " (known: " + known_colmap_models() + ")");
  // Checked before narrowing to int, where 2^40 + 64 would become a plausible 64.
  const int64_t width = in.to_int(t[2], "WIDTH"), height = in.to_int(t[3], "HEIGHT");
  if (width <= 0 || height <= 0) in.fail("image size must be positive, got " + line);
  if (width > (1 << 20) || height > (1 << 20)) in.fail("implausible image size, got " + line);
  c.width = static_cast<int>(width);
  c.height = static_cast<int>(height);
  if (int(t.size()) - 4 != model->num_params)
    in.fail(c.model + " has " + std::to_string(model->num_params) + " parameters (" + model->params +
            "), got " + std::to_string(t.size() - 4));
  for (size_t i = 4; i < t.size(); ++i) c.params.push_back(in.to_double(t[i], "camera parameter"));
  return c;
}

void parse_image_line(const TextLines& in, const std::string& line, ColmapImageEntry& im) {
  const auto t = split_tokens(line);
  if (t.size() < 10)
    in.fail("expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, got " + std::to_string(t.size()) +
            " values");
  im.id = static_cast<int32_t>(in.to_int(t[0], "IMAGE_ID"));
  for (int k = 0; k < 4; ++k) im.qvec[k] = in.to_double(t[1 + k], "quaternion");
  for (int k = 0; k < 3; ++k) im.tvec[k] = in.to_double(t[5 + k], "translation");
  im.camera_id = static_cast<int32_t>(in.to_int(t[8], "CAMERA_ID"));
  // The name is the rest of the line, so names with spaces survive.
  im.name = line.substr(size_t(t[9].data() - line.data()));
}

void parse_points2d_line(const TextLines& in, const std::string& line, ColmapImageEntry& im) {
  const auto t = split_tokens(line);
  if (t.size() % 3 != 0)
    in.fail("POINTS2D must be triples X Y POINT3D_ID, got " + std::to_string(t.size()) + " values");
  im.points2d_xy.reserve(t.size() / 3 * 2);
  im.points2d_point3d.reserve(t.size() / 3);
  for (size_t i = 0; i < t.size(); i += 3) {
    im.points2d_xy.push_back(in.to_double(t[i], "POINTS2D x"));
    im.points2d_xy.push_back(in.to_double(t[i + 1], "POINTS2D y"));
    im.points2d_point3d.push_back(in.to_int(t[i + 2], "POINTS2D point id"));
  }
}

void parse_point_line(const TextLines& in, const std::string& line, ColmapPoints& p) {
  const auto t = split_tokens(line);
  if (t.size() < 8 || (t.size() - 8) % 2 != 0)
    in.fail("expected POINT3D_ID X Y Z R G B ERROR followed by (IMAGE_ID POINT2D_IDX) pairs, got " +
            std::to_string(t.size()) + " values");
  p.ids.push_back(in.to_int(t[0], "POINT3D_ID"));
  for (int k = 0; k < 3; ++k) p.xyz.push_back(in.to_double(t[1 + k], "point coordinate"));
  for (int k = 0; k < 3; ++k) {
    const int64_t c = in.to_int(t[4 + k], "colour");
    if (c < 0 || c > 255) in.fail("colour must be in 0..255, got " + std::string(t[4 + k]));
    p.rgb.push_back(static_cast<uint8_t>(c));
  }
  p.error.push_back(in.to_double(t[7], "ERROR"));
  for (size_t i = 8; i < t.size(); i += 2) {
    p.track_image_ids.push_back(static_cast<int32_t>(in.to_int(t[i], "track IMAGE_ID")));
    p.track_point2d_index.push_back(static_cast<int32_t>(in.to_int(t[i + 1], "track POINT2D_IDX")));
  }
  p.track_offsets.push_back(static_cast<int64_t>(p.track_image_ids.size()));
}

}  // namespace

std::vector<ColmapCameraEntry> read_colmap_cameras_text(const std::string& path) {
  TextLines in(path);
  std::vector<ColmapCameraEntry> cameras;
  std::string line;
  while (in.next_data(line)) cameras.push_back(parse_camera_line(in, line));
  return cameras;
}

std::vector<ColmapImageEntry> read_colmap_images_text(const std::string& path) {
  TextLines in(path);
  std::vector<ColmapImageEntry> images;
  std::string line;
  // Each image takes two lines; the second (its 2D points) may be empty.
  while (in.next_data(line)) {
    ColmapImageEntry im;
    parse_image_line(in, line, im);
    if (in.next(line) && !(line.size() && line[0] == '#')) parse_points2d_line(in, line, im);
    images.push_back(std::move(im));
  }
  return images;
}

ColmapPoints read_colmap_points_text(const std::string& path) {
  TextLines in(path);
  ColmapPoints points;
  std::string line;
  while (in.next_data(line)) parse_point_line(in, line, points);
  return points;
}

}  // namespace arapgs
