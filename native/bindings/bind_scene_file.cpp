// Reading and writing scenes in every supported splat format (formats/scene_file.hpp).
#include <pybind11/stl.h>

#include <memory>

#include "bindings/bind.hpp"
#include "core/gaussian_scene.hpp"
#include "formats/scene_file.hpp"

namespace py = pybind11;

namespace arapgs::py_bind {

void bind_scene_file(py::module_& m) {
  m.def(
      "detect_scene_format",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return std::string(scene_format_name(detect_scene_format(path)));
      },
      py::arg("path"), "The format of an existing file or folder, from its contents.");
  m.def(
      "scene_format_for_output",
      [](const std::string& path) { return std::string(scene_format_name(scene_format_for_output(path))); },
      py::arg("path"), "The format an output name asks for.");
  m.def(
      "read_scene",
      [](const std::string& path, bool drop_nonfinite, int lod_level, int64_t max_gaussians) {
        SceneReadInfo info;
        std::shared_ptr<GaussianScene> s;
        {
          py::gil_scoped_release release;
          s = std::make_shared<GaussianScene>(
              read_scene(path, SceneReadOptions{drop_nonfinite, lod_level, max_gaussians}, &info));
        }
        py::dict d;
        d["format"] = scene_format_name(info.format);
        d["detail"] = info.detail;
        d["dropped_nonfinite"] = info.dropped_nonfinite;
        d["lod_levels"] = info.lod_levels;
        return py::make_tuple(s, d);
      },
      py::arg("path"), py::arg("drop_nonfinite") = false, py::arg("lod_level") = -1, py::arg("max_gaussians") = -1);
  m.def(
      "write_scene",
      [](const GaussianScene& s, const std::string& path, const std::string& format, int sh_degree, bool ascii,
         bool keep_source_layout, int spz_version, bool gltf_short_rotation, bool gltf_spz) {
        SceneWriteOptions options;
        options.format = format.empty() ? scene_format_for_output(path) : parse_scene_format(format, "format");
        options.sh_degree = sh_degree;
        options.ascii = ascii;
        options.keep_source_layout = keep_source_layout;
        options.spz_version = spz_version;
        options.gltf_short_rotation = gltf_short_rotation;
        options.gltf_spz = gltf_spz;
        py::gil_scoped_release release;
        write_scene(s, path, options);
      },
      py::arg("scene"), py::arg("path"), py::arg("format") = "", py::arg("sh_degree") = -1, py::arg("ascii") = false,
      py::arg("keep_source_layout") = true, py::arg("spz_version") = 4, py::arg("gltf_short_rotation") = false,
      py::arg("gltf_spz") = false);
}

}  // namespace arapgs::py_bind
