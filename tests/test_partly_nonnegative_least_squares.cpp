// SPDX-License-Identifier: BSD-3-Clause
// Least squares with free and nonnegative unknowns (pilqr/sensitivity/partly_nonnegative_least_squares.hpp)
// against an independent reference: every support of the nonnegative unknowns tried, the best feasible kept.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <random>

#include "pilqr/sensitivity/partly_nonnegative_least_squares.hpp"

namespace pilqr {
namespace {

// The optimum by enumeration: for full column rank A, the solution is the unconstrained least squares on the
// free unknowns and some subset of the nonnegative ones (the others zero) that comes out nonnegative.
Vector enumeratedOptimum(const Matrix& A, const Vector& b, int free_count) {
  const int n = static_cast<int>(A.cols()), bounded = n - free_count;
  Vector best;
  double best_residual = kInf;
  for (int mask = 0; mask < (1 << bounded); ++mask) {
    std::vector<int> columns;
    for (int j = 0; j < free_count; ++j) columns.push_back(j);
    for (int j = 0; j < bounded; ++j)
      if (mask & (1 << j)) columns.push_back(free_count + j);
    Matrix sub(A.rows(), static_cast<Eigen::Index>(columns.size()));
    for (std::size_t c = 0; c < columns.size(); ++c) sub.col(c) = A.col(columns[c]);
    const Vector y = columns.empty() ? Vector() : Vector(sub.colPivHouseholderQr().solve(b));
    Vector x = Vector::Zero(n);
    bool feasible = true;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      x(columns[c]) = y(c);
      feasible = feasible && (columns[c] < free_count || y(c) >= -1e-12);
    }
    const double residual = (A * x - b).norm();
    if (feasible && residual < best_residual) {
      best_residual = residual;
      best = x;
    }
  }
  return best;
}

TEST(PartlyNonnegativeLeastSquares, MatchesEnumerationOnRandomProblems) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  int bound_somewhere = 0;
  for (int trial = 0; trial < 200; ++trial) {  // full column rank: a unique optimum
    const int rows = 10 + trial % 5, free_count = trial % 4, bounded = 1 + trial % 6;
    Matrix A(rows, free_count + bounded);
    Vector b(rows);
    for (int r = 0; r < rows; ++r) {
      b(r) = normal(rng);
      for (int c = 0; c < A.cols(); ++c) A(r, c) = normal(rng);
    }
    const PartlyNonnegativeSolution got = partlyNonnegativeLeastSquares(A, b, free_count);
    const Vector want = enumeratedOptimum(A, b, free_count);
    ASSERT_TRUE(got.converged) << "trial " << trial;
    for (int j = free_count; j < A.cols(); ++j) EXPECT_GE(got.x(j), 0.0) << "trial " << trial;
    EXPECT_NEAR((A * got.x - b).norm(), (A * want - b).norm(), 1e-10) << "trial " << trial;
    EXPECT_LT((got.x - want).norm(), 1e-8 * (1.0 + want.norm())) << "trial " << trial;
    bound_somewhere += (want.tail(bounded).array() == 0.0).any();
  }
  EXPECT_GT(bound_somewhere, 50) << "the bounds rarely bind: the test tests little";
}

TEST(PartlyNonnegativeLeastSquares, LeavesUndeterminedDirectionsAtZero) {
  // Columns 0 and 1 are the same: the minimum-norm solution splits their sum evenly; column 2 (nonnegative)
  // would need a negative value, so it stays at zero.
  Matrix A(3, 3);
  A << 1, 1, 1,
       0, 0, 1,
       1, 1, 0;
  const Vector b = Eigen::Vector3d(2.0, -1.0, 2.0);
  const PartlyNonnegativeSolution got = partlyNonnegativeLeastSquares(A, b, 2);
  EXPECT_TRUE(got.converged);
  EXPECT_NEAR(got.x(0), 1.0, 1e-12);
  EXPECT_NEAR(got.x(1), 1.0, 1e-12);
  EXPECT_EQ(got.x(2), 0.0);
  EXPECT_EQ(got.rank, 1);
}

TEST(PartlyNonnegativeLeastSquares, RefusesInconsistentSizes) {
  EXPECT_THROW(partlyNonnegativeLeastSquares(Matrix::Zero(3, 2), Vector::Zero(2), 0), std::invalid_argument);
  EXPECT_THROW(partlyNonnegativeLeastSquares(Matrix::Zero(3, 2), Vector::Zero(3), 3), std::invalid_argument);
}

}  // namespace
}  // namespace pilqr
