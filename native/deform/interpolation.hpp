// Moving every Gaussian from the deformed ARAP nodes (the paper's eq. 4-6 and
// two better blends).
//
//   paper:  p' = p + sum_i w_i (p'_i - p_i),  q' = normalise(sum_i w_i q_i) ⊗ q,
//           w = softmax(-|p - p_i| / temperature) over the k nearest nodes
//   rigid:  p' = sum_i w_i (R_i (p - p_i) + p'_i)  (embedded deformation, Sumner et al. 2007),
//           q' = q_blend ⊗ q with sign-aligned, normalised node quaternions
//   affine: p' = sum_i w_i (F_i (p - p_i) + p'_i), Sigma' = F Sigma F^T with F = sum_i w_i F_i,
//           F_i the least-squares linear map of node i's neighbourhood (stretch changes scales)
//   adaptive: affine's positions with linear_i = R_i S~_i, where each node takes F_i's stretch only
//           as far as it really stretches (stretch_blend.hpp), rigid elsewhere;
//           Sigma' = F Sigma F^T with F = R_blend sum_i w_i S~_i, SH rotated by R_blend
// rigid and affine use w_i = (1 - d_i / d_max)^2 normalised, d_max the distance
// to the (k+1)-th nearest node: smooth, and zero as a node leaves the k nearest.
// SH bands 1..3 are rotated by each Gaussian's blended rotation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "core/gaussian_scene.hpp"
#include "deform/node_graph.hpp"

namespace arapgs {

class KnnIndex;

enum class InterpolationMode { Paper, Rigid, Affine, Adaptive };

// What an apply writes: the means only; the pose (means, rotations, log-scales; SH left as
// they are, for live previews); or the pose and the rotated SH.
enum class ApplyPart { Positions, Pose, All };

// A node's motion after a solve.
struct NodeMotion {
  Eigen::Vector3d rest = Eigen::Vector3d::Zero();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // R_i
  Eigen::Quaterniond quaternion = Eigen::Quaterniond::Identity();
  Eigen::Matrix3d linear = Eigen::Matrix3d::Identity();    // F_i (affine mode), R_i S~_i (adaptive), else R_i
  Eigen::Matrix3d stretch = Eigen::Matrix3d::Identity();   // S~_i (adaptive mode)
  bool stretched = false;                                  // adaptive: S~_i is not the identity
};

// Each bound Gaussian's nodes and weights, computed once per edit.
struct GaussianBinding {
  int k = 0;
  std::vector<int64_t> gaussians;  // scene indices, ascending
  Array<int32_t> nodes;            // gaussians.size() x k
  Array<float> weights;            // gaussians.size() x k, each row sums to 1
};

// Finds each Gaussian's k nearest nodes and their weights for `mode`.
GaussianBinding bind_gaussians(const GaussianScene& scene, std::vector<int64_t> gaussians, const KnnIndex& node_index,
                               const Vec3List& node_rest, int k, InterpolationMode mode, double temperature);

// Writes `part` of the moved Gaussians of `binding` into `out` (which may be `rest`
// itself); `displacement` (scene count, optional) receives |p' - p|.
void interpolate_gaussians(const GaussianBinding& binding, const std::vector<NodeMotion>& nodes,
                           InterpolationMode mode, const GaussianScene& rest, GaussianScene& out, ApplyPart part,
                           float* displacement);

// Moves n arbitrary points (n x 3, row-major) as a Gaussian at each place would move: its k
// nearest nodes, the weights of `mode` and the same blend of the node motions (positions only).
// A point with follows[i] == 0 keeps its place (follows may be null: every point follows).
// Lets a mesh, a camera or any point set follow a splat edit.
void interpolate_points(const double* points, int64_t n, const uint8_t* follows, const KnnIndex& node_index,
                        const std::vector<NodeMotion>& nodes, int k, InterpolationMode mode, double temperature,
                        double* out);

}  // namespace arapgs
