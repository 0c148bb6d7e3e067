// The compiled module arap_gs._image: image file I/O through OpenImageIO.
//
// A module of its own because OpenImageIO brings ~260 shared libraries whose
// loading would triple the import time of arap_gs._core; arap_gs.images loads
// this one only when an image is read or written.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings/error_translation.hpp"
#include "bindings/image_arrays.hpp"
#include "image/image_io.hpp"

namespace py = pybind11;

namespace {

using namespace pybind11::literals;

py::dict info_dict(const arapgs::ImageFileInfo& i) {
  return py::dict("width"_a = i.width, "height"_a = i.height, "channels"_a = i.channels,
                  "bits_per_sample"_a = i.bits_per_sample, "is_float"_a = i.is_float, "has_alpha"_a = i.has_alpha,
                  "format"_a = i.format);
}

}  // namespace

PYBIND11_MODULE(_image, m) {
  using namespace arapgs;
  m.doc() = "ARAP-GS image I/O (see arap_gs.images for the documented Python API)";
  auto& output_error = py::register_exception<OutputError>(m, "OutputError", PyExc_OSError);
  py_bind::register_error_translation(nullptr, nullptr, output_error.ptr());
  m.def(
      "read_image",
      [](const std::string& path, bool keep_alpha) {
        ImageFileInfo info;
        Image img;
        {
          py::gil_scoped_release release;
          img = read_image(path, keep_alpha, &info);
        }
        return py::make_tuple(py_bind::array_from_image(std::move(img)), info_dict(info));
      },
      py::arg("path"), py::arg("keep_alpha") = false);
  m.def("read_image_info", [](const std::string& path) { return info_dict(read_image_info(path)); },
        py::arg("path"));
  m.def(
      "write_image",
      [](const py::array& pixels, const std::string& path, int bits, int jpeg_quality) {
        const Image img = py_bind::image_from_array(pixels, "image");
        py::gil_scoped_release release;
        write_image(img, path, ImageWriteOptions{bits, jpeg_quality});
      },
      py::arg("image"), py::arg("path"), py::arg("bits") = 0, py::arg("jpeg_quality") = 95);
}
