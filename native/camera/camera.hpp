// A pinhole camera in the OpenCV / COLMAP convention.
//
//   camera frame: x right, y down, z forward (the camera looks along +z)
//   pose:         world-to-camera, p_cam = R_wc * p_world + t_wc
//   pixels:       pixel (i, j) covers [i, i+1) x [j, j+1); its centre is (i + 0.5, j + 0.5);
//                 a camera-frame point projects to u = fx * x / z + cx, v = fy * y / z + cy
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
  std::string name;  // image file name, when the camera comes from a dataset

  // Camera centre in world coordinates.
  Eigen::Vector3d center() const { return -R_wc.transpose() * t_wc; }
  Eigen::Vector3d to_camera(const Eigen::Vector3d& p_world) const { return R_wc * p_world + t_wc; }
  // Pixel coordinates of a world point (no check that it lies in front).
  Eigen::Vector2d project(const Eigen::Vector3d& p_world) const {
    const Eigen::Vector3d c = to_camera(p_world);
    return {fx * c.x() / c.z() + cx, fy * c.y() / c.z() + cy};
  }
};

}  // namespace arapgs
