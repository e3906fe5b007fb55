// SPDX-License-Identifier: BSD-3-Clause
// The augmented-Lagrangian Potential iLQR: against the exact KKT solution of
// a small QP, on a near-coincident head-on swap, on an unmeetable
// min_distance, and the generalized Nash certificate.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pilqr/game/constraint_report.hpp"
#include "pilqr/dynamics/registry.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/ilqr/constrained_ilqr.hpp"
#include "pilqr/solve/solve_game.hpp"
#include "test_support.hpp"

namespace {

using pilqr::Matrix;
using pilqr::Vector;
using pilqr::kInf;

pilqr::Agent doubleIntegrator(const std::string& name, Eigen::Vector4d x0, Eigen::Vector4d goal) {
  pilqr::Agent a;
  a.name = name;
  a.dynamics_name = "double_integrator";
  a.dynamics = pilqr::makeDynamics("double_integrator");
  a.x0 = x0;
  a.tracking.goal = goal;
  a.tracking.u_ref = Vector::Zero(2);
  a.tracking.Q = Eigen::Vector4d(1.0, 1.0, 0.1, 0.1).asDiagonal();
  a.tracking.R = Eigen::Vector2d(0.5, 0.5).asDiagonal();
  a.tracking.Qf = Eigen::Vector4d(5.0, 5.0, 1.0, 1.0).asDiagonal();
  return a;
}

pilqr::ConstraintPtr minDistance(const pilqr::Game& game, std::vector<int> agents, double distance) {
  return pilqr::makeConstraint(game, "min_distance", pilqr::TermArguments().with("distance", distance),
                               std::move(agents));
}

pilqr::Coupling proximity(int i, int j, double d_prox, double weight) {
  pilqr::Coupling c;
  c.first = i;
  c.second = j;
  c.term = std::make_shared<pilqr::ProximityTerm>(d_prox);
  c.dim = 2;
  c.weight_first = c.weight_second = weight;
  return c;
}

// One double integrator (Euler: linear dynamics, quadratic cost): a QP in the
// controls. Equality vy = 0 at every knot (x_min = x_max), inequality px <= 1
// (a wall short of the goal at px = 3).
pilqr::Game qpGame() {
  pilqr::Game game;
  game.dt = 0.1;
  game.horizon = 15;
  game.integrator = pilqr::Integrator::kEuler;
  game.agents.push_back(doubleIntegrator("p", {0.0, 0.3, 0.0, 0.0}, {3.0, 0.0, 0.0, 0.0}));
  auto& a = game.agents[0];
  a.x_min = Vector::Constant(4, -kInf);
  a.x_max = Vector::Constant(4, kInf);
  a.x_min(3) = a.x_max(3) = 0.0;
  game.constraints.push_back(pilqr::makeConstraint(
      game, "halfplane", pilqr::TermArguments().with("normal", Eigen::Vector2d(-1.0, 0.0)).with("offset", -1.0), {0}));
  return game;
}

TEST(ConstrainedIlqr, SmallQpMatchesTheExactKktSolution) {
  const pilqr::Game game = qpGame();
  const int K = game.horizon, m = game.controlDim(), n = game.stateDim(), M = K * m;
  // Affine map u -> x_k by rolling out unit controls (the dynamics are linear).
  const std::vector<Vector> zero(K, Vector::Zero(m));
  const std::vector<Vector> x_zero = pilqr::rollout(game, zero);
  std::vector<Matrix> G(K + 1, Matrix::Zero(n, M));
  for (int j = 0; j < M; ++j) {
    std::vector<Vector> u = zero;
    u[j / m](j % m) = 1.0;
    const auto x = pilqr::rollout(game, u);
    for (int k = 0; k <= K; ++k) G[k].col(j) = x[k] - x_zero[k];
  }
  // The potential as 1/2 u'Hu + g'u + const.
  const auto& t = game.agents[0].tracking;
  Matrix H = Matrix::Zero(M, M);
  Vector g = Vector::Zero(M);
  for (int k = 0; k <= K; ++k) {
    const Matrix W = k < K ? Matrix(game.dt * t.Q) : t.Qf;
    H += 2.0 * G[k].transpose() * W * G[k];
    g += 2.0 * G[k].transpose() * W * (x_zero[k] - t.goal);
  }
  for (int k = 0; k < K; ++k) H.block(k * m, k * m, m, m) += 2.0 * game.dt * t.R;
  // Constraint rows C u <= e at the knots 1..K.
  const pilqr::ConstraintSet set(game);
  const int R = set.rowCount();
  Matrix C(K * R, M);
  Vector e(K * R);
  for (int k = 1; k <= K; ++k)
    for (int r = 0; r < R; ++r) {
      Vector w = Vector::Zero(n);
      set.addGradient(r, k, x_zero[k], 1.0, w);
      C.row((k - 1) * R + r) = w.transpose() * G[k];
      e((k - 1) * R + r) = -set.value(r, k, x_zero[k]);
    }
  // Exact solution by the dual (Hildreth's coordinate descent) to machine precision.
  const Eigen::LLT<Matrix> llt(H);
  const Matrix HinvCt = llt.solve(C.transpose());
  const Matrix P = C * HinvCt;
  const Vector q = C * llt.solve(g) + e;
  Vector lambda = Vector::Zero(K * R);
  for (int sweep = 0; sweep < 20000; ++sweep)
    for (int i = 0; i < lambda.size(); ++i)
      if (P(i, i) > 0) lambda(i) = std::max(0.0, lambda(i) - (P.row(i).dot(lambda) + q(i)) / P(i, i));
  const Vector u_star = -llt.solve(g + C.transpose() * lambda);
  ASSERT_LT((C * u_star - e).maxCoeff(), 1e-9);
  ASSERT_GT(lambda.maxCoeff(), 1e-3);  // the wall is active

  pilqr::SolverOptions options;
  options.constraint_tolerance = 1e-7;
  options.stationarity_tolerance = 1e-7;
  options.tolerance = 1e-12;
  pilqr::ConstrainedPotentialIlqr solver(game, options);
  const pilqr::SolveResult& result = solver.solve();
  EXPECT_EQ(result.status, pilqr::SolverStatus::kConverged);
  EXPECT_LE(result.constraints.max_violation, 1e-7);
  Vector u(M);
  for (int k = 0; k < K; ++k) u.segment(k * m, m) = result.trajectory.u[k];
  EXPECT_LT((u - u_star).cwiseAbs().maxCoeff(), 1e-4);
  const double p_star = 0.5 * u_star.dot(H * u_star) + g.dot(u_star);
  const double p = 0.5 * u.dot(H * u) + g.dot(u);
  EXPECT_NEAR(p, p_star, 1e-6 * std::max(1.0, std::abs(p_star)));
  // The wall's multipliers (constraint 0: the halfplane) are the exact KKT ones.
  const int wall_row = set.rowsOfConstraint(0)[0];
  for (int k = 1; k <= K; ++k)
    EXPECT_NEAR(result.constraints.multipliers[0][k - 1][0], lambda((k - 1) * R + wall_row), 1e-3) << k;
}

// Head-on swap whose zero-control rollout puts the agents 3e-5 m apart at knot 30.
pilqr::Game nearCoincidentSwap() {
  pilqr::Game game;
  game.dt = 0.1;
  game.horizon = 50;
  game.integrator = pilqr::Integrator::kEuler;
  game.agents.push_back(doubleIntegrator("a", {-3.0, 0.0, 1.0, 0.0}, {3.0, 0.0, 0.0, 0.0}));
  game.agents.push_back(doubleIntegrator("b", {3.0, 3e-5, -1.0, 0.0}, {-3.0, 0.0, 0.0, 0.0}));
  game.couplings.push_back(proximity(0, 1, 1.2, 10.0));
  game.constraints.push_back(minDistance(game, {0, 1}, 1.0));
  return game;
}

double closestApproach(const pilqr::Game& game, const pilqr::Trajectory& t) {
  double closest = kInf;
  for (int k = 1; k <= game.horizon; ++k)
    closest = std::min(closest, (t.x[k].segment(0, 2) - t.x[k].segment(4, 2)).norm());
  return closest;
}

TEST(ConstrainedIlqr, NearCoincidentSwapConvergesFeasible) {
  const pilqr::Game game = nearCoincidentSwap();
  const auto zero = pilqr::rollout(game, std::vector<Vector>(game.horizon, Vector::Zero(4)));
  ASSERT_LT((zero[30].segment(0, 2) - zero[30].segment(4, 2)).norm(), 1e-4);
  pilqr::ConstrainedPotentialIlqr solver(game);
  const pilqr::SolveResult& result = solver.solve();
  EXPECT_EQ(result.status, pilqr::SolverStatus::kConverged) << pilqr::statusName(result.status);
  EXPECT_TRUE(std::isfinite(result.cost));
  EXPECT_LE(result.constraints.max_violation, 1e-4);
  EXPECT_GE(closestApproach(game, result.trajectory), 1.0 - 1e-4);
  EXPECT_GE(result.constraints.outer_iterations, 1);
  // Active somewhere: some multiplier is positive, and none is negative.
  double largest = 0.0, smallest = kInf;
  for (const auto& step : result.constraints.multipliers[0])
    for (double l : step) largest = std::max(largest, l), smallest = std::min(smallest, l);
  EXPECT_GT(largest, 0.0);
  EXPECT_GE(smallest, 0.0);
  // The reported cost is the potential alone (no penalty terms).
  EXPECT_NEAR(result.cost, pilqr::potentialCost(game, result.trajectory), 1e-9 * result.cost);
}

TEST(ConstrainedIlqr, UnmeetableMinDistanceReportsConstraintViolation) {
  // Euler: the knot-1 positions are x0's plus dt v0, whatever the controls, and
  // there the agents are 0.5 m apart against a min_distance of 1.
  pilqr::Game game;
  game.dt = 0.1;
  game.horizon = 20;
  game.integrator = pilqr::Integrator::kEuler;
  game.agents.push_back(doubleIntegrator("a", {0.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0}));
  game.agents.push_back(doubleIntegrator("b", {0.5, 0.0, 0.0, 0.0}, {0.5, 0.0, 0.0, 0.0}));
  game.constraints.push_back(minDistance(game, {0, 1}, 1.0));
  pilqr::SolverOptions options;
  options.max_outer_iterations = 15;
  pilqr::ConstrainedPotentialIlqr solver(game, options);
  const pilqr::SolveResult& result = solver.solve();
  EXPECT_EQ(result.status, pilqr::SolverStatus::kConstraintViolation);
  EXPECT_NEAR(result.constraints.max_violation, 0.5, 1e-6);
  EXPECT_EQ(result.constraints.worst.type, "min_distance");
  EXPECT_EQ(result.constraints.worst.index, 0);
  EXPECT_EQ(result.constraints.worst.agents, (std::vector<int>{0, 1}));
  EXPECT_EQ(result.constraints.worst.step, 1);
  EXPECT_TRUE(std::isfinite(result.cost));
}

TEST(SolveGame, ConstrainedNonPotentialGameIsRefusedUnlessSymmetrized) {
  pilqr::Game game = nearCoincidentSwap();
  game.couplings[0].weight_second = 20.0;
  pilqr::SolveRequest request;
  try {
    pilqr::solveGame(game, request);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--symmetrize"), std::string::npos) << e.what();
  }
  request.symmetrize = true;
  const pilqr::GameSolution solution = pilqr::solveGame(game, request);
  EXPECT_TRUE(solution.result.constraints.present);
  EXPECT_LE(solution.result.constraints.max_violation, 1e-4);
}

TEST(GeneralizedCertificate, RejectsAFeasibleEarlyStopAndAcceptsTheConverged) {
  const pilqr::Game game = nearCoincidentSwap();
  pilqr::ConstrainedPotentialIlqr solver(game);
  const pilqr::SolveResult converged = solver.solve();
  ASSERT_EQ(converged.status, pilqr::SolverStatus::kConverged);
  pilqr::SolverOptions tight;
  tight.tolerance = 1e-10;
  tight.max_iterations = 200;
  const pilqr::NashCertificate accept = pilqr::certifyNash(game, converged.trajectory, tight);
  EXPECT_TRUE(accept.generalized);
  EXPECT_TRUE(accept.feasible);
  for (const auto& a : accept.agents) EXPECT_TRUE(a.best_response_ok) << pilqr::statusName(a.best_response_status);
  EXPECT_TRUE(accept.holds(1e-4)) << "max gap " << accept.max_gap;

  // Stopped early: a feasible but poor plan. Agent b holds still (zero
  // controls but for braking) and a brakes too: both far from the goals, apart.
  pilqr::Trajectory early;
  early.u.assign(game.horizon, Vector::Zero(4));
  for (int k = 0; k < 10; ++k) {
    early.u[k](0) = -1.0;
    early.u[k](2) = 1.0;
  }
  early.x = pilqr::rollout(game, early.u);
  ASSERT_LE(pilqr::measureConstraints(game, early).max_violation, 0.0);
  const pilqr::NashCertificate reject = pilqr::certifyNash(game, early, tight);
  EXPECT_TRUE(reject.feasible);
  EXPECT_FALSE(reject.holds(1e-4));
  EXPECT_GT(reject.max_gap, 1e-2);

  // An infeasible plan fails the verdict however good its best responses look.
  const pilqr::NashCertificate infeasible =
      pilqr::certifyNash(game, {{}, std::vector<Vector>(game.horizon, Vector::Zero(4))}, tight);
  EXPECT_FALSE(infeasible.feasible);
  EXPECT_FALSE(infeasible.holds(1e-4));
}

}  // namespace

namespace {

// The external reference (computed outside pilqr, tests/data/constrained/README.md):
// two double integrators swap past each other and a disc obstacle, under
// control and velocity bounds and a hard min_distance.
pilqr::Game boundedSwap2() { return pilqr::loadScenarioFile(pilqr::test::dataPath("constrained/bounded_swap2.yaml")); }

TEST(ConstrainedIlqr, BoundedSwapReachesTheExternalReferencePotential) {
  const pilqr::Game game = boundedSwap2();
  const auto reference = pilqr::test::readJson(pilqr::test::dataPath("constrained/bounded_swap2.reference.json"));
  const double p_ref = reference.at("potential").get<double>();
  // Same cost semantics: our potential of the reference's controls is its potential,
  // and the reference is feasible by our measure.
  pilqr::Trajectory ref = pilqr::test::trajectoryFromJson(game, reference);
  ref.x = pilqr::rollout(game, ref.u);
  EXPECT_NEAR(pilqr::potentialCost(game, ref), p_ref, 1e-6 * p_ref);
  EXPECT_LE(pilqr::measureConstraints(game, ref).max_violation, 1e-4);

  pilqr::ConstrainedPotentialIlqr solver(game);
  const pilqr::SolveResult& result = solver.solve();
  ASSERT_TRUE(std::isfinite(result.cost));
  RecordProperty("potential", std::to_string(result.cost));
  RecordProperty("outer_iterations", result.constraints.outer_iterations);
  RecordProperty("solve_time_ms", std::to_string(result.solve_time_ms));
  const auto& by_type = result.constraints.by_type;
  for (const char* type : {"x_bounds", "min_distance", "obstacle", "halfplane"})
    EXPECT_LE(by_type.at(type), 1e-4) << type;
  // The inner solver keeps the control bounds exactly (box QP).
  EXPECT_LE(by_type.at("u_bounds"), 0.0);
  EXPECT_EQ(result.status, pilqr::SolverStatus::kConverged) << pilqr::statusName(result.status);
  EXPECT_LE(pilqr::test::relativeDifference(result.cost, p_ref), 1e-4) << result.cost;
}

}  // namespace
