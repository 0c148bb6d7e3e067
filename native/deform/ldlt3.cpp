#include "deform/ldlt3.hpp"

#include <Eigen/SparseCholesky>

namespace arapgs {

bool Ldlt3::factorize(const Eigen::SparseMatrix<double>& A) {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;
  ldlt.compute(A);
  if (ldlt.info() != Eigen::Success) return false;
  n_ = static_cast<int>(A.rows());
  const auto& L = ldlt.matrixL().nestedExpression();  // strictly lower part; unit diagonal implied
  col_start_.assign(L.outerIndexPtr(), L.outerIndexPtr() + n_ + 1);
  row_index_.assign(L.innerIndexPtr(), L.innerIndexPtr() + L.nonZeros());
  values_.assign(L.valuePtr(), L.valuePtr() + L.nonZeros());
  inv_diag_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    const double d = ldlt.vectorD()[i];
    if (!(d > 0)) return false;
    inv_diag_[i] = 1.0 / d;
  }
  perm_.assign(ldlt.permutationP().indices().data(), ldlt.permutationP().indices().data() + n_);
  work_.resize(static_cast<size_t>(n_) * 3);
  return true;
}

void Ldlt3::solve(const double* B, double* X) const {
  double* y = work_.data();
  for (int i = 0; i < n_; ++i) {
    const int p = perm_[i];
    y[3 * p] = B[3 * i];
    y[3 * p + 1] = B[3 * i + 1];
    y[3 * p + 2] = B[3 * i + 2];
  }
  // L y = P b, column by column.
  for (int j = 0; j < n_; ++j) {
    const double a = y[3 * j], b = y[3 * j + 1], c = y[3 * j + 2];
    for (int e = col_start_[j]; e < col_start_[j + 1]; ++e) {
      const double l = values_[e];
      double* r = y + 3 * row_index_[e];
      r[0] -= l * a;
      r[1] -= l * b;
      r[2] -= l * c;
    }
  }
  for (int j = 0; j < n_; ++j) {
    y[3 * j] *= inv_diag_[j];
    y[3 * j + 1] *= inv_diag_[j];
    y[3 * j + 2] *= inv_diag_[j];
  }
  // L^T x = y, backwards: x_j -= sum_i L_ij x_i.
  for (int j = n_ - 1; j >= 0; --j) {
    double a = y[3 * j], b = y[3 * j + 1], c = y[3 * j + 2];
    for (int e = col_start_[j]; e < col_start_[j + 1]; ++e) {
      const double l = values_[e];
      const double* r = y + 3 * row_index_[e];
      a -= l * r[0];
      b -= l * r[1];
      c -= l * r[2];
    }
    y[3 * j] = a;
    y[3 * j + 1] = b;
    y[3 * j + 2] = c;
  }
  for (int i = 0; i < n_; ++i) {
    const int p = perm_[i];
    X[3 * i] = y[3 * p];
    X[3 * i + 1] = y[3 * p + 1];
    X[3 * i + 2] = y[3 * p + 2];
  }
}

}  // namespace arapgs
