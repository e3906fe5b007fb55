#pragma once
// Cholesky factorization and triangular solves for the backward pass's small
// control Hessians (m = a few to a few dozen). Eigen's LLT routes its solves
// through blocked matrix kernels whose packing costs several times the
// arithmetic at these sizes; plain column loops do not. Allocation-free: the
// factor lives in a buffer sized once.
#include <cmath>

#include "pilqr/types.hpp"

namespace pilqr::detail {

class SmallCholesky {
 public:
  explicit SmallCholesky(Eigen::Index size = 0) : L_(Matrix::Zero(size, size)), inverse_diagonal_(Vector::Zero(size)) {}

  // Factors M = L L' (M symmetric; only its lower triangle is read). False
  // when M is not numerically positive definite.
  bool compute(const Matrix& M) {
    const Eigen::Index n = M.rows();
    double* L = L_.data();
    for (Eigen::Index j = 0; j < n; ++j) {
      // Column j of L from M's column j minus the columns already done.
      double* column = L + j * n;
      for (Eigen::Index i = j; i < n; ++i) column[i] = M(i, j);
      for (Eigen::Index p = 0; p < j; ++p) {
        const double* done = L + p * n;
        const double factor = done[j];
        for (Eigen::Index i = j; i < n; ++i) column[i] -= done[i] * factor;
      }
      if (!(column[j] > 0.0)) return false;  // also catches NaN
      const double pivot = std::sqrt(column[j]);
      const double inverse = 1.0 / pivot;
      column[j] = pivot;
      for (Eigen::Index i = j + 1; i < n; ++i) column[i] *= inverse;
      inverse_diagonal_[j] = inverse;
    }
    return true;
  }

  // X <- L^-1 X, column by column (X: a column-major vector or matrix).
  template <class Rhs>
  void solveLower(Rhs& X) const {
    const Eigen::Index n = L_.rows();
    const double* L = L_.data();
    for (Eigen::Index c = 0; c < X.cols(); ++c) {
      double* __restrict x = X.data() + c * X.outerStride();
      for (Eigen::Index i = 0; i < n; ++i) {
        const double xi = x[i] * inverse_diagonal_[i];
        x[i] = xi;
        const double* __restrict column = L + i * n;
        for (Eigen::Index r = i + 1; r < n; ++r) x[r] -= column[r] * xi;
      }
    }
  }

  // X <- L'^-1 X.
  template <class Rhs>
  void solveUpper(Rhs& X) const {
    const Eigen::Index n = L_.rows();
    const double* L = L_.data();
    for (Eigen::Index c = 0; c < X.cols(); ++c) {
      double* __restrict x = X.data() + c * X.outerStride();
      for (Eigen::Index i = n - 1; i >= 0; --i) {
        const double* __restrict column = L + i * n;
        double value = x[i];
        for (Eigen::Index r = i + 1; r < n; ++r) value -= column[r] * x[r];
        x[i] = value * inverse_diagonal_[i];
      }
    }
  }

  // X <- M^-1 X.
  template <class Rhs>
  void solve(Rhs& X) const {
    solveLower(X);
    solveUpper(X);
  }

 private:
  Matrix L_;  // lower triangle used
  Vector inverse_diagonal_;
};

}  // namespace pilqr::detail
