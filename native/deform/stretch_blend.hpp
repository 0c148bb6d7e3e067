// The adaptive interpolation's node motions: each node keeps its ARAP rotation R_i and takes the
// stretch of its least-squares linear map F_i (node_affine) only as far as the solved deformation
// really stretches or compresses there.
//
//   S_i      = sym(R_i^T F_i)                     the node's stretch, in rest coordinates, then
//              averaged over its graph neighbours `passes` times (F_i fits a few edges and
//              is noisy from node to node; that noise, carried into positions, roughens the
//              surface at the scale of the Gaussians where the rigid blend is smooth)
//   s_i      = max_k |log lambda_k(S_i)|          how far it is from a rotation (0: rigid)
//   alpha_i  = smoothstep((s_i - low) / (high - low))
//   S~_i     = I + alpha_i (S_i - I),  linear_i = R_i S~_i
//
// So a node of a bend's or twist's rigid-looking part (s_i below `low`) moves exactly as in the
// rigid mode, a node of a real stretch exactly as in the affine mode, and nodes in between blend
// smoothly. A Gaussian's covariance takes F = R_blend (sum_i w_i S~_i): the rigid mode's rotation
// (which also turns its SH) times the blended stretch, so stretching never rotates colour.
#pragma once

#include <vector>

#include "deform/interpolation.hpp"
#include "deform/node_graph.hpp"

namespace arapgs {

// Where the blend starts (s_i = low: rigid) and ends (s_i = high: affine), in |log singular value|.
struct StretchRange {
  double low = 0.05;   // 5 %: below it, ARAP's residual strain, not an edit's stretch
  double high = 0.15;  // 16 %
  int passes = 20;     // neighbour averages of S_i (about 3 graph edges of reach)
};

// How far a symmetric 3x3 stretch is from the identity: the largest |log| of its eigenvalues
// (eigenvalues <= 0, a fold, count as infinitely far).
double stretch_amount(const Eigen::Matrix3d& S);

// Rewrites motions[i].linear (F_i on entry, from NodeAffineFit) as R_i S~_i and sets
// motions[i].stretch = S~_i (the identity, and linear = R_i exactly, where alpha_i = 0).
void adapt_node_stretch(std::vector<NodeMotion>& motions, const NodeGraph& graph, const StretchRange& range);

}  // namespace arapgs
