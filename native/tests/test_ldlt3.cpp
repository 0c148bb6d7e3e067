// The 3-column LDL^T solve against Eigen's own solve.
#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>
#include <random>

#include "deform/ldlt3.hpp"

namespace {

Eigen::SparseMatrix<double> random_laplacian_plus_diagonal(int n, int degree, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::uniform_real_distribution<double> weight(0.1, 2.0);
  std::vector<Eigen::Triplet<double>> t;
  std::vector<double> diag(n, 0.5);  // a positive shift keeps it definite
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < degree; ++k) {
      const int j = pick(rng);
      if (j == i) continue;
      const double w = weight(rng);
      t.emplace_back(i, j, -w);
      t.emplace_back(j, i, -w);
      diag[i] += w;
      diag[j] += w;
    }
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, diag[i]);
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

TEST(Ldlt3, SolvesThreeColumnsLikeEigen) {
  const int n = 500;
  const Eigen::SparseMatrix<double> A = random_laplacian_plus_diagonal(n, 6, 1);
  arapgs::Ldlt3 f;
  ASSERT_TRUE(f.factorize(A));
  Eigen::MatrixXd B = Eigen::MatrixXd::Random(n, 3);
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> Brow = B, X(n, 3);
  f.solve(Brow.data(), X.data());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ref(A);
  const Eigen::MatrixXd Xref = ref.solve(B);
  EXPECT_LT((Eigen::MatrixXd(X) - Xref).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((A * Eigen::MatrixXd(X) - B).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Ldlt3, SolvesInPlace) {
  const Eigen::SparseMatrix<double> A = random_laplacian_plus_diagonal(200, 4, 2);
  arapgs::Ldlt3 f;
  ASSERT_TRUE(f.factorize(A));
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> B = Eigen::MatrixXd::Random(200, 3), X = B;
  f.solve(X.data(), X.data());
  EXPECT_LT((A * Eigen::MatrixXd(X) - Eigen::MatrixXd(B)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Ldlt3, RejectsIndefiniteMatrices) {
  Eigen::SparseMatrix<double> A(2, 2);
  A.insert(0, 0) = 1;
  A.insert(1, 1) = -1;
  arapgs::Ldlt3 f;
  EXPECT_FALSE(f.factorize(A));
}

}  // namespace
