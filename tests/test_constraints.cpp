// SPDX-License-Identifier: BSD-3-Clause
// Constraint terms (state bounds, min_distance, obstacle, halfplane): values,
// Jacobians and exact Hessians against finite differences; the augmented
// Lagrangian's terms; the violation report.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Eigenvalues>

#include "pilqr/game/augmented_lagrangian.hpp"
#include "pilqr/game/constraint_report.hpp"
#include "pilqr/game/constraint_set.hpp"
#include "pilqr/constraints/constraint_registry.hpp"
#include "pilqr/dynamics/registry.hpp"

namespace {

using pilqr::Vector;
using pilqr::Matrix;

pilqr::Agent agent(const std::string& name, const std::string& dynamics, std::mt19937& rng) {
  pilqr::Agent a;
  a.name = name;
  a.dynamics_name = dynamics;
  a.dynamics = pilqr::makeDynamics(dynamics);
  const int nx = a.dynamics->stateDim(), nu = a.dynamics->controlDim();
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  a.x0 = Vector::NullaryExpr(nx, [&](Eigen::Index) { return u(rng); });
  a.tracking.goal = Vector::Zero(nx);
  a.tracking.u_ref = Vector::Zero(nu);
  a.tracking.Q = Matrix::Identity(nx, nx);
  a.tracking.R = Matrix::Identity(nu, nu);
  a.tracking.Qf = Matrix::Identity(nx, nx);
  return a;
}

// Two quadrotors, a unicycle and a double integrator, with every kind of row.
pilqr::Game mixedConstraintGame() {
  std::mt19937 rng(7);
  pilqr::Game game;
  game.horizon = 5;
  game.agents = {agent("q1", "quadrotor6d", rng), agent("q2", "quadrotor6d", rng), agent("car", "unicycle", rng),
                 agent("di", "double_integrator", rng)};
  const double inf = std::numeric_limits<double>::infinity();
  game.agents[2].x_min = Vector::Constant(4, -inf);
  game.agents[2].x_max = Vector::Constant(4, inf);
  game.agents[2].x_min(3) = 0.0;
  game.agents[2].x_max(3) = 4.0;
  game.agents[0].x_max = Vector::Constant(6, inf);
  game.agents[0].x_max(2) = 3.0;
  using pilqr::TermArguments;
  const auto make = [&](const char* type, const TermArguments& args, std::vector<int> agents) {
    return pilqr::makeConstraint(game, type, args, std::move(agents));
  };
  game.constraints = {
      make("min_distance", TermArguments().with("distance", 1.5), {0, 1, 2, 3}),
      make("obstacle", TermArguments().with("center", Eigen::Vector2d(0.3, -0.2)).with("radius", 1.0), {0, 2}),
      make("obstacle", TermArguments().with("center", Eigen::Vector3d(0.1, 0.4, 0.5)).with("radius", 1.0), {1, 3}),
      make("halfplane", TermArguments().with("normal", Eigen::Vector2d(0.6, 0.8)).with("offset", -2.0), {0, 2}),
      make("halfplane", TermArguments().with("normal", Eigen::Vector3d(0.0, 0.6, 0.8)).with("offset", -2.0), {1, 3})};
  return game;
}

Vector randomState(const pilqr::Game& game, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  return Vector::NullaryExpr(game.stateDim(), [&](Eigen::Index) { return u(rng); });
}

TEST(ConstraintSet, RowsFollowTheDocumentedLayout) {
  const pilqr::Game game = mixedConstraintGame();
  const pilqr::ConstraintSet set(game);
  // 3 state-bound entries, 6 pairs, 2 + 2 obstacle rows, 2 + 2 halfplane rows.
  EXPECT_EQ(set.rowCount(), 3 + 6 + 4 + 4);
  ASSERT_EQ(set.rowsOfConstraint(0).size(), 6u);
  // Pairs (a, b), a < b, in order: (0,1), (0,2), (0,3), (1,2), ...
  const auto& second = set.row(set.rowsOfConstraint(0)[1]);
  EXPECT_EQ(second.agent_a, 0);
  EXPECT_EQ(second.agent_b, 2);
  EXPECT_EQ(second.slot, 1);
  EXPECT_EQ(set.typeName(set.rowsOfConstraint(3)[0]), "halfplane");
}

TEST(ConstraintSet, DistancesUseTheProximityCostsPositions) {
  const pilqr::Game game = mixedConstraintGame();
  const pilqr::ConstraintSet set(game);
  Vector x = Vector::Zero(game.stateDim());
  const int o0 = game.stateOffset(0), o1 = game.stateOffset(1), o2 = game.stateOffset(2);
  x(o1 + 2) = 1.0;  // q2 one metre above q1
  x(o2 + 0) = 3.0;
  // Quadrotor pair: xyz, so 1.5 - 1 = 0.5.
  EXPECT_NEAR(set.value(set.rowsOfConstraint(0)[0], 1, x), 0.5, 1e-12);
  // Quadrotor and unicycle: xy only, z of q1 ignored.
  x(o0 + 2) = 7.0;
  EXPECT_NEAR(set.value(set.rowsOfConstraint(0)[1], 1, x), 1.5 - 3.0, 1e-12);
  // A 3-entry sphere seen by the planar double integrator: xy distance.
  const int o3 = game.stateOffset(3);
  x(o3 + 0) = 0.1;
  x(o3 + 1) = 0.4;
  EXPECT_NEAR(set.value(set.rowsOfConstraint(2)[1], 1, x), 1.0, 1e-12);
}

// The joint assembly: a row's derivatives land in its agents' segments of
// the joint gradient and Hessian, and nowhere else, and match finite
// differences of the joint value (each type's own derivatives:
// test_constraint_types.cpp).
TEST(ConstraintSet, GradientsAndExactHessiansMatchFiniteDifferences) {
  const pilqr::Game game = mixedConstraintGame();
  const pilqr::ConstraintSet set(game);
  std::mt19937 rng(3);
  const int n = game.stateDim();
  const double h = 1e-6;
  for (int trial = 0; trial < 5; ++trial) {
    const Vector x = randomState(game, rng);
    const int k = 1 + trial % game.horizon;
    for (int r = 0; r < set.rowCount(); ++r) {
      Vector g = Vector::Zero(n);
      set.addGradient(r, k, x, 1.0, g);
      Matrix H = Matrix::Zero(n, n);
      set.addHessian(r, k, x, 1.0, H);
      Matrix outer = Matrix::Zero(n, n);
      set.addOuter(r, k, x, 1.0, outer);
      EXPECT_LT((outer - g * g.transpose()).cwiseAbs().maxCoeff(), 1e-12) << set.typeName(r);
      for (int e = 0; e < n; ++e) {
        Vector xp = x, xm = x;
        xp(e) += h;
        xm(e) -= h;
        const double fd = (set.value(r, k, xp) - set.value(r, k, xm)) / (2 * h);
        EXPECT_NEAR(g(e), fd, 1e-7) << set.typeName(r) << " row " << r << " entry " << e;
        Vector gp = Vector::Zero(n), gm = Vector::Zero(n);
        set.addGradient(r, k, xp, 1.0, gp);
        set.addGradient(r, k, xm, 1.0, gm);
        const Vector column = (gp - gm) / (2 * h);
        EXPECT_LT((H.col(e) - column).cwiseAbs().maxCoeff(), 1e-6) << set.typeName(r) << " row " << r;
      }
      // The distance rows curve (c = d - ||delta|| is concave); linear ones do not.
      EXPECT_EQ(H.cwiseAbs().maxCoeff() == 0.0, set.row(r).source->linear()) << set.typeName(r);
      // Outside the row's agents' segments the gradient is zero.
      const auto& row = set.row(r);
      Vector outside = g;
      outside.segment(row.offset_a, row.size_a).setZero();
      outside.segment(row.offset_b, row.size_b).setZero();
      EXPECT_EQ(outside.cwiseAbs().maxCoeff(), 0.0) << set.typeName(r);
    }
  }
}

TEST(AugmentedLagrangian, TermsMatchTheirDefinitionAndFiniteDifferences) {
  const pilqr::Game game = mixedConstraintGame();
  const pilqr::ConstraintSet set(game);
  pilqr::AugmentedLagrangian al(set, game.horizon);
  al.setPenalty(7.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 2.0);
  const int k = 2, n = game.stateDim();
  for (int r = 0; r < set.rowCount(); ++r) al.multipliers()[k - 1](r) = r % 3 == 0 ? 0.0 : u(rng);
  const Vector x = randomState(game, rng);
  double expected = 0.0;
  for (int r = 0; r < set.rowCount(); ++r) {
    const double l = al.multipliers()[k - 1](r), t = std::max(0.0, l + 7.0 * set.value(r, k, x));
    expected += (t * t - l * l) / 14.0;
  }
  EXPECT_NEAR(al.value(k, x), expected, 1e-12);
  EXPECT_EQ(al.value(0, x), 0.0);  // x_0 is given: no term
  Vector g = Vector::Zero(n);
  al.addGradient(k, x, g);
  Matrix H = Matrix::Zero(n, n), gn = Matrix::Zero(n, n);
  al.addHessian(k, x, H, false);
  al.addHessian(k, x, gn, true);
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Matrix>(gn).eigenvalues().minCoeff(), -1e-9);
  const double h = 1e-6;
  for (int e = 0; e < n; ++e) {
    Vector xp = x, xm = x;
    xp(e) += h;
    xm(e) -= h;
    EXPECT_NEAR(g(e), (al.value(k, xp) - al.value(k, xm)) / (2 * h), 1e-5);
    Vector gp = Vector::Zero(n), gm = Vector::Zero(n);
    al.addGradient(k, xp, gp);
    al.addGradient(k, xm, gm);
    EXPECT_LT((H.col(e) - (gp - gm) / (2 * h)).cwiseAbs().maxCoeff(), 1e-4);
  }
  // Multiplier update: lambda <- max(0, lambda + rho c).
  std::vector<Vector> xs(game.horizon + 1, x);
  const Vector before = al.multipliers()[0];
  al.updateMultipliers(xs);
  for (int r = 0; r < set.rowCount(); ++r)
    EXPECT_NEAR(al.multipliers()[0](r), std::max(0.0, before(r) + 7.0 * set.value(r, 1, x)), 1e-12);
}

TEST(ConstraintReport, NamesTheWorstAndCoversEveryType) {
  pilqr::Game game = mixedConstraintGame();
  const double inf = std::numeric_limits<double>::infinity();
  game.agents[3].u_min = Vector::Constant(2, -1.0);
  game.agents[3].u_max = Vector::Constant(2, inf);
  pilqr::Trajectory t;
  t.x.assign(game.horizon + 1, Vector::Zero(game.stateDim()));
  t.u.assign(game.horizon, Vector::Zero(game.controlDim()));
  // Spread the agents out, clear of walls and obstacles, so that only what is set below is violated.
  for (auto& x : t.x) {
    x.segment(game.stateOffset(0), 3) << 10.0, 10.0, 0.0;
    x.segment(game.stateOffset(1), 3) << -10.0, 10.0, 0.0;
    x.segment(game.stateOffset(2), 4) << 10.0, -5.0, 0.0, 1.0;
    x.segment(game.stateOffset(3), 2) << -10.0, 30.0;
  }
  t.x[3].segment(game.stateOffset(2), 2) << 10.0, 8.8;   // 1.2 m from q1 (xy): min_distance by 0.3 at k = 3
  t.x[0].segment(game.stateOffset(2), 2) << 10.0, 10.1;  // k = 0 is no knot: ignored
  t.u[4](game.controlOffset(3)) = -1.05;                 // u_min by 0.05 at k = 4
  t.x[5](game.stateOffset(2) + 3) = 4.2;                 // the car's speed above 4 by 0.2 at k = 5
  const pilqr::ConstraintReport report = pilqr::measureConstraints(game, t, 1e-4);
  EXPECT_TRUE(report.present);
  ASSERT_EQ(report.by_type.size(), 2 + pilqr::constraintTypes().size());  // the bounds and every registered type
  EXPECT_NEAR(report.by_type.at("u_bounds"), 0.05, 1e-12);
  EXPECT_NEAR(report.by_type.at("x_bounds"), 0.2, 1e-12);
  EXPECT_NEAR(report.by_type.at("min_distance"), 0.3, 1e-12);
  EXPECT_EQ(report.by_type.at("obstacle"), 0.0);
  EXPECT_NEAR(report.max_violation, 0.3, 1e-12);
  EXPECT_EQ(report.worst.type, "min_distance");
  EXPECT_EQ(report.worst.index, 0);
  EXPECT_EQ(report.worst.agents, (std::vector<int>{0, 2}));
  EXPECT_EQ(report.worst.step, 3);
  ASSERT_EQ(report.multipliers.size(), game.constraints.size());
  EXPECT_EQ(report.multipliers[0].size(), static_cast<std::size_t>(game.horizon));
  EXPECT_EQ(report.multipliers[0][0].size(), 6u);
}

}  // namespace
