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
  rest_edges_.resize(graph_.neighbors.size());
  weighted_edge_sums_.assign(n, Eigen::Vector3d::Zero());
  for (int i = 0; i < n; ++i)
    for (int e = graph_.offsets[i]; e < graph_.offsets[i + 1]; ++e) {
      rest_edges_[e] = rest_[i] - rest_[graph_.neighbors[e]];
      weighted_rest_edges_[e] = graph_.weights[e] * rest_edges_[e];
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

// The rigid motion that best maps the fixed nodes onto their targets (Kabsch),
// plus the harmonic interpolation of what it leaves over:
// p' = T(p) + d, L_ff d_f = -L_fc d_c, d_c = target - T(p_c).
// When every target follows one rigid motion this is that motion exactly.
void ArapSolver::initialise_harmonic() {
  const int m = static_cast<int>(free_nodes_.size());
  Eigen::Vector3d c_rest = Eigen::Vector3d::Zero(), c_target = Eigen::Vector3d::Zero();
  for (int f : fixed_nodes_) {
    c_rest += rest_[f];
    c_target += current_[f];
  }
  c_rest /= double(fixed_nodes_.size());
  c_target /= double(fixed_nodes_.size());
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int f : fixed_nodes_) H.noalias() += (rest_[f] - c_rest) * (current_[f] - c_target).transpose();
  const Eigen::Matrix3d R = fit_rotation_svd(H);
  const Eigen::Quaterniond q(R);
  auto rigid = [&](const Eigen::Vector3d& p) { return Eigen::Vector3d(R * (p - c_rest) + c_target); };
  rotations_.assign(node_count(), R);
  quaternions_.assign(node_count(), q);
  if (m == 0) return;
#pragma omp parallel for schedule(static)
  for (int r = 0; r < m; ++r) {
    const int i = free_nodes_[r];
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (int e = graph_.offsets[i]; e < graph_.offsets[i + 1]; ++e) {
      const int j = graph_.neighbors[e];
      if (free_index_[j] < 0) b += graph_.weights[e] * (current_[j] - rigid(rest_[j]));
    }
    rhs_[3 * r] = b.x(); rhs_[3 * r + 1] = b.y(); rhs_[3 * r + 2] = b.z();
  }
  factor_.solve(rhs_.data(), rhs_.data());
  for (int r = 0; r < m; ++r) {
    const int i = free_nodes_[r];
    current_[i] = rigid(rest_[i]) + Eigen::Vector3d(rhs_[3 * r], rhs_[3 * r + 1], rhs_[3 * r + 2]);
  }
}

// Fits every R_i to the current positions. With `energy_of_previous`, also
// stores each node's energy for the rotations it had before (so the energy of
// the last global step costs no extra pass). The iterative fit is warm-started
// and kept only where it does not lose to the previous rotation, so E never rises.
void ArapSolver::local_step(RotationFit fit, bool energy_of_previous) {
  const int n = node_count();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    // Plain scalar accumulators: 3x3 Eigen temporaries per edge cost twice as much here.
    double s00 = 0, s01 = 0, s02 = 0, s10 = 0, s11 = 0, s12 = 0, s20 = 0, s21 = 0, s22 = 0;
    double e_prev = 0;
    const Eigen::Matrix3d& R_prev = rotations_[i];
    const double* pi = current_[i].data();
    for (int e = graph_.offsets[i]; e < graph_.offsets[i + 1]; ++e) {
      const double* pj = current_[graph_.neighbors[e]].data();
      const double d0 = pi[0] - pj[0], d1 = pi[1] - pj[1], d2 = pi[2] - pj[2];
      const double* we = weighted_rest_edges_[e].data();
      s00 += we[0] * d0; s01 += we[0] * d1; s02 += we[0] * d2;
      s10 += we[1] * d0; s11 += we[1] * d1; s12 += we[1] * d2;
      s20 += we[2] * d0; s21 += we[2] * d1; s22 += we[2] * d2;
      if (energy_of_previous) {
        const double* r = rest_edges_[e].data();
        const double r0 = d0 - (R_prev(0, 0) * r[0] + R_prev(0, 1) * r[1] + R_prev(0, 2) * r[2]);
        const double r1 = d1 - (R_prev(1, 0) * r[0] + R_prev(1, 1) * r[1] + R_prev(1, 2) * r[2]);
        const double r2 = d2 - (R_prev(2, 0) * r[0] + R_prev(2, 1) * r[1] + R_prev(2, 2) * r[2]);
        e_prev += graph_.weights[e] * (r0 * r0 + r1 * r1 + r2 * r2);
      }
    }
    Eigen::Matrix3d S;
    S << s00, s01, s02, s10, s11, s12, s20, s21, s22;
    if (energy_of_previous) node_energy_[i] = e_prev;
    if (fit == RotationFit::Svd) {
      rotations_[i] = fit_rotation_svd(S);
      quaternions_[i] = Eigen::Quaterniond(rotations_[i]);
    } else {
      // tr(R S) is what the fit maximises: E_i = const - 2 tr(R S).
      Eigen::Quaterniond q = quaternions_[i];
      fit_rotation_iterative(S, q, kIterativeFitSteps, 1e-10);
      const Eigen::Matrix3d R = q.toRotationMatrix();
      if ((R * S).trace() >= (R_prev * S).trace()) {
        rotations_[i] = R;
        quaternions_[i] = q;
      }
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
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) node_energy_[i] = node_energy(i, current_, rotations_[i]);
  return summed_node_energy();
}

double ArapSolver::summed_node_energy() const {
  double total = 0;  // serial sum: the same bits for any thread count
  for (double e : node_energy_) total += e;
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
  local_step(options.rotation_fit, false);
  stats.initial_energy = energy();
  double previous = stats.initial_energy;
  for (int it = 0; it < options.max_iterations; ++it) {
    global_step();
    // Refit the rotations to the new positions; the pass also yields E(p'_it, R_it).
    local_step(options.rotation_fit, true);
    const double e = summed_node_energy();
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
