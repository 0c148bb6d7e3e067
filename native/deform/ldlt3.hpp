// A sparse LDL^T factorisation of a symmetric positive definite matrix, with
// a solve for three right-hand sides at once (the x, y, z columns of the ARAP
// global step): the factor is streamed once per solve instead of three times.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "core/array.hpp"

namespace arapgs {

class Ldlt3 {
 public:
  // Factorises A (symmetric; lower triangle used) with AMD ordering.
  // Returns false if A is not positive definite.
  bool factorize(const Eigen::SparseMatrix<double>& A);

  int size() const { return n_; }
  int64_t factor_nonzeros() const { return static_cast<int64_t>(values_.size()); }

  // Solves A X = B for B, X of n x 3 (row-major, AoS). X may alias B. No allocation.
  void solve(const double* B, double* X) const;

 private:
  int n_ = 0;
  std::vector<int> perm_;         // (P b)[perm_[i]] = b[i]
  std::vector<int> col_start_;    // strictly lower unit factor L, CSC
  std::vector<int> row_index_;
  std::vector<double> values_;
  std::vector<double> inv_diag_;
  mutable Array<double> work_;    // n x 3
};

}  // namespace arapgs
