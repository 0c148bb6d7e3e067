// Dataset cameras (COLMAP, transforms.json, cameras.json) and orbit cameras.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cstring>

#include "bindings/bind.hpp"
#include "bindings/numpy_views.hpp"
#include "camera/colmap_cameras.hpp"
#include "camera/colmap_model.hpp"
#include "camera/load_cameras.hpp"
#include "camera/orbit_cameras.hpp"
#if ARAPGS_WITH_IMAGES
#include "image/image_io.hpp"
#endif

namespace arapgs::py_bind {

namespace {

ImageSizeReader image_size_reader() {
#if ARAPGS_WITH_IMAGES
  return [](const std::string& path) {
    const ImageFileInfo info = read_image_info(path);
    return std::pair<int, int>(info.width, info.height);
  };
#else
  return {};
#endif
}

template <class T>
py::array_t<T> to_array(const std::vector<T>& v, py::ssize_t cols) {
  const py::ssize_t rows = cols > 0 ? py::ssize_t(v.size()) / cols : py::ssize_t(v.size());
  py::array_t<T> a = cols > 0 ? py::array_t<T>({rows, cols}) : py::array_t<T>(rows);
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), sizeof(T) * v.size());
  return a;
}

py::dict colmap_points_dict(const ColmapPoints& p) {
  py::dict d;
  d["ids"] = to_array(p.ids, 0);
  d["xyz"] = to_array(p.xyz, 3);
  d["rgb"] = to_array(p.rgb, 3);
  d["error"] = to_array(p.error, 0);
  d["track_offsets"] = to_array(p.track_offsets, 0);
  d["track_image_ids"] = to_array(p.track_image_ids, 0);
  d["track_point2d_index"] = to_array(p.track_point2d_index, 0);
  return d;
}

py::dict colmap_model_dict(const ColmapModel& m, const CameraSet& pinhole) {
  py::list cameras, images;
  for (const auto& c : m.cameras)
    cameras.append(py::dict(py::arg("id") = c.id, py::arg("model") = c.model, py::arg("width") = c.width,
                            py::arg("height") = c.height, py::arg("params") = c.params));
  for (const auto& im : m.images)
    images.append(py::dict(py::arg("id") = im.id, py::arg("qvec") = Eigen::Vector4d(im.qvec),
                           py::arg("tvec") = Eigen::Vector3d(im.tvec), py::arg("camera_id") = im.camera_id,
                           py::arg("name") = im.name, py::arg("points2d_xy") = to_array(im.points2d_xy, 2),
                           py::arg("points2d_point3d_id") = to_array(im.points2d_point3d, 0)));
  py::dict d;
  d["folder"] = m.folder;
  d["binary"] = m.binary;
  d["cameras"] = cameras;
  d["images"] = images;
  d["pinhole_cameras"] = pinhole.cameras;
  d["warnings"] = pinhole.warnings;
  d["points"] = colmap_points_dict(m.points);
  return d;
}

py::tuple load_cameras_py(const std::string& path, const std::string& images_dir, bool require_images) {
  CameraLoadOptions options;
  options.images_dir = images_dir;
  options.require_images = require_images;
  options.image_size = image_size_reader();
  CameraSet set;
  {
    py::gil_scoped_release release;
    set = load_cameras(path, options);
  }
  py::dict info;
  info["format"] = set.format;
  info["source"] = set.source;
  info["warnings"] = set.warnings;
  info["image_paths"] = set.image_paths;
  return py::make_tuple(set.cameras, info);
}

std::vector<Camera> orbit_py(const Eigen::Vector3d& center, double radius, int count,
                             const std::vector<double>& elevations_deg, int width, int height, double fov_x_deg,
                             const Eigen::Vector3d& up, double start_azimuth_deg) {
  OrbitOptions o;
  o.center = center; o.radius = radius; o.count = count; o.elevations_deg = elevations_deg;
  o.width = width; o.height = height; o.fov_x_deg = fov_x_deg; o.up = up;
  o.start_azimuth_deg = start_azimuth_deg;
  return orbit_cameras(o);
}

}  // namespace

void bind_camera_io(py::module_& m) {
  m.def("load_cameras", &load_cameras_py, py::arg("path"), py::arg("images_dir") = "",
        py::arg("require_images") = false);
  m.def(
      "detect_camera_format",
      [](const std::string& path) {
        std::string resolved;
        const std::string format = detect_camera_format(path, &resolved);
        return py::make_tuple(format, resolved);
      },
      py::arg("path"));
  m.def(
      "read_colmap_model",
      [](const std::string& folder, bool points) {
        ColmapModel model;
        CameraSet pinhole;
        {
          py::gil_scoped_release release;
          model = read_colmap_model(folder, points);
          pinhole = cameras_from_colmap(model);
        }
        return colmap_model_dict(model, pinhole);
      },
      py::arg("folder"), py::arg("points") = true);
  m.def("orbit_cameras", &orbit_py, py::arg("center"), py::arg("radius"), py::arg("count"),
        py::arg("elevations_deg"), py::arg("width"), py::arg("height"), py::arg("fov_x_deg"), py::arg("up"),
        py::arg("start_azimuth_deg"));
  m.def(
      "look_at_camera",
      [](const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up,
         const Eigen::Vector3d& fallback_up, int width, int height, double fov_x_deg) {
        return look_at_camera(eye, target, up, fallback_up, width, height, fov_x_deg);
      },
      py::arg("eye"), py::arg("target"), py::arg("up"), py::arg("fallback_up"), py::arg("width"),
      py::arg("height"), py::arg("fov_x_deg"));
  m.def("resized_camera", &resized_camera, py::arg("camera"), py::arg("width"), py::arg("height"));
}

}  // namespace arapgs::py_bind
