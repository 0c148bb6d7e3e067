#include "deform/handles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/errors.hpp"

namespace arapgs {

Eigen::Matrix3d Handle::linear() const {
  if (kind == Kind::Anchor) return Eigen::Matrix3d::Identity();
  return rotation * scale.asDiagonal();
}

Eigen::Vector3d Handle::apply(const Eigen::Vector3d& p) const {
  if (kind == Kind::Anchor) return p;
  return center + translate + linear() * (p - center);
}

bool Handle::same_support(const Handle& o) const {
  return kind == o.kind && center == o.center && radius == o.radius;
}

namespace {

// Node -> handle by ball membership; -1 for nodes outside every ball.
std::vector<int> nodes_in_balls(const Vec3List& nodes, const std::vector<Handle>& handles,
                                std::vector<std::string>& warnings) {
  std::vector<int> owner(nodes.size(), -1);
  std::vector<double> best(nodes.size(), std::numeric_limits<double>::infinity());
  for (size_t h = 0; h < handles.size(); ++h) {
    const Handle& H = handles[h];
    const double r2 = H.radius * H.radius;
    size_t count = 0;
    for (size_t i = 0; i < nodes.size(); ++i) {
      const double d2 = (nodes[i] - H.center).squaredNorm();
      if (d2 > r2) continue;
      ++count;
      const double rel = H.radius > 0 ? std::sqrt(d2) / H.radius : 0.0;
      if (rel < best[i]) {
        best[i] = rel;
        owner[i] = static_cast<int>(h);
      }
    }
    if (count == 0) {
      // An empty ball still has to hold its part of the scene: take the nearest node.
      size_t nearest = 0;
      double nd = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < nodes.size(); ++i) {
        const double d2 = (nodes[i] - H.center).squaredNorm();
        if (d2 < nd) { nd = d2; nearest = i; }
      }
      owner[nearest] = static_cast<int>(h);
      best[nearest] = 0;
      warnings.push_back("handle " + std::to_string(h) + " (radius " + std::to_string(H.radius) +
                         ") contains no node; it constrains the nearest node, at distance " +
                         std::to_string(std::sqrt(nd)));
    }
  }
  return owner;
}

// The handle nearest (surface of its ball) to any node of a piece.
int nearest_handle(const Vec3List& nodes, const std::vector<int>& piece_nodes, const std::vector<Handle>& handles) {
  int best_h = -1;
  double best = std::numeric_limits<double>::infinity();
  for (int i : piece_nodes)
    for (size_t h = 0; h < handles.size(); ++h) {
      const double d = (nodes[i] - handles[h].center).norm() - handles[h].radius;
      if (d < best) { best = d; best_h = static_cast<int>(h); }
    }
  return best_h;
}

}  // namespace

ConstraintSet assign_constraints(const Vec3List& node_rest, const NodeGraph& graph, const std::vector<Handle>& handles,
                                 FreePieces free_pieces) {
  for (size_t h = 0; h < handles.size(); ++h) {
    const Handle& H = handles[h];
    if (!H.center.allFinite() || !std::isfinite(H.radius) || H.radius < 0)
      throw InputError("handles[" + std::to_string(h) + "]: centre must be finite and radius >= 0");
  }
  ConstraintSet c;
  std::vector<int> owner = nodes_in_balls(node_rest, handles, c.warnings);
  const GraphComponents comps = connected_components(graph);
  std::vector<char> constrained(comps.count, 0);
  for (size_t i = 0; i < owner.size(); ++i)
    if (owner[i] >= 0) constrained[comps.label[i]] = 1;
  std::vector<std::vector<int>> members(comps.count);
  for (size_t i = 0; i < owner.size(); ++i)
    if (!constrained[comps.label[i]]) members[comps.label[i]].push_back(static_cast<int>(i));
  for (int p = 0; p < comps.count; ++p) {
    if (constrained[p]) continue;
    const int h = (free_pieces == FreePieces::Follow && !handles.empty())
                      ? nearest_handle(node_rest, members[p], handles) : -1;
    for (int i : members[p]) owner[i] = h >= 0 ? h : -2;  // -2: pinned
    if (h >= 0) ++c.following_pieces;
    else { ++c.pinned_pieces; c.pinned_nodes += static_cast<int>(members[p].size()); }
  }
  if (c.pinned_pieces)
    c.warnings.push_back(std::to_string(c.pinned_pieces) + " graph piece(s) with " + std::to_string(c.pinned_nodes) +
                         " nodes have no handle; they keep their rest pose (free_pieces: \"follow\" moves them "
                         "with the nearest handle)");
  c.nodes_per_handle.assign(handles.size(), 0);
  for (size_t i = 0; i < owner.size(); ++i) {
    if (owner[i] == -1) continue;
    c.nodes.push_back(static_cast<int>(i));
    c.handle_of.push_back(owner[i] >= 0 ? owner[i] : -1);
    if (owner[i] >= 0) ++c.nodes_per_handle[owner[i]];
  }
  const bool any_anchor = std::any_of(handles.begin(), handles.end(),
                                      [](const Handle& h) { return h.kind == Handle::Kind::Anchor; });
  if (!handles.empty() && !any_anchor && c.pinned_pieces == 0)
    c.warnings.push_back("no anchor: with only drag handles the most rigid result moves everything with them");
  return c;
}

Vec3List constraint_targets(const ConstraintSet& c, const Vec3List& node_rest, const std::vector<Handle>& handles) {
  Vec3List targets(c.nodes.size());
  for (size_t k = 0; k < c.nodes.size(); ++k) {
    const Eigen::Vector3d& p = node_rest[c.nodes[k]];
    targets[k] = c.handle_of[k] >= 0 ? handles[c.handle_of[k]].apply(p) : p;
  }
  return targets;
}

}  // namespace arapgs
