// SPDX-License-Identifier: BSD-3-Clause
// The box QP against brute force: on small random strictly convex problems,
// every assignment of each variable to {free, at lo, at hi} is tried (the
// free ones solved from the equality-constrained QP), and the best feasible
// one is the exact minimizer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Cholesky>

#include "pilqr/kernels/box_qp.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

using pilqr::kInf;

struct Problem {
  Matrix H;
  Vector g, lo, hi;
};

Problem randomProblem(std::mt19937& rng, int n) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Problem p;
  Matrix A(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) A(r, c) = normal(rng);
  p.H = A * A.transpose() + 0.05 * Matrix::Identity(n, n);
  p.g = Vector(n);
  p.lo = Vector(n);
  p.hi = Vector(n);
  for (int i = 0; i < n; ++i) {
    p.g[i] = 3.0 * normal(rng);
    const double a = normal(rng), b = normal(rng);
    p.lo[i] = std::min(a, b);
    p.hi[i] = std::max(a, b);
    const double kind = uniform(rng);
    if (kind < 0.15) p.lo[i] = -kInf;
    else if (kind < 0.3) p.hi[i] = kInf;
    else if (kind < 0.35) p.lo[i] = p.hi[i];  // a fixed variable
  }
  return p;
}

// The minimizer by enumeration of the 3^n active sets.
Vector bruteForce(const Problem& p) {
  const int n = static_cast<int>(p.g.size());
  int total = 1;
  for (int i = 0; i < n; ++i) total *= 3;
  double best = kInf;
  Vector best_x = Vector::Constant(n, std::nan(""));
  for (int code = 0; code < total; ++code) {
    Vector x = Vector::Zero(n);
    std::vector<int> free;
    bool valid = true;
    for (int i = 0, rest = code; i < n; ++i, rest /= 3) {
      const int choice = rest % 3;
      if (choice == 0) free.push_back(i);
      else if (choice == 1 && std::isfinite(p.lo[i])) x[i] = p.lo[i];
      else if (choice == 2 && std::isfinite(p.hi[i])) x[i] = p.hi[i];
      else valid = false;
    }
    if (!valid) continue;
    const int nf = static_cast<int>(free.size());
    if (nf > 0) {
      Matrix Hff(nf, nf);
      Vector rhs(nf);
      for (int a = 0; a < nf; ++a) {
        rhs[a] = -p.g[free[a]];
        for (int c = 0; c < n; ++c)
          if (std::find(free.begin(), free.end(), c) == free.end()) rhs[a] -= p.H(free[a], c) * x[c];
        for (int b = 0; b < nf; ++b) Hff(a, b) = p.H(free[a], free[b]);
      }
      const Vector xf = Hff.llt().solve(rhs);
      for (int a = 0; a < nf; ++a) x[free[a]] = xf[a];
    }
    bool feasible = true;
    for (int i = 0; i < n; ++i) feasible = feasible && x[i] >= p.lo[i] - 1e-12 && x[i] <= p.hi[i] + 1e-12;
    if (!feasible) continue;
    const double value = BoxQp::value(p.H, p.g, x);
    if (value < best) {
      best = value;
      best_x = x;
    }
  }
  return best_x;
}

bool solved(BoxQpStatus status) { return status == BoxQpStatus::kConverged || status == BoxQpStatus::kAllClamped; }

TEST(BoxQp, MatchesEnumerationOfActiveSets) {
  std::mt19937 rng(12);
  int with_active = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 1 + trial % 6;
    const Problem p = randomProblem(rng, n);
    BoxQp qp(n);
    Vector x = Vector::Zero(n);
    const BoxQpStatus status = qp.solve(p.H, p.g, p.lo, p.hi, x);
    ASSERT_TRUE(solved(status)) << "trial " << trial << " status " << static_cast<int>(status);
    const Vector expected = bruteForce(p);
    for (int i = 0; i < n; ++i) {
      EXPECT_GE(x[i], p.lo[i]) << "trial " << trial;
      EXPECT_LE(x[i], p.hi[i]) << "trial " << trial;
    }
    EXPECT_LE((x - expected).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, expected.cwiseAbs().maxCoeff()))
        << "trial " << trial << "\nqp " << x.transpose() << "\nbrute " << expected.transpose();
    if (qp.freeCount() < n) ++with_active;
  }
  EXPECT_GT(with_active, 200);  // the bounds really bind in most trials
}

TEST(BoxQp, WarmStartAnywhereGivesTheSameMinimizer) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 5.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 2 + trial % 5;
    const Problem p = randomProblem(rng, n);
    BoxQp qp(n);
    Vector cold = Vector::Zero(n), warm(n);
    for (int i = 0; i < n; ++i) warm[i] = normal(rng);  // mostly outside the box: projected first
    ASSERT_TRUE(solved(qp.solve(p.H, p.g, p.lo, p.hi, cold)));
    ASSERT_TRUE(solved(qp.solve(p.H, p.g, p.lo, p.hi, warm)));
    EXPECT_LE((cold - warm).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
  }
}

TEST(BoxQp, UnboundedIsTheNewtonStep) {
  std::mt19937 rng(3);
  Problem p = randomProblem(rng, 5);
  p.lo.setConstant(-kInf);
  p.hi.setConstant(kInf);
  BoxQp qp(5);
  Vector x = Vector::Zero(5);
  EXPECT_EQ(qp.solve(p.H, p.g, p.lo, p.hi, x), BoxQpStatus::kConverged);
  const Vector newton = -p.H.llt().solve(p.g);
  EXPECT_LE((x - newton).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(qp.freeCount(), 5);
}

// The free-set factor: solveFreeUpper(solveFreeLower(X)) is H_FF^-1 X_F on
// the free rows and zero on the clamped ones (the feedback gains' structure).
TEST(BoxQp, FreeFactorSolvesTheFreeBlock) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 3 + trial % 4;
    const Problem p = randomProblem(rng, n);
    BoxQp qp(n);
    Vector x = Vector::Zero(n);
    ASSERT_TRUE(solved(qp.solve(p.H, p.g, p.lo, p.hi, x)));
    std::vector<int> free;
    for (int i = 0; i < n; ++i)
      if (qp.isFree(i)) free.push_back(i);
    ASSERT_EQ(static_cast<int>(free.size()), qp.freeCount());
    Matrix X = Matrix::Random(n, 3);
    Matrix Y = X;
    qp.solveFreeLower(Y);
    qp.solveFreeUpper(Y);
    const int nf = qp.freeCount();
    Matrix Hff(nf, nf), Xf(nf, 3);
    for (int a = 0; a < nf; ++a) {
      Xf.row(a) = X.row(free[a]);
      for (int b = 0; b < nf; ++b) Hff(a, b) = p.H(free[a], free[b]);
    }
    const Matrix expected = nf > 0 ? Matrix(Hff.llt().solve(Xf)) : Matrix(0, 3);
    for (int i = 0, a = 0; i < n; ++i) {
      if (qp.isFree(i)) {
        EXPECT_LE((Y.row(i) - expected.row(a++)).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
      } else {
        EXPECT_EQ(Y.row(i).cwiseAbs().maxCoeff(), 0.0) << "trial " << trial;
      }
    }
    // Free variables at the solution have zero gradient; clamped ones push outward.
    const Vector grad = p.g + p.H * x;
    for (int i = 0; i < n; ++i) {
      if (qp.isFree(i)) EXPECT_LE(std::abs(grad[i]), 1e-8 * std::max(1.0, p.g.cwiseAbs().maxCoeff()));
      else if (p.lo[i] != p.hi[i]) EXPECT_TRUE((x[i] == p.lo[i] && grad[i] > 0) || (x[i] == p.hi[i] && grad[i] < 0));
    }
  }
}

TEST(BoxQp, ReportsAnIndefiniteFreeBlock) {
  Matrix H(2, 2);
  H << 1.0, 0.0, 0.0, -1.0;
  const Vector g = Vector::Zero(2);
  const Vector lo = Vector::Constant(2, -1.0), hi = Vector::Constant(2, 1.0);
  BoxQp qp(2);
  Vector x = Vector::Constant(2, 0.5);
  EXPECT_EQ(qp.solve(H, g, lo, hi, x), BoxQpStatus::kNotPositiveDefinite);
}

}  // namespace
}  // namespace pilqr
