// SPDX-License-Identifier: BSD-3-Clause
// A kept plan need not end at rest, nor clear of what lies beyond it: the
// previous-plan fallback brakes as soon as braking one step later would stop
// less clear of the scenario's hard constraints (Planner::fallBack,
// BrakingPlanner::brakingExcess).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pilqr/dynamics/registry.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/mpc/fallback_plan.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

using pilqr::kInf;

// A car (unicycle) at 10 m/s on y = 0 towards a post of radius 1 m at x = 5; it keeps its speed and its line
// (its goal along x is 100 m on, weighed as a marker only). It brakes at up to 4 m/s^2 and cannot reverse:
// 12.5 m to stop.
Game carTowardsAPost() {
  Game game;
  game.dt = 0.2;
  game.horizon = 8;
  Agent a;
  a.name = "car";
  a.dynamics_name = "unicycle";
  a.dynamics = makeDynamics("unicycle");
  a.x0 = (Vector(4) << -20.0, 0.0, 0.0, 10.0).finished();
  a.tracking.goal = (Vector(4) << 100.0, 0.0, 0.0, 10.0).finished();  // x: a marker, far beyond the post
  a.tracking.u_ref = Vector::Zero(2);
  a.tracking.Q = (Vector(4) << 1e-3, 1.0, 1.0, 1.0).finished().asDiagonal();
  a.tracking.R = Vector::Constant(2, 1.0).asDiagonal();
  a.tracking.Qf = (Vector(4) << 1e-3, 1.0, 1.0, 1.0).finished().asDiagonal();
  a.u_min = (Vector(2) << -1.0, -4.0).finished();
  a.u_max = (Vector(2) << 1.0, 2.0).finished();
  a.x_min = (Vector(4) << -kInf, -kInf, -kInf, 0.0).finished();
  game.agents.push_back(a);
  game.constraints.push_back(makeConstraint(
      game, "obstacle", TermArguments().with("center", Eigen::Vector2d(5.0, 0.0)).with("radius", 1.0), {0}));
  return game;
}

TEST(BrakingExcess, BrakingNowStopsClearWhereBrakingAStepLaterDoesNot) {
  const Game game = carTowardsAPost();
  const ConstraintSet rows(game);
  BrakingPlanner braking(game, 8);
  // 12.5 m of braking from 16 m short of the post's edge: clear. One step of 10 m/s first (2 m): still clear;
  // from 14 m short, braking after a step ends 0.52 m into it (12.52 m: the last 0.4 m/s are braked at 2 m/s^2).
  Vector x = game.agents[0].x0;
  x(0) = 5.0 - 1.0 - 16.0;
  const Vector cruise = Vector::Zero(2);
  EXPECT_EQ(braking.brakingExcess(x, rows), 0.0);
  EXPECT_EQ(braking.brakingExcess(x, rows, &cruise), 0.0);
  x(0) = 5.0 - 1.0 - 14.0;
  EXPECT_EQ(braking.brakingExcess(x, rows), 0.0);
  EXPECT_NEAR(braking.brakingExcess(x, rows, &cruise), 0.52, 1e-9);
}

TEST(BrakingExcess, EachAgentGetsTheExcessOfItsOwnRowsAndBothAgentsOfAPairTheirs) {
  // Two cars towards the post side by side, 10 m apart: the first 14 m short of it (braking after a step ends
  // 0.52 m in, as above), the second 30 m short (clear either way). Braking decides per agent (Planner::brakeInTime).
  Game game = carTowardsAPost();
  Agent second = game.agents[0];
  second.name = "second";
  second.x0(1) = 10.0;
  second.tracking.goal(1) = 10.0;
  game.agents.push_back(second);
  game.constraints.clear();
  game.constraints.push_back(makeConstraint(
      game, "obstacle", TermArguments().with("center", Eigen::Vector2d(5.0, 0.0)).with("radius", 1.0), {0}));
  game.constraints.push_back(makeConstraint(
      game, "obstacle", TermArguments().with("center", Eigen::Vector2d(5.0, 10.0)).with("radius", 1.0), {1}));
  BrakingPlanner braking(game, 8);
  Vector x = game.jointInitialState();
  x(0) = 5.0 - 1.0 - 14.0;
  x(4) = 5.0 - 1.0 - 30.0;
  const Vector cruise = Vector::Zero(4);
  Vector per_agent(2);
  const double largest = braking.brakingExcess(x, ConstraintSet(game), &cruise, 0.0, true, &per_agent);
  EXPECT_NEAR(per_agent(0), 0.52, 1e-9);
  EXPECT_EQ(per_agent(1), 0.0);
  EXPECT_EQ(largest, per_agent(0));
  // A hard pair row counts for both of its agents: 12 m apart against a min_distance of 12.5.
  game.constraints.push_back(
      makeConstraint(game, "min_distance", TermArguments().with("distance", 12.5), {0, 1}));
  x(0) = x(4);
  x(1) = 0.0;
  x(5) = 12.0;
  braking.brakingExcess(x, ConstraintSet(game), nullptr, 0.0, true, &per_agent);
  EXPECT_GT(per_agent(0), 0.0);
  EXPECT_EQ(per_agent(0), per_agent(1));
  braking.brakingExcess(x, ConstraintSet(game), nullptr, 0.0, false, &per_agent);  // own rows only
  EXPECT_EQ(per_agent(0), 0.0);
  EXPECT_EQ(per_agent(1), 0.0);
}

// The plans see 1.6 s (16 m) ahead and every replan is cut short at its
// first check (a budget of 1 ns): each one is the warm start rolled out, and
// once that reaches the post it is infeasible and the kept plan, cruising,
// is flown. Flown to its end (8 steps, 16 m) before braking, the car ran
// into the post; braking when braking later would not stop clear, it stops
// short of it.
TEST(BrakeInTime, TheKeptPlanIsLeftForBrakingWhileBrakingStillStopsClear) {
  const Game game = carTowardsAPost();
  MpcOptions loop;
  loop.plan_horizon = 8;
  loop.duration = 5.0;
  loop.solver.time_budget = 1e-9;
  const MpcRun run = runClosedLoop(game, loop);
  EXPECT_GT(run.fallbacks[static_cast<int>(PlanFallback::kPreviousPlan)], 0);
  EXPECT_GT(run.fallbacks[static_cast<int>(PlanFallback::kBraking)], 0);
  double closest = kInf;
  for (const Vector& x : run.states) closest = std::min(closest, (x.head(2) - Eigen::Vector2d(5.0, 0.0)).norm());
  EXPECT_GE(closest, 1.0 - 1e-9);
  EXPECT_EQ(run.plant.violations.at("obstacle"), 0) << run.plant.max_violation.at("obstacle");
  EXPECT_NEAR(run.states.back()(3), 0.0, 1e-9);  // at rest, before the post
  EXPECT_LT(run.states.back()(0), 4.0);
}

}  // namespace
}  // namespace pilqr
