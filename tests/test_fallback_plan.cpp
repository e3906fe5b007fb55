// SPDX-License-Identifier: BSD-3-Clause
// The planner's fallback (fallback_plan.hpp) and the plant report
// (plant_report.hpp): braking within the bounds, the previous plan first,
// distances and penetrations swept between knots, the tunnelling warning.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pilqr/costs/proximity_term.hpp"
#include "field_fixture.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/io/scenario_warnings.hpp"
#include "pilqr/mpc/fallback_plan.hpp"
#include "pilqr/mpc/plant_report.hpp"
#include "pilqr/mpc/planner.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

TEST(BrakingPlan, AUnicycleDeceleratesStraightAheadWithinItsBoundsToRest) {
  Game game = loadScenarioFile(test::scenarioPath("intersection3_limits.yaml"));
  const int H = 20;
  BrakingPlanner braking(game, H);
  std::vector<Vector> states(H + 1, Vector::Zero(game.stateDim())), controls(H, Vector::Zero(game.controlDim()));
  braking.plan(game.jointInitialState(), states, controls);
  for (int i = 0; i < game.agentCount(); ++i) {
    const Agent& a = game.agents[i];
    const int o = game.stateOffset(i), c = game.controlOffset(i);
    ASSERT_GT(states[0](o + 3), 0.0);
    EXPECT_LT(controls[0](c + 1), 0.0);  // it brakes: no zero command
    for (int k = 0; k < H; ++k) {
      for (int e = 0; e < 2; ++e) {
        EXPECT_GE(controls[k](c + e), a.u_min(e) - 1e-12);
        EXPECT_LE(controls[k](c + e), a.u_max(e) + 1e-12);
      }
      EXPECT_EQ(controls[k](c), 0.0);                                // straight ahead
      EXPECT_LE(states[k + 1](o + 3), states[k](o + 3) + 1e-12);     // never faster
      EXPECT_GE(states[k + 1](o + 3), -1e-12);                       // never backwards
      EXPECT_NEAR(states[k + 1](o + 2), states[0](o + 2), 1e-12);    // heading kept
    }
    EXPECT_NEAR(states[H](o + 3), 0.0, 1e-9);  // at rest
  }
}

TEST(BrakingPlan, AKinematicQuadrotorHoldsItsPosition) {
  Game game = loadScenarioFile(test::scenarioPath("quad_swap.yaml"));
  BrakingPlanner braking(game, 5);
  std::vector<Vector> states(6, Vector::Zero(game.stateDim())), controls(5, Vector::Zero(game.controlDim()));
  braking.plan(game.jointInitialState(), states, controls);
  for (const auto& x : states) EXPECT_TRUE(x.isApprox(game.jointInitialState()));
}

// The kept plan followed from where the plant is: its controls read a
// fraction of a step along (between two replans at 2 / dt), its feedback
// gains correct the deviation, each agent's control stays in its bounds,
// and the states are the dynamics' rollout of those controls.
TEST(PlanTracking, FollowsTheKeptPlanByItsGainsWithinTheBounds) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3_limits.yaml"));
  const int H = 4, n = game.stateDim(), m = game.controlDim();
  JointDynamics dynamics(game);
  std::vector<Vector> ref_x(H + 1, game.jointInitialState()), ref_u(H, Vector::Zero(m));
  for (int k = 0; k < H; ++k) {
    for (int j = 0; j < m; ++j) ref_u[k](j) = 0.1 * (k + 1) * (j % 2 ? -1.0 : 1.0);
    dynamics.step(ref_x[k], ref_u[k], ref_x[k + 1]);
  }
  PlanTracker tracker(game, H);
  std::vector<Vector> x(H + 1, Vector::Zero(n)), u(H, Vector::Zero(m));
  const auto rolledOut = [&] {
    for (int k = 0; k < H; ++k) {
      Vector next(n);
      dynamics.step(x[k], u[k], next);
      EXPECT_LT((next - x[k + 1]).norm(), 1e-12) << k;
    }
  };
  // On the plan, at its knots, open loop: the plan itself.
  tracker.track(ref_x[0], 0.0, ref_x, ref_u, {}, x, u);
  for (int k = 0; k < H; ++k) EXPECT_TRUE(u[k].isApprox(ref_u[k])) << k;
  for (int k = 0; k <= H; ++k) EXPECT_LT((x[k] - ref_x[k]).norm(), 1e-12) << k;
  // Half a step in: each control blends into the next (the last repeats).
  tracker.track(ref_x[0], 0.5, ref_x, ref_u, {}, x, u);
  for (int k = 0; k < H; ++k) EXPECT_TRUE(u[k].isApprox(0.5 * ref_u[k] + 0.5 * ref_u[std::min(k + 1, H - 1)])) << k;
  rolledOut();
  // Off the plan, with gains: u = u_ref + K (x - x_ref), clamped into the agents' bounds.
  std::vector<Matrix> gains(H, Matrix::Zero(m, n));
  for (auto& K : gains) K(1, 3) = -0.5;  // car1's acceleration against its speed error
  Vector start = ref_x[0];
  start(3) += 0.4;  // car1 0.4 m/s faster than planned
  tracker.track(start, 0.0, ref_x, ref_u, gains, x, u);
  EXPECT_NEAR(u[0](1), ref_u[0](1) - 0.5 * 0.4, 1e-12);
  EXPECT_TRUE(u[0].tail(m - 2).isApprox(ref_u[0].tail(m - 2)));
  rolledOut();
  start(3) = ref_x[0](3) + 1e3;  // far off: the feedback saturates at car1's bound
  tracker.track(start, 0.0, ref_x, ref_u, gains, x, u);
  EXPECT_DOUBLE_EQ(u[0](1), game.agents[0].u_min(1));
  for (int k = 0; k < H; ++k)
    for (int i = 0; i < game.agentCount(); ++i) {
      const auto ui = u[k].segment(game.controlOffset(i), game.agents[i].dynamics->controlDim());
      EXPECT_TRUE((ui.array() >= game.agents[i].u_min.array() - 1e-12).all());
      EXPECT_TRUE((ui.array() <= game.agents[i].u_max.array() + 1e-12).all());
    }
}

TEST(PlannerFallback, ThePreviousPlanShiftedFirstThenBrakingNeverZero) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3_limits.yaml"));
  PlannerOptions options;
  options.plan_horizon = 10;
  Planner planner(game, options);
  const Plan& first = planner.update(0.0, game.jointInitialState());
  ASSERT_TRUE(first.replanned);
  EXPECT_EQ(first.fallback, PlanFallback::kNone);
  const std::vector<Vector> solved = first.controls;

  // A measurement the solver cannot plan from (its rollout exceeds the divergence limit).
  Vector wild = game.jointInitialState();
  wild(0) = 1e9;
  const Plan& second = planner.update(game.dt, wild);
  EXPECT_FALSE(second.replanned);
  EXPECT_EQ(second.fallback, PlanFallback::kPreviousPlan);
  for (int k = 0; k + 1 < options.plan_horizon; ++k) EXPECT_TRUE(second.controls[k].isApprox(solved[k + 1]));

  // Once the previous plan is used up: braking, inside the bounds, from the measured state.
  for (int step = 2; step <= options.plan_horizon + 1; ++step) planner.update(step * game.dt, wild);
  const Plan& late = planner.plan();
  EXPECT_EQ(late.fallback, PlanFallback::kBraking);
  EXPECT_TRUE(late.states[0].isApprox(wild));
  for (int i = 0; i < game.agentCount(); ++i) EXPECT_LT(late.command(game, i)(1), 0.0);  // decelerating
  const auto& counts = planner.fallbackCounts();
  EXPECT_EQ(counts[0], 1);
  EXPECT_EQ(counts[1] + counts[2], options.plan_horizon + 1);
  EXPECT_GT(counts[1], 0);
  EXPECT_GT(counts[2], 0);
}

Game crossingWithConstraints() {
  Game game = test::mergingCrossing();
  game.constraints = {
      makeConstraint(game, "min_distance", TermArguments().with("distance", 0.5), {0, 1}),
      makeConstraint(game, "obstacle", TermArguments().with("center", Eigen::Vector2d(10.0, 10.0)).with("radius", 1.0),
                     {2})};
  return game;
}

Vector positions(const Game& game, double ax, double ay, double bx, double by, double cx, double cy) {
  Vector x = game.jointInitialState();
  const double p[3][2] = {{ax, ay}, {bx, by}, {cx, cy}};
  for (int i = 0; i < 3; ++i) x.segment(game.stateOffset(i), 2) << p[i][0], p[i][1];
  return x;
}

TEST(PlantReport, SweepsBetweenKnotsWhereTheKnotsAloneLookClear) {
  const Game game = crossingWithConstraints();
  PlantMonitor monitor(game, 0.1);
  // a and b cross through the same point, c passes through the obstacle; every knot is clear.
  monitor.observe(positions(game, -1, 0, 0, -1, 8, 10));
  monitor.observe(positions(game, 1, 0, 0, 1, 12, 10));
  const PlantReport& r = monitor.report();
  EXPECT_EQ(r.steps, 1);
  EXPECT_NEAR(r.min_knot_distance, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(r.min_swept_distance, 0.0, 1e-9);
  EXPECT_EQ(r.collisions, 1);
  EXPECT_NEAR(r.max_violation.at("min_distance"), 0.5, 1e-6);
  EXPECT_NEAR(r.max_violation.at("obstacle"), 1.0, 1e-6);
  EXPECT_EQ(r.violations.at("obstacle"), 1);
  EXPECT_TRUE(r.violated());
  EXPECT_EQ(r.worst.type, "obstacle");
  EXPECT_EQ(r.worst.agents, std::vector<int>({2}));

  // Apart all the way: nothing to report.
  PlantMonitor clear(game, 0.1);
  clear.observe(positions(game, -3, 0, 0, -3, 8, 13));
  clear.observe(positions(game, -2, 0, 0, -2, 12, 13));
  EXPECT_FALSE(clear.report().violated());
  EXPECT_EQ(clear.report().collisions, 0);
}

TEST(PlantReport, ControlBoundsAndPeakAcceleration) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3_limits.yaml"));
  PlantMonitor monitor(game, 0.5);
  Vector x = game.jointInitialState();
  Vector u = Vector::Zero(game.controlDim());
  monitor.observe(x);
  u(1) = 3.0;  // agent 0's acceleration bound is 2
  x(0) += 1.0;
  monitor.observe(x, u);
  x(0) += 3.0;  // position steps 1 m then 3 m over 0.5 s: second difference 2 m / 0.25 s^2
  monitor.observe(x, Vector::Zero(game.controlDim()));
  const PlantReport& r = monitor.report();
  EXPECT_NEAR(r.max_violation.at("u_bounds"), 1.0, 1e-12);
  EXPECT_EQ(r.worst.agents, std::vector<int>({0}));
  EXPECT_NEAR(r.peak_acceleration[0], 8.0, 1e-9);
  EXPECT_NEAR(r.peak_acceleration[1], 0.0, 1e-12);
}

// A unicycle turning at omega and speeding up at a, a bicycle at a steering angle, a double integrator pushed
// at an angle to its velocity: their accelerations along and across the heading are a and v omega, a and
// v^2 tan(delta) / L, and the control's components along and across the velocity; each peak is the largest over
// both ends of every interval.
TEST(PlantReport, PeakAccelerationsAlongAndAcrossTheHeading) {
  const Game game = loadScenarioString(R"(
dt: 0.1
horizon: 10
agents:
  - {name: uni, dynamics: unicycle, x0: [0, 0, 0.3, 2], goal: [0, 0, 0, 0], Q: [1, 1, 0, 0], R: [1, 1]}
  - {name: bike, dynamics: bicycle, params: {wheelbase: 2.0}, x0: [0, 9, 1.0, 3], goal: [0, 9, 0, 0],
     Q: [1, 1, 0, 0], R: [1, 1]}
  - {name: point, dynamics: double_integrator, x0: [9, 0, 0, 1], goal: [9, 0, 0, 0], Q: [1, 1, 0, 0], R: [1, 1]}
)");
  PlantMonitor monitor(game, 0.1);
  Vector x = game.jointInitialState();
  monitor.observe(x);
  Vector u(6);
  u << 0.5, -1.5, 0.2, 1.0, 3.0, 4.0;  // uni: omega, a; bike: delta, a; point: ax, ay
  Vector next = x;
  next(3) += 0.1 * u(1);  // the unicycle's speed at the interval's end: 1.85 m/s
  next(7) += 0.1 * u(3);  // the bicycle's: 3.1 m/s
  monitor.observe(next, u);
  const PlantReport& r = monitor.report();
  EXPECT_NEAR(r.peak_longitudinal_acceleration[0], 1.5, 1e-12);
  EXPECT_NEAR(r.peak_lateral_acceleration[0], 2.0 * 0.5, 1e-12);  // the larger speed, at the start
  EXPECT_NEAR(r.peak_longitudinal_acceleration[1], 1.0, 1e-12);
  EXPECT_NEAR(r.peak_lateral_acceleration[1], 3.1 * 3.1 * std::tan(0.2) / 2.0, 1e-12);
  // The double integrator's velocity (0, 1) points along +y: (3, 4) is 4 along it and 3 across.
  EXPECT_NEAR(r.peak_longitudinal_acceleration[2], 4.0, 1e-12);
  EXPECT_NEAR(r.peak_lateral_acceleration[2], 3.0, 1e-12);
  monitor.reset();
  EXPECT_EQ(monitor.report().peak_lateral_acceleration[1], 0.0);
}

TEST(ScenarioWarnings, TunnellingWhenAKnotStepExceedsDProx) {
  Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  auto mentions = [](const std::vector<std::string>& w) {
    for (const auto& line : w)
      if (line.find("tunnelling") != std::string::npos) return true;
    return false;
  };
  EXPECT_FALSE(mentions(scenarioWarnings(game)));
  game.dt = 10.0;
  EXPECT_TRUE(mentions(scenarioWarnings(game)));
}

// onramp_merge's cars need 5 s (25 steps of 0.2 s, 50 m) to brake from 20 m/s at 4 m/s^2; its plans last 15 steps.
TEST(ScenarioWarnings, PlansShorterThanTheStoppingTime) {
  Game game = loadScenarioFile(test::scenarioPath("onramp_merge.yaml"));
  auto stopping = [](const Game& g) {
    std::vector<std::string> lines;
    for (const auto& line : scenarioWarnings(g))
      if (line.find("to brake to rest") != std::string::npos) lines.push_back(line);
    return lines;
  };
  ASSERT_EQ(game.mpc_defaults.horizon_steps.value_or(0), 15);
  const auto lines = stopping(game);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[0].find("agent 'lead' needs 5 s (50 m)"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("plans of 25 steps"), std::string::npos) << lines[0];
  game.mpc_defaults.horizon_steps = 25;
  EXPECT_TRUE(stopping(game).empty());
  // Without hard constraints nothing lies beyond a plan that it must stop for.
  game.mpc_defaults.horizon_steps = 15;
  game.constraints.clear();
  EXPECT_TRUE(stopping(game).empty());
}

}  // namespace
}  // namespace pilqr
