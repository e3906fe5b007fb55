// SPDX-License-Identifier: BSD-3-Clause
// Control bounds in Potential iLQR: exact at every iterate, a KKT point at
// convergence (checked by finite differences of the potential), warm starts
// and the zero start projected.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/solver/iterate_recorder.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

using pilqr::kInf;

Game headOn() { return loadScenarioFile(test::dataPath("head_on2.yaml")); }

// Largest |u| per joint control component over the trajectory.
Vector largestControls(const std::vector<Vector>& u) {
  Vector largest = Vector::Zero(u.front().size());
  for (const auto& uk : u) largest = largest.cwiseMax(uk.cwiseAbs());
  return largest;
}

// Bounds at `fraction` of the unconstrained solution's largest |u| on each
// component: the unconstrained optimum violates them.
Game boundedHeadOn(double fraction, Vector* unconstrained_largest = nullptr) {
  Game game = headOn();
  PotentialIlqr free_solver(game);
  const SolveResult& free = free_solver.solve();
  EXPECT_TRUE(free.converged());
  const Vector largest = largestControls(free.trajectory.u);
  if (unconstrained_largest) *unconstrained_largest = largest;
  for (int i = 0; i < game.agentCount(); ++i) {
    const int p = game.controlOffset(i), m = game.agents[i].dynamics->controlDim();
    game.agents[i].u_max = fraction * largest.segment(p, m);
    game.agents[i].u_min = -game.agents[i].u_max;
  }
  return game;
}

Vector jointLower(const Game& game) {
  Vector lo(game.controlDim());
  for (int i = 0; i < game.agentCount(); ++i)
    lo.segment(game.controlOffset(i), game.agents[i].u_min.size()) = game.agents[i].u_min;
  return lo;
}
Vector jointUpper(const Game& game) {
  Vector hi(game.controlDim());
  for (int i = 0; i < game.agentCount(); ++i)
    hi.segment(game.controlOffset(i), game.agents[i].u_max.size()) = game.agents[i].u_max;
  return hi;
}

bool within(const Vector& u, const Vector& lo, const Vector& hi) {
  return (u.array() >= lo.array()).all() && (u.array() <= hi.array()).all();
}

double potentialOf(const Game& game, const std::vector<Vector>& u) {
  Trajectory t;
  t.u = u;
  t.x = rollout(game, u);
  return potentialCost(game, t);
}

TEST(ControlBounds, HoldAtEveryIterateAndConvergeToAProjectedKktPoint) {
  const Game game = boundedHeadOn(0.5);
  const Vector lo = jointLower(game), hi = jointUpper(game);
  PotentialIlqr solver(game);
  IterateRecorder recorder(2 * SolverOptions{}.max_iterations + 2, Trajectory::zeros(game));
  solver.setIterateRecorder(&recorder);
  const SolveResult& result = solver.solve();
  ASSERT_TRUE(result.converged()) << statusName(result.status);
  ASSERT_GT(recorder.size(), 2);
  for (int it = 0; it < recorder.size(); ++it)
    for (int k = 0; k < game.horizon; ++k)
      ASSERT_TRUE(within(recorder.iterate(it).u[k], lo, hi)) << "iterate " << it << " step " << k;

  // Active bounds at the solution.
  int active = 0;
  for (const auto& u : result.trajectory.u)
    for (int j = 0; j < game.controlDim(); ++j) active += (u[j] == lo[j] || u[j] == hi[j]) ? 1 : 0;
  EXPECT_GT(active, 0);

  // Projected-gradient KKT by central differences of the potential: a free
  // control has a (near) zero partial derivative, one at its lower bound a
  // non-negative one, one at its upper bound a non-positive one.
  std::vector<Vector> u = result.trajectory.u;
  const double J = potentialOf(game, u);
  EXPECT_NEAR(J, result.cost, 1e-9 * std::max(1.0, std::abs(J)));
  const double h = 1e-6;
  double squared = 0.0, pushing = 0.0;
  for (int k = 0; k < game.horizon; ++k) {
    for (int j = 0; j < game.controlDim(); ++j) {
      const double saved = u[k][j];
      u[k][j] = saved + h;
      const double plus = potentialOf(game, u);
      u[k][j] = saved - h;
      const double minus = potentialOf(game, u);
      u[k][j] = saved;
      const double g = (plus - minus) / (2.0 * h);
      double projected = g;
      if (saved == lo[j]) projected = std::min(g, 0.0);
      if (saved == hi[j]) projected = std::max(g, 0.0);
      if (projected != g) pushing = std::max(pushing, std::abs(g));
      squared += projected * projected;
    }
  }
  const double scale = std::max(1.0, std::abs(J));
  EXPECT_LE(std::sqrt(squared) / scale, SolverOptions{}.stationarity_tolerance);
  EXPECT_LE(std::abs(std::sqrt(squared) / scale - result.stationarity), 1e-4);
  // The bounds matter: the potential pushes against them by more than the
  // tolerance, so the unprojected gradient would not pass.
  EXPECT_GT(pushing, 2.0 * SolverOptions{}.stationarity_tolerance * scale);

  // Better than every feasible clamped scaling of the unconstrained solution.
  const Game free_game = headOn();
  PotentialIlqr free_solver(free_game);
  std::vector<Vector> clamped = free_solver.solve().trajectory.u;
  for (auto& c : clamped) c = c.cwiseMax(lo).cwiseMin(hi);
  EXPECT_LT(result.cost, potentialOf(game, clamped));
}

TEST(ControlBounds, WarmStartOutsideTheBoxIsProjected) {
  const Game game = boundedHeadOn(0.5);
  const Vector lo = jointLower(game), hi = jointUpper(game);
  std::vector<Vector> warm(game.horizon, Vector::Zero(game.controlDim()));
  for (int k = 0; k < game.horizon; ++k)
    for (int j = 0; j < game.controlDim(); ++j) warm[k][j] = ((k + j) % 2 == 0 ? 5.0 : -5.0) * (1.0 + hi[j]);
  PotentialIlqr solver(game);
  IterateRecorder recorder(2 * SolverOptions{}.max_iterations + 2, Trajectory::zeros(game));
  solver.setIterateRecorder(&recorder);
  const SolveResult& result = solver.solve(warm);
  ASSERT_GT(recorder.size(), 0);
  for (int k = 0; k < game.horizon; ++k) {
    const Vector expected = warm[k].cwiseMax(lo).cwiseMin(hi);
    EXPECT_TRUE(recorder.iterate(0).u[k] == expected) << "step " << k;
  }
  for (int it = 0; it < recorder.size(); ++it)
    for (int k = 0; k < game.horizon; ++k)
      ASSERT_TRUE(within(recorder.iterate(it).u[k], lo, hi)) << "iterate " << it << " step " << k;
  EXPECT_TRUE(std::isfinite(result.cost));
}

TEST(ControlBounds, ZeroStartOutsideTheBoxIsProjected) {
  Game game = headOn();
  // Both agents must accelerate at least 0.2 m/s^2: zero is outside the box.
  for (auto& agent : game.agents) {
    agent.u_min = Vector(2);
    agent.u_min << -kInf, 0.2;
    agent.u_max = Vector(2);
    agent.u_max << kInf, kInf;
  }
  const Vector lo = jointLower(game), hi = jointUpper(game);
  PotentialIlqr solver(game);
  IterateRecorder recorder(2 * SolverOptions{}.max_iterations + 2, Trajectory::zeros(game));
  solver.setIterateRecorder(&recorder);
  const SolveResult& result = solver.solve();
  ASSERT_GT(recorder.size(), 0);
  for (int k = 0; k < game.horizon; ++k) {
    EXPECT_EQ(recorder.iterate(0).u[k][0], 0.0);
    EXPECT_EQ(recorder.iterate(0).u[k][1], 0.2);
  }
  for (int it = 0; it < recorder.size(); ++it)
    for (int k = 0; k < game.horizon; ++k) ASSERT_TRUE(within(recorder.iterate(it).u[k], lo, hi));
  EXPECT_TRUE(result.converged()) << statusName(result.status);
}

// Infinite bounds take the bounded code path (box QP, projection) but may not
// change the answer: the same local minimizer as the unbounded solver.
TEST(ControlBounds, InfiniteBoundsReproduceTheUnboundedSolution) {
  const Game free_game = headOn();
  Game game = free_game;
  for (auto& agent : game.agents) {
    agent.u_min = Vector::Constant(2, -kInf);
    agent.u_max = Vector::Constant(2, kInf);
  }
  PotentialIlqr free_solver(free_game);
  PotentialIlqr boxed_solver(game);
  const SolveResult free = free_solver.solve();
  const SolveResult& boxed = boxed_solver.solve();
  ASSERT_TRUE(free.converged());
  ASSERT_TRUE(boxed.converged());
  EXPECT_NEAR(boxed.cost, free.cost, 1e-6 * std::abs(free.cost));
  double largest = 0.0;
  for (int k = 0; k < game.horizon; ++k)
    largest = std::max(largest, (boxed.trajectory.u[k] - free.trajectory.u[k]).cwiseAbs().maxCoeff());
  EXPECT_LE(largest, 1e-2);
}

// A best response keeps the frozen agents' controls as given, bounded or not,
// and bounds the responding agent.
TEST(ControlBounds, BestResponseBoundsOnlyTheRespondingAgent) {
  const Game game = boundedHeadOn(0.5);
  const Vector lo = jointLower(game), hi = jointUpper(game);
  std::vector<Vector> given(game.horizon, Vector::Constant(game.controlDim(), 3.0 * hi.maxCoeff()));
  IlqrSolver solver(game, Objective::agentCost(game, 0));
  solver.setControlledAgents({true, false});
  const SolveResult& result = solver.solve(given);
  for (int k = 0; k < game.horizon; ++k) {
    EXPECT_TRUE(within(result.trajectory.u[k].head(2), lo.head(2), hi.head(2))) << "step " << k;
    EXPECT_TRUE(result.trajectory.u[k].tail(2) == given[k].tail(2)) << "step " << k;
  }
}

TEST(ControlBounds, RejectsCrossedBounds) {
  Game game = headOn();
  game.agents[0].u_min = Vector::Constant(2, 1.0);
  game.agents[0].u_max = Vector::Constant(2, -1.0);
  EXPECT_THROW(PotentialIlqr solver(game), std::invalid_argument);
}

}  // namespace
}  // namespace pilqr
