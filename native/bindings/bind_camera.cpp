// The Camera (OpenCV axes, world-to-camera pose): pinhole, or orthographic.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings/bind.hpp"
#include "bindings/numpy_views.hpp"
#include "camera/camera.hpp"

namespace arapgs::py_bind {

namespace {

void check_camera(const Camera& c) {
  if (c.width <= 0 || c.height <= 0)
    throw InputError("Camera: width and height must be positive, got " + std::to_string(c.width) + "x" +
                     std::to_string(c.height));
  if (!(c.fx > 0) || !(c.fy > 0))
    throw InputError("Camera: fx and fy must be positive, got fx=" + std::to_string(c.fx) +
                     " fy=" + std::to_string(c.fy));
}

}  // namespace

void bind_camera(py::module_& m) {
  py::class_<Camera>(m, "Camera",
                     "Camera. OpenCV axes (x right, y down, looks along +z); pose is world-to-camera "
                     "(p_cam = R_wc p + t_wc); pixel (i, j) has its centre at (i + 0.5, j + 0.5). "
                     "Pinhole: u = fx x/z + cx; orthographic=True: u = fx x + cx with fx in pixels per world "
                     "unit (place it behind the scene: z <= 0.2 is culled).")
      .def(py::init([](int width, int height, double fx, double fy, double cx, double cy,
                       const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& t_wc, const std::string& name,
                       bool orthographic) {
             Camera c;
             c.width = width; c.height = height;
             c.fx = fx; c.fy = fy; c.cx = cx; c.cy = cy;
             c.R_wc = R_wc; c.t_wc = t_wc; c.name = name;
             c.orthographic = orthographic;
             check_camera(c);
             return c;
           }),
           py::arg("width"), py::arg("height"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
           py::arg("R_wc") = Eigen::Matrix3d::Identity(), py::arg("t_wc") = Eigen::Vector3d::Zero(),
           py::arg("name") = "", py::kw_only(), py::arg("orthographic") = false)
      .def_readwrite("width", &Camera::width)
      .def_readwrite("height", &Camera::height)
      .def_readwrite("fx", &Camera::fx)
      .def_readwrite("fy", &Camera::fy)
      .def_readwrite("cx", &Camera::cx)
      .def_readwrite("cy", &Camera::cy)
      .def_readwrite("R_wc", &Camera::R_wc, "(3,3) world-to-camera rotation")
      .def_readwrite("t_wc", &Camera::t_wc, "(3,) world-to-camera translation")
      .def_readwrite("name", &Camera::name, "image file name when the camera comes from a dataset")
      .def_readwrite("orthographic", &Camera::orthographic,
                     "True: parallel projection u = fx x + cx, v = fy y + cy (fx, fy in pixels per world unit)")
      .def_property_readonly("center", &Camera::center, "(3,) camera centre in world coordinates")
      .def(
          "project",
          [](const Camera& c, CArray<double> points) {
            check_shape(points, "points", -1, 3);
            const py::ssize_t n = points.shape(0);
            py::array_t<double> uvz({n, py::ssize_t(3)});
            auto in = points.unchecked<2>();
            auto out = uvz.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < n; ++i) {
              const Eigen::Vector3d p = c.to_camera({in(i, 0), in(i, 1), in(i, 2)});
              const Eigen::Vector2d uv = c.pixel_of(p);
              out(i, 0) = uv.x();
              out(i, 1) = uv.y();
              out(i, 2) = p.z();
            }
            return uvz;
          },
          py::arg("points"), "(N,3) world points -> (N,3) of pixel u, v and camera depth z")
      .def("__repr__", [](const Camera& c) {
        return "<Camera " + std::to_string(c.width) + "x" + std::to_string(c.height) +
               " fx=" + std::to_string(c.fx) + (c.orthographic ? " orthographic" : "") +
               (c.name.empty() ? "" : " '" + c.name + "'") + ">";
      });
}

}  // namespace arapgs::py_bind
