#include "camera/colmap_cameras.hpp"

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "camera/camera_pose.hpp"
#include "camera/colmap_camera_model.hpp"
#include "core/errors.hpp"

namespace arapgs {

namespace {

// "k1=0.0321, k2=0" for the distortion parameters of `c`.
std::string distortion_values(const ColmapCameraEntry& c, const ColmapCameraModel& model) {
  std::vector<std::string> names;
  std::string all = model.params;
  for (size_t b = 0, e; b < all.size(); b = e + 2) {
    e = all.find(", ", b);
    if (e == std::string::npos) e = all.size();
    names.push_back(all.substr(b, e - b));
  }
  std::string values;
  for (size_t i = model.one_focal ? 3 : 4; i < c.params.size(); ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%s=%.6g", values.empty() ? "" : ", ", names[i].c_str(), c.params[i]);
    values += buf;
  }
  return values;
}

std::string distortion_warning(const std::string& file, const ColmapCameraEntry& c,
                               const ColmapCameraModel& model, int image_count) {
  std::string w = file + ": camera " + std::to_string(c.id) + " is " + c.model + " (" +
                  distortion_values(c, model) + "), used by " + std::to_string(image_count) +
                  " image(s): approximated by its pinhole part, distortion ignored";
  const double px = corner_distortion_pixels(model, c.params, c.width, c.height);
  char buf[96];
  if (px >= 0) {
    std::snprintf(buf, sizeof buf, " (it moves the image corners by up to %.2f px)", px);
    w += buf;
  } else if (model.fisheye) {
    w += " (a fisheye projection: the pinhole approximation is poor away from the image centre)";
  }
  return w;
}

}  // namespace

CameraSet cameras_from_colmap(const ColmapModel& m) {
  CameraSet set;
  set.format = m.binary ? "colmap-binary" : "colmap-text";
  set.source = m.folder;
  const std::string images_file = m.folder + (m.binary ? "/images.bin" : "/images.txt");
  const std::string cameras_file = m.folder + (m.binary ? "/cameras.bin" : "/cameras.txt");
  std::map<int32_t, const ColmapCameraEntry*> cameras;
  std::map<int32_t, int> uses;
  for (const auto& c : m.cameras) cameras[c.id] = &c;
  for (const auto& im : m.images) {
    const ColmapCameraEntry& entry = *cameras.at(im.camera_id);
    const ColmapCameraModel& model = *find_colmap_model(entry.model);
    const PinholeIntrinsics k = pinhole_part(model, entry.params);
    Camera cam;
    cam.width = entry.width;
    cam.height = entry.height;
    cam.fx = k.fx; cam.fy = k.fy; cam.cx = k.cx; cam.cy = k.cy;
    const std::string where = images_file + ": image " + std::to_string(im.id) + " ('" + im.name + "')";
    check_intrinsics(cam, cameras_file + ": camera " + std::to_string(entry.id));
    cam.R_wc = rotation_from_wxyz(im.qvec, where);
    cam.t_wc = im.tvec;
    if (!cam.t_wc.allFinite()) throw InputError(where + ": translation must be finite");
    cam.name = im.name;
    set.cameras.push_back(cam);
    ++uses[im.camera_id];
  }
  for (const auto& c : m.cameras) {
    const ColmapCameraModel& model = *find_colmap_model(c.model);
    if (uses[c.id] && has_distortion(model, c.params))
      set.warnings.push_back(distortion_warning(cameras_file, c, model, uses[c.id]));
  }
  set.image_paths.assign(set.cameras.size(), std::string());
  return set;
}

}  // namespace arapgs
