// SPDX-License-Identifier: BSD-3-Clause
// The receding-horizon Planner on a constrained game: every replan keeps the
// hard constraints (multipliers warm-started), and a replan that cannot meet
// them keeps the shifted plan and is counted as infeasible.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pilqr/dynamics/registry.hpp"
#include "pilqr/game/speed_bound.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/mpc/planner.hpp"
#include "quad_past_cylinder.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

Agent doubleIntegrator(const std::string& name, Eigen::Vector4d x0, Eigen::Vector4d goal) {
  Agent a;
  a.name = name;
  a.dynamics_name = "double_integrator";
  a.dynamics = makeDynamics("double_integrator");
  a.x0 = x0;
  a.tracking.goal = goal;
  a.tracking.u_ref = Vector::Zero(2);
  a.tracking.Q = Eigen::Vector4d(1.0, 1.0, 0.1, 0.1).asDiagonal();
  a.tracking.R = Eigen::Vector2d(0.5, 0.5).asDiagonal();
  a.tracking.Qf = Eigen::Vector4d(5.0, 5.0, 1.0, 1.0).asDiagonal();
  return a;
}

// A head-on swap; the soft proximity penalty alone (d_prox 0.6) would let the
// agents pass closer than the hard min_distance of 1 m.
Game swapGame() {
  Game game;
  game.dt = 0.1;
  game.horizon = 40;
  game.integrator = Integrator::kEuler;
  game.agents.push_back(doubleIntegrator("a", {-3.0, 0.05, 0.0, 0.0}, {3.0, 0.0, 0.0, 0.0}));
  game.agents.push_back(doubleIntegrator("b", {3.0, -0.05, 0.0, 0.0}, {-3.0, 0.0, 0.0, 0.0}));
  Coupling coupling;
  coupling.term = std::make_shared<pilqr::ProximityTerm>(0.6);
  coupling.weight_first = coupling.weight_second = 1.0;
  game.couplings.push_back(coupling);
  game.constraints.push_back(makeConstraint(game, "min_distance", TermArguments().with("distance", 1.0), {0, 1}));
  return game;
}

TEST(ConstrainedPlanner, ClosedLoopKeepsTheMinDistance) {
  const Game game = swapGame();
  MpcOptions options;
  options.plan_horizon = 20;
  options.duration = 8.0;
  const MpcRun run = runClosedLoop(game, options);
  EXPECT_EQ(run.infeasible_steps, 0);
  double closest = 1e9;
  for (const auto& x : run.states) closest = std::min(closest, (x.segment(0, 2) - x.segment(4, 2)).norm());
  // The plant is the planner's model: the executed states are plan knots.
  EXPECT_GE(closest, 1.0 - 1e-3);
  // And without the constraint the same loop passes closer: it did matter.
  Game soft = game;
  soft.constraints.clear();
  const MpcRun free_run = runClosedLoop(soft, options);
  double free_closest = 1e9;
  for (const auto& x : free_run.states) free_closest = std::min(free_closest, (x.segment(0, 2) - x.segment(4, 2)).norm());
  EXPECT_LT(free_closest, 0.95);
}

// An unmeetable replan falls back: to the shifted plan where braking can
// wait a step, else (the kept plan drives the pair into each other) to braking.
TEST(ConstrainedPlanner, UnmeetableReplanKeepsTheShiftedPlanOrBrakes) {
  const Game game = swapGame();
  PlannerOptions options;
  options.plan_horizon = 10;
  Planner planner(game, options);
  const Plan& first = planner.update(0.0, game.jointInitialState());
  ASSERT_TRUE(first.replanned);
  ASSERT_EQ(first.status, SolverStatus::kConverged) << statusName(first.status);
  const Vector kept_control = first.controls[1];
  // Measured: the agents 0.3 m apart, at rest, where the kept plan accelerates
  // a towards +x and b towards -x: into each other. Under Euler the next
  // knot's positions do not depend on the controls, so the min_distance
  // cannot hold there and the replan fails.
  ASSERT_GT(kept_control(0), 0.0);
  ASSERT_LT(kept_control(2), 0.0);
  Vector x = game.jointInitialState();
  x.segment(0, 4) << 0.0, 0.0, 0.0, 0.0;
  x.segment(4, 4) << 0.3, 0.0, 0.0, 0.0;
  Vector apart = x;  // the same, but a on the far side of b: the kept plan drives them apart
  apart.segment(0, 4) << 0.3, 0.0, 0.0, 0.0;
  apart.segment(4, 4) << 0.0, 0.0, 0.0, 0.0;
  {
    Planner kept(game, options);
    kept.update(0.0, game.jointInitialState());
    const Plan& second = kept.update(0.1, apart);
    EXPECT_EQ(second.status, SolverStatus::kConstraintViolation);
    EXPECT_FALSE(second.replanned);
    EXPECT_EQ(second.fallback, PlanFallback::kPreviousPlan);
    EXPECT_TRUE(second.controls[0].isApprox(kept_control));
  }
  const Plan& second = planner.update(0.1, x);
  EXPECT_EQ(second.status, SolverStatus::kConstraintViolation);
  EXPECT_FALSE(second.replanned);
  EXPECT_EQ(second.fallback, PlanFallback::kBraking);
  EXPECT_TRUE(second.controls[0].isZero());  // at rest: nothing to brake, held
}

// The quadrotor past a cylinder of radius 0.25 m standing on its straight
// path, planned at dt 0.2 s and replanned at 20 Hz: between two knots it
// moves up to 0.28 m in the plane, and a plan whose knots just clear the
// radius cuts into it between them.
Game constrainedQuadPastCylinder() { return test::quadPastCylinder(0.2, 0.25); }

TEST(ConstrainedPlanner, ObstaclesArePlannedWiderByHalfAStepSoTheMotionBetweenKnotsClearsThem) {
  const Game game = constrainedQuadPastCylinder();
  PlannerOptions options;
  options.plan_horizon = 10;
  const Planner planner(game, options);
  // Half of what 1 m/s per axis covers in the plane in one step of 0.2 s.
  EXPECT_NEAR(planner.game().constraints[0]->arguments().number("radius"), 0.25 + 0.5 * std::sqrt(2.0) * 0.2, 1e-9);

  MpcOptions loop;
  loop.plan_horizon = 10;
  loop.rate = 20.0;
  loop.duration = 6.0;
  const MpcRun run = runClosedLoop(game, loop);
  // The plant report checks the scenario's radius, swept between the 20 Hz states.
  EXPECT_EQ(run.plant.violations.at("obstacle"), 0) << run.plant.max_violation.at("obstacle");
  EXPECT_TRUE(run.reached_goal[0]);
  double closest = 1e9;
  for (const auto& x : run.states) closest = std::min(closest, x.head(2).norm());
  EXPECT_GE(closest, 0.25);
}

// A double integrator's speed is a state: its velocity bounds give the step
// (bottleneck4: |vx|, |vy| <= 2.5 m/s, the corner 3.54 m/s), and the cut its
// executed motion made into a cylinder with the start's speed alone.
TEST(ConstrainedPlanner, TheSpeedBoundReadsVelocityStateBounds) {
  const Game game = loadScenarioFile(test::scenarioPath("bottleneck4.yaml"));
  EXPECT_NEAR(positionSpeedBound(game.agents[0], 2), std::hypot(2.5, 2.5), 1e-9);
  Agent unbounded = game.agents[0];
  unbounded.x_min.resize(0);
  unbounded.x_max.resize(0);
  EXPECT_NEAR(positionSpeedBound(unbounded, 2), 0.0, 1e-12);  // the start's speed only: it starts at rest
}

// A pair's difference moves up to the sum of its agents' steps between knots:
// the separation is planned larger by half of it (4 m/s, dt 0.1 s: 2 m -> 2.4 m).
TEST(ConstrainedPlanner, MinDistanceIsPlannedLargerByHalfThePairsStep) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3_limits.yaml"));
  PlannerOptions options;
  options.plan_horizon = 10;
  const Planner planner(game, options);
  ASSERT_EQ(planner.game().constraints[0]->type(), "min_distance");
  EXPECT_NEAR(planner.game().constraints[0]->arguments().number("distance"), 2.0 + 0.5 * (0.4 + 0.4), 1e-9);
  EXPECT_NEAR(game.constraints[0]->arguments().number("distance"), 2.0, 0.0);  // the scenario's is untouched
}

TEST(ConstrainedPlanner, ConstrainedNonPotentialGameIsRefused) {
  Game game = swapGame();
  game.couplings[0].weight_second = 3.0;
  EXPECT_THROW(Planner(game, PlannerOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace pilqr
