// SPDX-License-Identifier: BSD-3-Clause
// Receding horizon in closed loop: the paper's experiments in simulation.
#include <gtest/gtest.h>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

MpcOptions mpcOptionsFor(const Game& game) {
  MpcOptions o;
  o.plan_horizon = game.mpc_defaults.horizon_steps.value_or(game.horizon);
  o.rate = game.mpc_defaults.rate;
  return o;
}

bool allReached(const MpcRun& run) {
  for (bool r : run.reached_goal)
    if (!r) return false;
  return true;
}

TEST(Mpc, IntersectionReachesGoalsKeepingApartAndReplaysExactly) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  const MpcOptions options = mpcOptionsFor(game);
  ASSERT_EQ(options.plan_horizon, 10);  // the paper's 1 s at dt 0.1 s
  const MpcRun run = runClosedLoop(game, options);
  EXPECT_TRUE(allReached(run));
  EXPECT_EQ(run.failed_steps, 0);
  EXPECT_GE(run.min_distance, 1.5);  // the stated safety margin (d_prox 2.4 m)
  // The plant is the planner's own discrete model: the run replays from x0.
  const std::vector<Vector> replay = rollout(game, game.jointInitialState(), run.controls);
  for (size_t k = 0; k < replay.size(); ++k) EXPECT_LT((replay[k] - run.states[k]).norm(), 1e-12);
  EXPECT_EQ(static_cast<int>(run.plans.size()), run.steps);
  EXPECT_EQ(static_cast<int>(run.plans.front().states.size()), options.plan_horizon + 1);
}

// A goal weighs only some position entries: the others are "don't care". Two cars drive east at 2 m/s, one
// with a goal that weighs only y (its lane, y = 1, which it reaches by turning in), the other weighing nothing
// (always there): the run stops once the first is within the tolerance of y = 1, wherever x is, and a
// goal weighing x as well would not be reached then.
TEST(Mpc, GoalTestUsesOnlyTheWeighedPositionEntries) {
  const std::string scenario = R"(
dt: 0.1
horizon: 30
agents:
  - {name: turning, dynamics: unicycle, x0: [0, 0, 0, 2], goal: [50, 1, 0, 2], Q: [0, 2, 0, 1], R: [1, 1],
     Qf: [0, 20, 0, 1]}
  - {name: cruising, dynamics: unicycle, x0: [0, 5, 0, 2], goal: [50, 5, 0, 2], Q: [0, 0, 0, 1], R: [1, 1]}
mpc: {horizon_steps: 20}
)";
  const Game game = loadScenarioString(scenario);
  MpcOptions options = mpcOptionsFor(game);
  options.duration = 6.0;
  const MpcRun run = runClosedLoop(game, options);
  ASSERT_TRUE(allReached(run));
  const Vector& last = run.states.back();
  EXPECT_LE(std::abs(last(1) - 1.0), 0.1);
  EXPECT_LT(last(0), 40.0);              // far from the goal's x, which it does not weigh
  EXPECT_LT(run.steps * run.plant_dt, 5.9);  // stopped before the duration
  // Weighing x as well (lightly: it hardly pulls), x = 50 is not reached within the 6 s.
  std::string with_x = scenario;
  with_x.replace(with_x.find("Q: [0, 2, 0, 1]"), 15, "Q: [1e-3, 2, 0, 1]");
  const Game weighs_x = loadScenarioString(with_x);
  const MpcRun full = runClosedLoop(weighs_x, options);
  EXPECT_FALSE(full.reached_goal[0]);
  EXPECT_TRUE(full.reached_goal[1]);  // cruising weighs nothing: always there
  EXPECT_NEAR(full.steps * full.plant_dt, 6.0, 1e-9);
}

class QuadExperiment : public ::testing::TestWithParam<std::string> {};

// Both quadcopters reach their goals, never closer than 0.4 m (d_prox 0.6 m),
// and pass each other at different altitudes, as on the Crazyflies.
TEST_P(QuadExperiment, SeparatesInAltitude) {
  const Game game = loadScenarioFile(test::scenarioPath(GetParam()));
  const MpcOptions options = mpcOptionsFor(game);
  ASSERT_TRUE(options.rate.has_value());
  EXPECT_DOUBLE_EQ(*options.rate, 20.0);
  const MpcRun run = runClosedLoop(game, options);
  EXPECT_TRUE(allReached(run));
  EXPECT_EQ(run.failed_steps, 0);
  EXPECT_GE(run.min_distance, 0.4);
  size_t closest = 0;
  double best = 1e9;
  for (size_t k = 0; k < run.states.size(); ++k) {
    const double d = (run.states[k].segment(0, 3) - run.states[k].segment(6, 3)).norm();
    if (d < best) {
      best = d;
      closest = k;
    }
  }
  EXPECT_GT(std::abs(run.states[closest](2) - run.states[closest](8)), 0.2) << "altitude separation at the closest approach";
}

INSTANTIATE_TEST_SUITE_P(Paper, QuadExperiment, ::testing::Values("quad_swap.yaml", "quad_diagonal.yaml"));

TEST(Mpc, NoCollisionUnderProcessNoise) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    MpcOptions options = mpcOptionsFor(game);
    options.noise = 0.02;
    options.seed = seed;
    options.goal_tolerance = 0.3;
    const MpcRun run = runClosedLoop(game, options);
    EXPECT_GE(run.min_distance, 1.0) << "seed " << seed;
    for (const auto& u : run.controls) ASSERT_TRUE(u.allFinite());
    EXPECT_EQ(run.failed_steps, 0) << "seed " << seed;
  }
}

TEST(Mpc, WarmStartNeedsFewerIterations) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  MpcOptions warm = mpcOptionsFor(game), cold = warm;
  cold.warm_start = false;
  warm.duration = cold.duration = 3.0;  // same number of replans for both
  warm.goal_tolerance = cold.goal_tolerance = 1e-6;
  const MpcRun a = runClosedLoop(game, warm), b = runClosedLoop(game, cold);
  ASSERT_EQ(a.iterations.size(), b.iterations.size());
  long warm_total = 0, cold_total = 0;
  for (size_t i = 0; i < a.iterations.size(); ++i) {
    warm_total += a.iterations[i];
    cold_total += b.iterations[i];
  }
  EXPECT_LT(warm_total, 0.7 * cold_total) << warm_total << " vs " << cold_total;
}

TEST(Mpc, WaypointsAreTheFirstPlannedStates) {
  const Game game = loadScenarioFile(test::scenarioPath("quad_swap.yaml"));
  std::vector<Waypoint> waypoints;
  const MpcRun run = runClosedLoop(game, mpcOptionsFor(game), [&](const Waypoint& w) { waypoints.push_back(w); });
  ASSERT_EQ(waypoints.size(), run.plans.size() * 2);
  for (size_t r = 0; r < run.plans.size(); ++r)
    for (int i = 0; i < 2; ++i) {
      const Waypoint& w = waypoints[2 * r + i];
      const Vector& planned = run.plans[r].states[1];
      EXPECT_EQ(w.agent, i);
      EXPECT_DOUBLE_EQ(w.time, run.plans[r].time);
      EXPECT_DOUBLE_EQ(w.x, planned(6 * i + 0));
      EXPECT_DOUBLE_EQ(w.z, planned(6 * i + 2));
      EXPECT_DOUBLE_EQ(w.yaw, planned(6 * i + 5));
    }
}

// A solve that fails keeps the shifted previous plan: commands stay finite
// and the failure is counted. A failed replan is one whose plan is not flown:
// out of iterations with a feasible iterate (the unconstrained intersection's
// one-iteration replans) it is flown and is no failure; out of iterations with
// the separation not yet met (intersection3_limits, one inner and one outer
// iteration, no initial plan) a fallback is flown and each one counts.
TEST(Mpc, FailedSolvesKeepFiniteCommands) {
  const Game plain = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  MpcOptions options = mpcOptionsFor(plain);
  options.solver.max_iterations = 1;
  options.duration = 2.0;
  const MpcRun capped = runClosedLoop(plain, options);
  EXPECT_EQ(capped.failed_steps, 0);
  EXPECT_EQ(capped.fallbacks[static_cast<int>(PlanFallback::kNone)], static_cast<int>(capped.plans.size()));

  const Game game = loadScenarioFile(test::scenarioPath("intersection3_limits.yaml"));
  options = mpcOptionsFor(game);
  options.solver.max_iterations = 1;
  options.solver.max_outer_iterations = 1;
  options.initial_plan = false;
  options.duration = 2.0;
  const MpcRun run = runClosedLoop(game, options);
  EXPECT_GT(run.failed_steps, 0);
  int fell_back = 0;
  for (const auto& plan : run.plans) fell_back += plan.fallback != PlanFallback::kNone;
  EXPECT_EQ(run.failed_steps, fell_back);
  for (const auto& u : run.controls) ASSERT_TRUE(u.allFinite());
  for (const auto& x : run.states) ASSERT_TRUE(x.allFinite());
}

}  // namespace
}  // namespace pilqr
