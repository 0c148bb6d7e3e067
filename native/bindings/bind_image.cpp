// Image file I/O (OpenImageIO); registered only when built with ARAPGS_WITH_IMAGES.
#include <pybind11/stl.h>

#include "bindings/bind.hpp"
#include "bindings/image_arrays.hpp"
#if ARAPGS_WITH_IMAGES
#include "image/image_io.hpp"
#endif

namespace arapgs::py_bind {

#if ARAPGS_WITH_IMAGES
namespace {

py::dict info_dict(const ImageFileInfo& i) {
  py::dict d;
  d["width"] = i.width;
  d["height"] = i.height;
  d["channels"] = i.channels;
  d["bits_per_sample"] = i.bits_per_sample;
  d["is_float"] = i.is_float;
  d["has_alpha"] = i.has_alpha;
  d["format"] = i.format;
  return d;
}

}  // namespace
#endif

void bind_image(py::module_& m) {
  m.attr("has_image_io") = bool(ARAPGS_WITH_IMAGES);
#if ARAPGS_WITH_IMAGES
  m.def(
      "read_image",
      [](const std::string& path, bool keep_alpha) {
        ImageFileInfo info;
        Image img;
        {
          py::gil_scoped_release release;
          img = read_image(path, keep_alpha, &info);
        }
        return py::make_tuple(array_from_image(std::move(img)), info_dict(info));
      },
      py::arg("path"), py::arg("keep_alpha") = false);
  m.def("read_image_info", [](const std::string& path) { return info_dict(read_image_info(path)); },
        py::arg("path"));
  m.def(
      "write_image",
      [](const py::array& pixels, const std::string& path, int bits, int jpeg_quality) {
        const Image img = image_from_array(pixels, "image");
        py::gil_scoped_release release;
        write_image(img, path, ImageWriteOptions{bits, jpeg_quality});
      },
      py::arg("image"), py::arg("path"), py::arg("bits") = 0, py::arg("jpeg_quality") = 95);
#endif
}

}  // namespace arapgs::py_bind
