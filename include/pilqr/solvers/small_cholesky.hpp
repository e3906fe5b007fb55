#pragma once
// Cholesky factorization and triangular solves for the backward pass's
// control Hessian Q_uu. Up to kSmallSize, plain loops: Eigen's LLT routes its
// solves through blocked matrix kernels whose packing costs several times
// the arithmetic there. Larger ones use Eigen's LLT, whose vectorized
// kernels win once there is arithmetic to amortize them. Allocation-free:
// every buffer is sized once.
#include <cmath>

#include <Eigen/Cholesky>

#include "pilqr/types.hpp"

namespace pilqr::detail {

class SmallCholesky {
 public:
  static constexpr Eigen::Index kSmallSize = 12;

  explicit SmallCholesky(Eigen::Index size = 0)
      : L_(Matrix::Zero(size, size)), U_(Matrix::Zero(size, size)), inverse_diagonal_(Vector::Zero(size)),
        llt_(size), small_(size <= kSmallSize) {}

  bool small() const { return small_; }

  // Factors M = L L' (M symmetric; only its lower triangle is read). False
  // when M is not numerically positive definite.
  bool compute(const Matrix& M) {
    if (!small_) {
      llt_.compute(M);
      return llt_.info() == Eigen::Success;
    }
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
    U_ = L_.transpose();  // rows of L as contiguous columns, for the forward solve
    return true;
  }

  // X <- L^-1 X, column by column (X: a column-major vector or matrix). Both
  // solves are in dot-product form over contiguous memory: at these sizes
  // short scalar loops beat vectorized ones with their set-up cost.
  template <class Rhs>
  void solveLower(Rhs& X) const {
    if (!small_) return llt_.matrixL().solveInPlace(X);
    const Eigen::Index n = L_.rows();
    for (Eigen::Index c = 0; c < X.cols(); ++c) {
      double* x = X.data() + c * X.outerStride();
      for (Eigen::Index i = 0; i < n; ++i) {
        const double* row = U_.data() + i * n;  // L(i, 0..i-1)
        double value = x[i];
        for (Eigen::Index p = 0; p < i; ++p) value -= row[p] * x[p];
        x[i] = value * inverse_diagonal_[i];
      }
    }
  }

  // X <- L'^-1 X.
  template <class Rhs>
  void solveUpper(Rhs& X) const {
    if (!small_) return llt_.matrixU().solveInPlace(X);
    const Eigen::Index n = L_.rows();
    for (Eigen::Index c = 0; c < X.cols(); ++c) {
      double* x = X.data() + c * X.outerStride();
      for (Eigen::Index i = n - 1; i >= 0; --i) {
        const double* column = L_.data() + i * n;  // L(i+1..n-1, i)
        double value = x[i];
        for (Eigen::Index p = i + 1; p < n; ++p) value -= column[p] * x[p];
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
  Matrix L_, U_;  // L's lower triangle, and L' (its rows as columns)
  Vector inverse_diagonal_;
  Eigen::LLT<Matrix> llt_;
  bool small_;
};

}  // namespace pilqr::detail
