// As-Rigid-As-Possible deformation of a weighted graph (Sorkine & Alexa 2007)
// with hard positional constraints.
//
//   E(p', R) = sum_i sum_{j in N(i)} w_ij |(p'_i - p'_j) - R_i (p_i - p_j)|^2
//
// Local step: R_i from the SVD (or a warm-started polar fit) of
// S_i = sum_j w_ij e_ij e'_ij^T. Global step: L p' = b with
// b_i = sum_j (w_ij / 2)(R_i + R_j)(p_i - p_j); fixed nodes are eliminated
// (moved to the right-hand side), and the free block of L is factorised once
// per set of fixed nodes, so new targets for the same nodes reuse the factor.
// Both steps minimise E exactly over their variables, so E never increases.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <vector>

#include "deform/ldlt3.hpp"
#include "deform/node_graph.hpp"
#include "deform/rotation_fit.hpp"

namespace arapgs {

struct ArapOptions {
  int max_iterations = 16;
  double tolerance = 1e-4;  // stop when the energy decreases by less than this fraction
  RotationFit rotation_fit = RotationFit::Iterative;
  // Called after every iteration with (iteration, energy); returning true cancels (throws Cancelled).
  std::function<bool(int, double)> on_iteration;
};

// Where the iterations start.
enum class ArapStart {
  Rest,      // p' = p (fixed nodes at their targets): the paper's initialisation
  Harmonic,  // p' = T(p) + d: T the rigid motion fitting the targets best, d the harmonic
             // (Laplacian) interpolation of the targets' residuals
  Current,   // the previous solution (warm start for interactive dragging)
};

struct ArapSolveStats {
  double initial_energy = 0;   // at the start, with rotations fitted to it
  std::vector<double> energy;  // after each iteration
  int iterations = 0;
  bool converged = false;      // stopped by the tolerance (or zero energy) before max_iterations
  double seconds = 0;
};

class ArapSolver {
 public:
  // rest: node positions; graph: symmetric weighted neighbourhoods on them.
  ArapSolver(Vec3List rest, NodeGraph graph);

  int node_count() const { return static_cast<int>(rest_.size()); }
  const NodeGraph& graph() const { return graph_; }
  const Vec3List& rest() const { return rest_; }

  // Fixes these nodes (distinct indices). Factorises the free block when the
  // set differs from the current one; returns whether it did. Throws
  // SolverError when a connected set of free nodes has no fixed node.
  bool set_fixed(const std::vector<int>& fixed_nodes);
  const std::vector<int>& fixed() const { return fixed_nodes_; }

  // Moves the fixed nodes to `targets` (same order as set_fixed) and iterates.
  // Afterwards the rotations are fitted to the final positions.
  ArapSolveStats solve(const Vec3List& targets, const ArapOptions& options, ArapStart start);

  const Vec3List& positions() const { return current_; }
  const std::vector<Eigen::Matrix3d>& rotations() const { return rotations_; }

  // E at the current positions and rotations.
  double energy() const;
  // E of arbitrary positions with rotations fitted to them exactly (SVD).
  double energy_of(const Vec3List& positions) const;

  double factor_seconds() const { return factor_seconds_; }
  int64_t factor_nonzeros() const { return factor_.factor_nonzeros(); }

 private:
  void check_every_component_fixed() const;
  void factorize_free_block();
  void place_fixed(const Vec3List& targets);
  void initialise_harmonic();
  void local_step(RotationFit fit, bool energy_of_previous);
  double summed_node_energy() const;
  void global_step();
  double node_energy(int i, const Vec3List& p, const Eigen::Matrix3d& R) const;

  Vec3List rest_;
  NodeGraph graph_;
  std::vector<Eigen::Vector3d> rest_edges_;           // per directed edge: p_i - p_j
  std::vector<Eigen::Vector3d> weighted_rest_edges_;  // per directed edge: w_ij (p_i - p_j)
  std::vector<Eigen::Vector3d> weighted_edge_sums_;   // per node: sum_j w_ij (p_i - p_j)

  std::vector<int> fixed_nodes_;
  std::vector<int> free_index_;  // node -> row of the free block, or -1 when fixed
  std::vector<int> free_nodes_;  // row -> node
  Ldlt3 factor_;
  double factor_seconds_ = 0;

  Vec3List current_;
  std::vector<Eigen::Matrix3d> rotations_;
  std::vector<Eigen::Quaterniond> quaternions_;  // warm starts of the iterative fit
  std::vector<double> rhs_;                      // free rows x 3
  mutable std::vector<double> node_energy_;
  static constexpr int kIterativeFitSteps = 4;  // warm-started: a few steps per ARAP iteration suffice
};

}  // namespace arapgs
