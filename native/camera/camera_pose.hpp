// Building and checking camera poses from the forms datasets store them in.
#pragma once

#include <Eigen/Core>
#include <string>

#include "camera/camera.hpp"

namespace arapgs {

// Throws InputError("<where>: ...") unless R is a rotation (orthonormal, det +1)
// to within `tolerance` per entry of R^T R - I.
void check_rotation(const Eigen::Matrix3d& R, const std::string& where, double tolerance = 1e-4);

// Sets camera.R_wc, t_wc from a camera-to-world rotation (columns = camera x, y, z
// axes in world, OpenCV axes) and the camera centre in world coordinates.
void set_pose_from_camera_to_world(Camera& camera, const Eigen::Matrix3d& R_c2w,
                                   const Eigen::Vector3d& center);

// Rotation matrix of a quaternion (w, x, y, z); throws InputError(where) for a
// zero or non-finite quaternion. The quaternion is normalised first.
Eigen::Matrix3d rotation_from_wxyz(const Eigen::Vector4d& q_wxyz, const std::string& where);

// Throws InputError(where) unless the intrinsics are positive and finite.
void check_intrinsics(const Camera& camera, const std::string& where);

}  // namespace arapgs
