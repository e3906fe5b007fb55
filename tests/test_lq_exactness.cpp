// SPDX-License-Identifier: BSD-3-Clause
// LQ exactness: on linear dynamics with quadratic costs the iLQR model is the
// problem itself, so one iteration from zero controls must land on the
// finite-horizon LQR solution, which is computed here independently by a
// Riccati recursion on the joint system written out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "pilqr/game/game.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/game/trajectory.hpp"
#include "test_support.hpp"

namespace {

using pilqr::Matrix;
using pilqr::Vector;

constexpr int kAgents = 2;
constexpr int kNx = 4, kNu = 2;  // double integrator: (px, py, vx, vy), (ax, ay)

// Full symmetric positive definite, condition number moderate.
// Two double integrators, Euler, no couplings: a linear-quadratic game whose
// potential is the sum of the two tracking costs.
pilqr::Game lqGame() {
  std::mt19937 rng(2024);
  pilqr::Game game;
  game.name = "lq";
  game.dt = 0.1;
  game.horizon = 30;
  game.integrator = pilqr::Integrator::kEuler;
  for (int i = 0; i < kAgents; ++i) {
    pilqr::Agent a;
    a.name = "agent" + std::to_string(i);
    a.dynamics_name = "double_integrator";
    a.dynamics = pilqr::makeDynamics(a.dynamics_name);
    a.x0 = pilqr::test::randomVector(kNx, rng, -5.0, 5.0);
    a.tracking.goal = pilqr::test::randomVector(kNx, rng, -5.0, 5.0);
    a.tracking.u_ref = pilqr::test::randomVector(kNu, rng, -0.5, 0.5);  // nonzero: tests the affine offset
    a.tracking.Q = pilqr::test::randomSpd(kNx, rng, 0.2);
    a.tracking.R = pilqr::test::randomSpd(kNu, rng, 0.3);
    a.tracking.Qf = 10.0 * pilqr::test::randomSpd(kNx, rng, 0.5);
    game.agents.push_back(a);
  }
  return game;
}

// The finite-horizon LQR solution of the game's potential, built without pilqr.
//
// Augmented state z = (x, 1) and control deviation v = u - u_ref turn the
// affine problem into a homogeneous one:
//   z' = Az z + Bz v,   Az = [A, B u_ref; 0, 1],   Bz = [B; 0]
//   stage dt (z' Qz z + v' R v),   Qz = [Q, -Q g; -g' Q, g' Q g],   terminal z' Qfz z
// Riccati: P_K = Qfz; S = dt R + Bz' P Bz; L = S^-1 Bz' P Az; P <- dt Qz + Az' P (Az - Bz L).
// v_k = -L_k z_k, and the optimal cost is z_0' P_0 z_0.
struct LqrSolution {
  std::vector<Vector> x, u;
  std::vector<Matrix> feedback;  // du/dx of the optimal policy: -L_k[:, :n]
  double cost = 0.0;
};

LqrSolution solveLqr(const pilqr::Game& game) {
  const int n = kAgents * kNx, m = kAgents * kNu, nz = n + 1;
  const double dt = game.dt;
  const int K = game.horizon;

  // Euler double integrator per agent: p' = p + dt v, v' = v + dt a.
  Matrix A = Matrix::Identity(n, n), B = Matrix::Zero(n, m);
  Matrix Q = Matrix::Zero(n, n), R = Matrix::Zero(m, m), Qf = Matrix::Zero(n, n);
  Vector g(n), ur(m), x0(n);
  for (int i = 0; i < kAgents; ++i) {
    const int ox = kNx * i, ou = kNu * i;
    A.block(ox, ox + 2, 2, 2) = dt * Matrix::Identity(2, 2);
    B.block(ox + 2, ou, 2, 2) = dt * Matrix::Identity(2, 2);
    const auto& t = game.agents[i].tracking;
    Q.block(ox, ox, kNx, kNx) = t.Q;
    Qf.block(ox, ox, kNx, kNx) = t.Qf;
    R.block(ou, ou, kNu, kNu) = t.R;
    g.segment(ox, kNx) = t.goal;
    ur.segment(ou, kNu) = t.u_ref;
    x0.segment(ox, kNx) = game.agents[i].x0;
  }

  auto augmentCost = [&](const Matrix& W) {
    Matrix Wz(nz, nz);
    Wz.topLeftCorner(n, n) = W;
    Wz.topRightCorner(n, 1) = -W * g;
    Wz.bottomLeftCorner(1, n) = -(W * g).transpose();
    Wz(n, n) = g.dot(W * g);
    return Wz;
  };
  Matrix Az = Matrix::Identity(nz, nz), Bz = Matrix::Zero(nz, m);
  Az.topLeftCorner(n, n) = A;
  Az.topRightCorner(n, 1) = B * ur;
  Bz.topRows(n) = B;
  const Matrix Qz = augmentCost(Q), Qfz = augmentCost(Qf);

  std::vector<Matrix> L(K);
  Matrix P = Qfz;
  for (int k = K - 1; k >= 0; --k) {
    const Matrix S = dt * R + Bz.transpose() * P * Bz;
    L[k] = S.llt().solve(Bz.transpose() * P * Az);
    P = dt * Qz + Az.transpose() * P * (Az - Bz * L[k]);
    P = 0.5 * (P + P.transpose());
  }

  LqrSolution sol;
  Vector z(nz);
  z << x0, 1.0;
  sol.cost = z.dot(P * z);
  sol.x.push_back(x0);
  for (int k = 0; k < K; ++k) {
    const Vector v = -L[k] * z;
    sol.u.push_back(v + ur);
    sol.feedback.push_back(-L[k].leftCols(n));
    z = Az * z + Bz * v;
    sol.x.push_back(z.head(n));
  }
  return sol;
}

double maxAbs(const std::vector<Vector>& vs) {
  double out = 0.0;
  for (const auto& v : vs) out = std::max(out, v.cwiseAbs().maxCoeff());
  return out;
}

double maxDifference(const std::vector<Vector>& a, const std::vector<Vector>& b) {
  double out = 0.0;
  for (size_t k = 0; k < a.size(); ++k) out = std::max(out, (a[k] - b[k]).cwiseAbs().maxCoeff());
  return out;
}

class LqExactness : public ::testing::Test {
 protected:
  void SetUp() override {
    game_ = lqGame();
    lqr_ = solveLqr(game_);
  }
  pilqr::Game game_;
  LqrSolution lqr_;
};

// Guards the reference itself: the Riccati cost equals the evaluated cost of
// its own trajectory, and the LQR controls are a strict minimum (perturbations increase P).
TEST_F(LqExactness, ReferenceLqrIsConsistent) {
  const pilqr::ObjectiveEvaluator potential(game_, pilqr::Objective::potential(game_));
  const auto x = pilqr::rollout(game_, lqr_.u);
  EXPECT_LT(maxDifference(x, lqr_.x), 1e-10 * (1.0 + maxAbs(lqr_.x)));
  EXPECT_NEAR(potential.total(x, lqr_.u), lqr_.cost, 1e-9 * lqr_.cost);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    auto u = lqr_.u;
    for (auto& uk : u) uk += pilqr::test::randomVector(uk.size(), rng, -1e-2, 1e-2);
    EXPECT_GT(potential.total(pilqr::rollout(game_, u), u), lqr_.cost);
  }
}

TEST_F(LqExactness, OneIterationFromZeroControlsIsTheLqrSolution) {
  pilqr::SolverOptions options;
  options.max_iterations = 1;
  pilqr::PotentialIlqr solver(game_, options);
  const auto& result = solver.solve();

  ASSERT_EQ(result.iterations, 1);
  ASSERT_EQ(result.trajectory.u.size(), lqr_.u.size());
  // The full step must have been accepted without regularization.
  ASSERT_GE(result.log.size(), 2u);
  EXPECT_EQ(result.log[1].step_size, 1.0);
  EXPECT_EQ(result.log[1].regularization, 0.0);

  const double u_scale = 1.0 + maxAbs(lqr_.u), x_scale = 1.0 + maxAbs(lqr_.x);
  EXPECT_LT(maxDifference(result.trajectory.u, lqr_.u), 1e-9 * u_scale);
  EXPECT_LT(maxDifference(result.trajectory.x, lqr_.x), 1e-9 * x_scale);
  EXPECT_NEAR(result.cost, lqr_.cost, 1e-9 * lqr_.cost);
  // For an LQ problem the expected decrease of the quadratic model is exact.
  EXPECT_NEAR(result.log[1].expected_decrease, result.log[0].cost - result.cost, 1e-8 * result.log[0].cost);

  // The returned feedback gains (recomputed at the returned trajectory) are the LQR gains.
  ASSERT_EQ(result.gains.size(), lqr_.feedback.size());
  double gain_error = 0.0, gain_scale = 1.0;
  for (size_t k = 0; k < lqr_.feedback.size(); ++k) {
    gain_error = std::max(gain_error, (result.gains[k] - lqr_.feedback[k]).cwiseAbs().maxCoeff());
    gain_scale = std::max(gain_scale, lqr_.feedback[k].cwiseAbs().maxCoeff());
  }
  EXPECT_LT(gain_error, 1e-9 * gain_scale);
}

// Starting from a different (warm) initial guess reaches the same unique optimum in one step.
TEST_F(LqExactness, OneIterationFromAnyWarmStartIsTheLqrSolution) {
  pilqr::SolverOptions options;
  options.max_iterations = 1;
  pilqr::PotentialIlqr solver(game_, options);
  std::mt19937 rng(17);
  std::vector<Vector> warm;
  for (int k = 0; k < game_.horizon; ++k) warm.push_back(pilqr::test::randomVector(game_.controlDim(), rng, -2.0, 2.0));
  const auto& result = solver.solve(warm);
  EXPECT_LT(maxDifference(result.trajectory.u, lqr_.u), 1e-9 * (1.0 + maxAbs(lqr_.u)));
  EXPECT_NEAR(result.cost, lqr_.cost, 1e-9 * lqr_.cost);
}

// With the default iteration limit the solver notices it is at the optimum
// right after the exact step.
TEST_F(LqExactness, ConvergesWithinThreeIterations) {
  pilqr::PotentialIlqr solver(game_);
  const auto& result = solver.solve();
  EXPECT_EQ(result.status, pilqr::SolverStatus::kConverged) << pilqr::statusName(result.status);
  EXPECT_TRUE(result.converged());
  EXPECT_LE(result.iterations, 3);
  EXPECT_LT(maxDifference(result.trajectory.u, lqr_.u), 1e-9 * (1.0 + maxAbs(lqr_.u)));
  EXPECT_NEAR(result.cost, lqr_.cost, 1e-9 * lqr_.cost);
}

}  // namespace
