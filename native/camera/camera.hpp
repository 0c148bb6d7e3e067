// A camera in the OpenCV / COLMAP convention: a pinhole, or an orthographic projection.
//
//   camera frame: x right, y down, z forward (the camera looks along +z)
//   pose:         world-to-camera, p_cam = R_wc * p_world + t_wc
//   pixels:       pixel (i, j) covers [i, i+1) x [j, j+1); its centre is (i + 0.5, j + 0.5);
//                 pinhole (the default): a camera-frame point projects to
//                   u = fx * x / z + cx, v = fy * y / z + cy       (fx, fy in pixels)
//                 orthographic: rays are parallel to the +z axis, and
//                   u = fx * x + cx, v = fy * y + cy               (fx, fy in pixels per world unit)
//
// An orthographic camera still has a position: z orders the splats and culls those with z <= 0.2 (the
// renderer's near limit), so whoever builds one places it behind everything it should see; moving it
// along its axis changes nothing else. Every loaded dataset camera is a pinhole.
#pragma once

#include <Eigen/Core>
#include <string>

namespace arapgs {

struct Camera {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Eigen::Matrix3d R_wc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_wc = Eigen::Vector3d::Zero();
  std::string name;           // image file name, when the camera comes from a dataset
  bool orthographic = false;  // see above: fx, fy are then pixels per world unit

  // Camera centre in world coordinates (for an orthographic camera: where it was placed on its axis).
  Eigen::Vector3d center() const { return -R_wc.transpose() * t_wc; }
  // The viewing direction (+z of the camera) in world coordinates.
  Eigen::Vector3d view_axis() const { return R_wc.row(2).transpose(); }
  Eigen::Vector3d to_camera(const Eigen::Vector3d& p_world) const { return R_wc * p_world + t_wc; }
  // Pixel coordinates of a camera-frame point (no check that it lies in front).
  Eigen::Vector2d pixel_of(const Eigen::Vector3d& c) const {
    if (orthographic) return {fx * c.x() + cx, fy * c.y() + cy};
    return {fx * c.x() / c.z() + cx, fy * c.y() / c.z() + cy};
  }
  // Pixel coordinates of a world point (no check that it lies in front).
  Eigen::Vector2d project(const Eigen::Vector3d& p_world) const { return pixel_of(to_camera(p_world)); }
};

}  // namespace arapgs
