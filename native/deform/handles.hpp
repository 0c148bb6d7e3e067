// Drag handles and anchors, and which ARAP nodes each one constrains.
//
// A handle constrains every node within `radius` of its `center`, all moved by
// the handle's own transform T(p) = c + t + R diag(s) (p - c): translation t,
// rotation R about the centre, optional scale s. An anchor is a handle with
// T = identity. One constrained node per handle would make spikes; a ball of
// nodes moves a region rigidly.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "deform/node_graph.hpp"

namespace arapgs {

struct Handle {
  enum class Kind { Anchor, Drag };
  Kind kind = Kind::Drag;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0;
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();
  // The rotation as the recipe gave it (a unit quaternion) and as the matrix it acts by;
  // a recipe written back spells out the quaternion, so reading it again gives the same matrix.
  Eigen::Quaterniond quaternion = Eigen::Quaterniond::Identity();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();

  // The handle's linear part R diag(s) (identity for anchors).
  Eigen::Matrix3d linear() const;
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const;
  // Same kind, centre and radius: the same nodes are constrained.
  bool same_support(const Handle& other) const;
};

struct ConstraintSet {
  std::vector<int> nodes;            // constrained nodes, ascending
  std::vector<int> handle_of;        // per constrained node: the handle that moves it (-1: pinned piece)
  std::vector<int> nodes_per_handle; // per handle
  int pinned_pieces = 0;             // unconstrained graph pieces fixed in place
  int pinned_nodes = 0;
  int following_pieces = 0;          // unconstrained pieces moved with the nearest handle
  std::vector<std::string> warnings;
};

enum class FreePieces {
  Pin,     // a graph piece with no constrained node keeps its rest pose
  Follow,  // it moves rigidly with the handle nearest to it
};

// Assigns nodes to handles (a node inside several balls goes to the handle
// whose centre is nearest relative to its radius; a handle whose ball holds no
// node takes the node nearest its centre) and then fixes every graph piece
// that would otherwise be undetermined.
ConstraintSet assign_constraints(const Vec3List& node_rest, const NodeGraph& graph,
                                 const std::vector<Handle>& handles, FreePieces free_pieces);

// Target positions of the constrained nodes, in the order of `c.nodes`.
// Nodes of pinned pieces (handle_of == -1) stay at rest.
Vec3List constraint_targets(const ConstraintSet& c, const Vec3List& node_rest, const std::vector<Handle>& handles);

}  // namespace arapgs
