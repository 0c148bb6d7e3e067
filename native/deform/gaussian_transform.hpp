// How one Gaussian's orientation, scales and SH change under a local linear map.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace arapgs {

// Rotation R (unit quaternion qR): q' = qR ⊗ q, which is exactly
// Sigma' = R Sigma R^T with the scales unchanged; the stored quaternion keeps
// its norm. SH bands 1..3 (`sh`: 3 x per_channel, channel-major, in place)
// are rotated with it.
void rotate_gaussian(const Eigen::Quaterniond& qR, const Eigen::Matrix3d& R, const float q_in[4], float q_out[4],
                     float* sh, int per_channel);

// General linear map F: Sigma' = F Sigma F^T, re-decomposed into a rotation
// and log-scales. The new local axes are matched to the rotated old ones
// (R_F times the old axes), so the quaternion varies continuously with F and
// equals qR ⊗ q when F is the rotation R. SH are rotated by R_F, the rotation
// part of F. `ls` are log-scales.
void transform_gaussian_linear(const Eigen::Matrix3d& F, const Eigen::Matrix3d& R_F, const float q_in[4],
                               const float ls_in[3], float q_out[4], float ls_out[3], float* sh, int per_channel);

// Rotation part of a matrix (polar decomposition), warm-started from `hint`.
Eigen::Quaterniond rotation_part(const Eigen::Matrix3d& F, const Eigen::Quaterniond& hint);

}  // namespace arapgs
