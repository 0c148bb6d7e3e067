#include "deform/arap_solver.hpp"

#include <Eigen/SparseCore>
#include <chrono>
#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace arapgs {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

ArapSolver::ArapSolver(Vec3List rest, NodeGraph graph) : rest_(std::move(rest)), graph_(std::move(graph)) {
  const int n = node_count();
  if (graph_.node_count != n)
    throw InputError("ARAP: graph has " + std::to_string(graph_.node_count) + " nodes but " + std::to_string(n) +
                     " rest positions were given");
  for (int i = 0; i < n; ++i)
    if (!rest_[i].allFinite()) throw InputError("ARAP: rest position of node " + std::to_string(i) + " is not finite");
  weighted_rest_edges_.resize(graph_.neighbors.size());
  weighted_edge_sums_.assign(n, Eigen::Vector3d::Zero());
  for (int i = 0; i < n; ++i)
    for (int e = graph_.offsets[i]; e < graph_.offsets[i + 1]; ++e) {
      weighted_rest_edges_[e] = graph_.weights[e] * (rest_[i] - rest_[graph_.neighbors[e]]);
      weighted_edge_sums_[i] += weighted_rest_edges_[e];
    }
  current_ = rest_;
  rotations_.assign(n, Eigen::Matrix3d::Identity());
  quaternions_.assign(n, Eigen::Quaterniond::Identity());
  node_energy_.assign(n, 0.0);
  free_index_.assign(n, 0);
  for (int i = 0; i < n; ++i) free_nodes_.push_back(i);
}

bool ArapSolver::set_fixed(const std::vector<int>& fixed_nodes) {
  const int n = node_count();
  std::vector<int> index(n, 0);
  for (int f : fixed_nodes) {
    if (f < 0 || f >= n) throw InputError("ARAP: fixed node " + std::to_string(f) + " is outside 0.." + std::to_string(n - 1));
    if (index[f] < 0) throw InputError("ARAP: node " + std::to_string(f) + " is fixed twice");
    index[f] = -1;
  }
  if (fixed_nodes == fixed_nodes_ && !free_nodes_.empty() && factor_.size() == int(free_nodes_.size())) return false;
  fixed_nodes_ = fixed_nodes;
  free_nodes_.clear();
  for (int i = 0; i < n; ++i)
    if (index[i] == 0) {
      index[i] = static_cast<int>(free_nodes_.size());
      free_nodes_.push_back(i);
    }
  free_index_ = index;
  check_every_component_fixed();
  factorize_free_block();
  rhs_.assign(free_nodes_.size() * 3, 0.0);
  return true;
}

void ArapSolver::check_every_component_fixed() const {
  const GraphComponents c = connected_components(graph_);
  std::vector<char> has_fixed(c.count, 0);
  for (int f : fixed_nodes_) has_fixed[c.label[f]] = 1;
  for (int i = 0; i < node_count(); ++i)
    if (!has_fixed[c.label[i]])
      throw SolverError("ARAP: a connected piece of " + std::to_string(c.size[c.label[i]]) +
                        " nodes (containing node " + std::to_string(i) +
                        ") has no fixed node, so its position is undetermined; add an anchor or a handle in it");
}

void ArapSolver::factorize_free_block() {
  const auto t0 = std::chrono::steady_clock::now();
  const int m = static_cast<int>(free_nodes_.size());
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(graph_.neighbors.size() / 2 + m);
  for (int r = 0; r < m; ++r) {
    const int i = free_nodes_[r];
    double diag = 0;
    for (int e = graph_.offsets[i]; e < graph_.offsets[i + 1]; ++e) {
      diag += graph_.weights[e];
      const int c = free_index_[graph_.neighbors[e]];
      if (c > r) triplets.emplace_back(c, r, -graph_.weights[e]);  // lower triangle
    }
    triplets.emplace_back(r, r, diag);
  }
  if (m > 0) {
    Eigen::SparseMatrix<double> L(m, m);
    L.setFromTriplets(triplets.begin(), triplets.end());
    if (!factor_.factorize(L))
      throw SolverError("ARAP: the free block of the graph Laplacian is not positive definite; "
                        "check for pieces of the graph without a fixed node");
  } else {
    factor_ = Ldlt3();
  }
  factor_seconds_ = seconds_since(t0);
}

void ArapSolver::place_fixed(const Vec3List& targets) {
  if (targets.size() != fixed_nodes_.size())
    throw InputError("ARAP: " + std::to_string(targets.size()) + " targets for " +
                     std::to_string(fixed_nodes_.size()) + " fixed nodes");
  for (size_t k = 0; k < targets.size(); ++k) {
    if (!targets[k].allFinite()) throw InputError("ARAP: target " + std::to_string(k) + " is not finite");
    current_[fixed_nodes_[k]] = targets[k];
  }
}

// Harmonic interpolation of the displacements: L_ff d_f = -L_fc d_c.
void ArapSolver::initialise_harmonic() {
  const int m = static_cast<int>(free_nodes_.size());
  if (m == 0) return;
#pragma omp parallel for schedule(static)
  for (int r = 0; r < m; ++r) {
    const int i = free_nodes_[r];
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (int e = graph_.offsets[i]; e < graph_.offsets[i + 1]; ++e) {
      const int j = graph_.neighbors[e];
      if (free_index_[j] < 0) b += graph_.weights[e] * (current_[j] - rest_[j]);
    }
    rhs_[3 * r] = b.x(); rhs_[3 * r + 1] = b.y(); rhs_[3 * r + 2] = b.z();
  }
  factor_.solve(rhs_.data(), rhs_.data());
  for (int r = 0; r < m; ++r) {
    const int i = free_nodes_[r];
    current_[i] = rest_[i] + Eigen::Vector3d(rhs_[3 * r], rhs_[3 * r + 1], rhs_[3 * r + 2]);
  }
}

void ArapSolver::local_step(RotationFit fit) {
  const int n = node_count();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (int e = graph_.offsets[i]; e < graph_.offsets[i + 1]; ++e)
      S.noalias() += weighted_rest_edges_[e] * (current_[i] - current_[graph_.neighbors[e]]).transpose();
    if (fit == RotationFit::Svd) {
      rotations_[i] = fit_rotation_svd(S);
      quaternions_[i] = Eigen::Quaterniond(rotations_[i]);
    } else {
      fit_rotation_iterative(S, quaternions_[i]);
      rotations_[i] = quaternions_[i].toRotationMatrix();
    }
  }
}

void ArapSolver::global_step() {
  const int m = static_cast<int>(free_nodes_.size());
  if (m == 0) return;
#pragma omp parallel for schedule(static)
  for (int r = 0; r < m; ++r) {
    const int i = free_nodes_[r];
    Eigen::Vector3d b = 0.5 * (rotations_[i] * weighted_edge_sums_[i]);
    for (int e = graph_.offsets[i]; e < graph_.offsets[i + 1]; ++e) {
      const int j = graph_.neighbors[e];
      b.noalias() += 0.5 * (rotations_[j] * weighted_rest_edges_[e]);
      if (free_index_[j] < 0) b += graph_.weights[e] * current_[j];
    }
    rhs_[3 * r] = b.x(); rhs_[3 * r + 1] = b.y(); rhs_[3 * r + 2] = b.z();
  }
  factor_.solve(rhs_.data(), rhs_.data());
  for (int r = 0; r < m; ++r)
    current_[free_nodes_[r]] = Eigen::Vector3d(rhs_[3 * r], rhs_[3 * r + 1], rhs_[3 * r + 2]);
}

double ArapSolver::node_energy(int i, const Vec3List& p, const Eigen::Matrix3d& R) const {
  double sum = 0;
  for (int e = graph_.offsets[i]; e < graph_.offsets[i + 1]; ++e) {
    const int j = graph_.neighbors[e];
    const double w = graph_.weights[e];
    sum += w * ((p[i] - p[j]) - R * (rest_[i] - rest_[j])).squaredNorm();
  }
  return sum;
}

double ArapSolver::energy() const {
  const int n = node_count();
  std::vector<double>& per_node = const_cast<std::vector<double>&>(node_energy_);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) per_node[i] = node_energy(i, current_, rotations_[i]);
  double total = 0;  // serial sum: the same bits for any thread count
  for (int i = 0; i < n; ++i) total += per_node[i];
  return total;
}

double ArapSolver::energy_of(const Vec3List& p) const {
  const int n = node_count();
  if (static_cast<int>(p.size()) != n)
    throw InputError("ARAP energy: " + std::to_string(p.size()) + " positions for " + std::to_string(n) + " nodes");
  std::vector<double> per_node(n);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (int e = graph_.offsets[i]; e < graph_.offsets[i + 1]; ++e)
      S.noalias() += weighted_rest_edges_[e] * (p[i] - p[graph_.neighbors[e]]).transpose();
    per_node[i] = node_energy(i, p, fit_rotation_svd(S));
  }
  double total = 0;
  for (int i = 0; i < n; ++i) total += per_node[i];
  return total;
}

ArapSolveStats ArapSolver::solve(const Vec3List& targets, const ArapOptions& options, ArapStart start) {
  if (options.max_iterations < 0)
    throw InputError("ARAP: iterations must be >= 0, got " + std::to_string(options.max_iterations));
  const auto t0 = std::chrono::steady_clock::now();
  if (start != ArapStart::Current) {
    current_ = rest_;
    rotations_.assign(node_count(), Eigen::Matrix3d::Identity());
    quaternions_.assign(node_count(), Eigen::Quaterniond::Identity());
  }
  place_fixed(targets);
  if (start == ArapStart::Harmonic) initialise_harmonic();
  ArapSolveStats stats;
  local_step(options.rotation_fit);
  stats.initial_energy = energy();
  double previous = stats.initial_energy;
  for (int it = 0; it < options.max_iterations; ++it) {
    if (it > 0) local_step(options.rotation_fit);
    global_step();
    const double e = energy();
    stats.energy.push_back(e);
    stats.iterations = it + 1;
    if (options.on_iteration && options.on_iteration(it + 1, e)) throw Cancelled();
    // Zero energy is exact rigidity; otherwise stop on a small relative decrease.
    if (e <= 1e-300 || previous - e <= options.tolerance * previous) {
      stats.converged = true;
      break;
    }
    previous = e;
  }
  stats.seconds = seconds_since(t0);
  return stats;
}

}  // namespace arapgs
