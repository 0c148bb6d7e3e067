// Applying one affine transform to a whole scene (used to bake an object's
// transform into an exported PLY): positions, orientations, scales and SH.
#pragma once

#include <Eigen/Core>

#include "core/gaussian_scene.hpp"

namespace arapgs {

// p' = A p + t with M = [A t; 0 1]. A similarity (A = s R) rotates quaternions
// (q' = qR ⊗ q), adds log(s) to the log-scales and rotates SH by R; any other
// A maps covariances (Sigma' = A Sigma A^T) and rotates SH by A's rotation
// part. Throws InputError for a non-finite, singular or mirroring A.
void transform_scene(GaussianScene& scene, const Eigen::Matrix4d& M);

}  // namespace arapgs
