// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/sensitivity/partly_nonnegative_least_squares.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace pilqr {
namespace {

// The minimum-norm least-squares solution on the passive columns (zero elsewhere).
Vector passiveSolution(const Matrix& A, const Vector& b, const std::vector<char>& passive, double rcond, int& rank) {
  std::vector<int> columns;
  for (int j = 0; j < A.cols(); ++j)
    if (passive[j]) columns.push_back(j);
  Vector x = Vector::Zero(A.cols());
  rank = 0;
  if (columns.empty()) return x;
  Matrix sub(A.rows(), static_cast<Eigen::Index>(columns.size()));
  for (std::size_t c = 0; c < columns.size(); ++c) sub.col(c) = A.col(columns[c]);
  Eigen::BDCSVD<Matrix> svd(sub, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Vector& sigma = svd.singularValues();
  const double top = sigma.size() ? sigma(0) : 0.0;
  Vector y = Vector::Zero(sub.cols());
  for (int s = 0; s < sigma.size(); ++s) {
    if (!(top > 0.0) || !(sigma(s) > rcond * top)) continue;
    ++rank;
    y += svd.matrixV().col(s) * (svd.matrixU().col(s).dot(b) / sigma(s));
  }
  for (std::size_t c = 0; c < columns.size(); ++c) x(columns[c]) = y(c);
  return x;
}

}  // namespace

PartlyNonnegativeSolution partlyNonnegativeLeastSquares(const Matrix& A, const Vector& b, int free_count,
                                                        double rcond) {
  const int n = static_cast<int>(A.cols());
  if (b.size() != A.rows() || free_count < 0 || free_count > n)
    throw std::invalid_argument("partlyNonnegativeLeastSquares: inconsistent sizes");
  PartlyNonnegativeSolution out;
  std::vector<char> passive(n, 0);
  for (int j = 0; j < free_count; ++j) passive[j] = 1;
  // A feasible start: the free unknowns' solution with every nonnegative one at zero.
  out.x = passiveSolution(A, b, passive, rcond, out.rank);
  ++out.iterations;
  if (free_count == n) {
    out.converged = true;
    return out;
  }
  // Those the unconstrained solution makes positive enter at once (most of
  // them stay, which saves one outer iteration each); the inner loop below
  // restores feasibility for the others.
  std::vector<char> all(n, 1);
  int ignored = 0;
  const Vector unconstrained = passiveSolution(A, b, all, rcond, ignored);
  ++out.iterations;
  for (int j = free_count; j < n; ++j) passive[j] = unconstrained(j) > 0.0;
  const double scale = std::max(1.0, (A.transpose() * b).cwiseAbs().maxCoeff());
  const int cap = 3 * n + 10;
  for (int outer = 0; outer < cap; ++outer) {
    // Inner loop: the passive solution, moved back towards the feasible x
    // until no nonnegative unknown is below zero; those that reach zero leave.
    for (int inner = 0; inner <= n; ++inner) {
      const Vector z = passiveSolution(A, b, passive, rcond, out.rank);
      ++out.iterations;
      double alpha = 1.0;
      for (int j = free_count; j < n; ++j)
        if (passive[j] && z(j) <= 0.0) alpha = std::min(alpha, out.x(j) / std::max(out.x(j) - z(j), 1e-300));
      out.x += alpha * (z - out.x);
      if (alpha >= 1.0) break;
      for (int j = free_count; j < n; ++j)
        if (passive[j] && out.x(j) <= 1e-14 * scale) {
          passive[j] = 0;
          out.x(j) = 0.0;
        }
    }
    for (int j = free_count; j < n; ++j) out.x(j) = std::max(out.x(j), 0.0);
    // Dual conditions: no zero unknown whose increase would lower the residual.
    const Vector w = A.transpose() * (b - A * out.x);
    int best = -1;
    for (int j = free_count; j < n; ++j)
      if (!passive[j] && w(j) > 1e-11 * scale && (best < 0 || w(j) > w(best))) best = j;
    if (best < 0) {
      out.converged = true;
      break;
    }
    passive[best] = 1;
  }
  out.passive = 0;
  for (int j = free_count; j < n; ++j) out.passive += passive[j];
  return out;
}

}  // namespace pilqr
