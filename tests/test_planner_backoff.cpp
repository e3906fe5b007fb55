// SPDX-License-Identifier: BSD-3-Clause
// The Planner's constraint back-off for closed loops with noise
// (PlannerOptions::constraint_backoff, docs/mpc.md "Noise"): obstacles, walls
// and pair distances planned tighter, and a replan stopped early that cuts
// into the back-off only is flown instead of the kept plan.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pilqr/dynamics/registry.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/mpc/planner.hpp"
#include "quad_past_cylinder.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

double argument(const Planner& planner, const std::string& type, const std::string& name) {
  for (const auto& c : planner.game().constraints)
    if (c->type() == type) return c->arguments().number(name);
  ADD_FAILURE() << "no " << type << " constraint";
  return NAN;
}

// The quadrotor past a cylinder of radius 0.3 m just off its straight path,
// dt 0.1 s, with a wall below the path.
Game quadPastCylinderAndWall(double wall_offset = -10.0) {
  Game game = test::quadPastCylinder(0.1, 0.3);
  // y >= wall_offset: a wall below the path.
  game.constraints.push_back(makeConstraint(
      game, "halfplane", TermArguments().with("normal", Eigen::Vector2d(0.0, 1.0)).with("offset", wall_offset), {0}));
  return game;
}

TEST(PlannerBackoff, ObstaclesWallsAndPairDistancesArePlannedTighterByTheBackoff) {
  const Game game = loadScenarioFile(test::dataPath("doorway6.yaml"));
  PlannerOptions options;
  options.plan_horizon = 5;
  const Planner plain(game, options);
  options.constraint_backoff = 0.06;
  const Planner tight(game, options);
  // On top of the clearance between knots, which the plain planner has alone.
  EXPECT_GT(argument(plain, "obstacle", "radius"), 0.9);
  EXPECT_NEAR(argument(tight, "obstacle", "radius"), argument(plain, "obstacle", "radius") + 0.06, 1e-12);
  EXPECT_NEAR(argument(plain, "halfplane", "offset"), -2.5, 0.0);  // walls have no clearance of their own
  EXPECT_NEAR(argument(tight, "halfplane", "offset"), -2.5 + 0.06, 1e-12);
  // A pair's difference carries both agents' noise.
  EXPECT_NEAR(argument(tight, "min_distance", "distance"),
              argument(plain, "min_distance", "distance") + std::sqrt(2.0) * 0.06, 1e-12);
  EXPECT_NEAR(game.constraints[0]->arguments().number("radius"), 0.9, 0.0);  // the scenario's is untouched
}

TEST(PlannerBackoff, TheBackoffStopsAtTheStart) {
  // The quadrotor starts 0.03 m above the wall: the wall moves up by that, not by the whole back-off.
  const Game game = quadPastCylinderAndWall(0.02);
  PlannerOptions options;
  options.plan_horizon = 5;
  options.constraint_backoff = 0.06;
  const Planner planner(game, options);
  EXPECT_NEAR(argument(planner, "halfplane", "offset"), 0.05, 1e-12);
  EXPECT_THROW(Planner(game, [] {
                 PlannerOptions o;
                 o.constraint_backoff = -0.1;
                 return o;
               }()),
               std::invalid_argument);
}

// The closest the executed states come to the cylinder's axis, less its radius.
double clearance(const MpcRun& run) {
  double closest = std::numeric_limits<double>::infinity();
  for (const auto& x : run.states) closest = std::min(closest, x.head(2).norm() - 0.3);
  return closest;
}

// With noise the plan sits on its tightened boundary and every period's
// noise pushes the measured state across it: without a back-off, the knot
// clearance alone (0.07 m here) is used up and the executed motion cuts into
// the cylinder; with the default back-off (3 x noise) it does not.
TEST(PlannerBackoff, WithNoiseTheBackoffKeepsTheExecutedMotionOutOfTheObstacle) {
  const Game game = quadPastCylinderAndWall();
  MpcOptions loop;
  loop.plan_horizon = 10;
  loop.rate = 20.0;
  loop.duration = 4.0;
  loop.noise = 0.04;
  int without = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    loop.seed = seed;
    loop.constraint_backoff.reset();  // the default: 3 x noise
    const MpcRun run = runClosedLoop(game, loop);
    EXPECT_NEAR(run.constraint_backoff, 3.0 * loop.noise, 1e-12);
    EXPECT_EQ(run.plant.violations.at("obstacle"), 0) << "seed " << seed << ": " << run.plant.max_violation.at("obstacle");
    EXPECT_GT(clearance(run), 0.0) << "seed " << seed;
    loop.constraint_backoff = 0.0;
    without += runClosedLoop(game, loop).plant.violations.at("obstacle");
  }
  EXPECT_GT(without, 0) << "the noise never reached the cylinder without a back-off: the test shows nothing";
}

// A replan out of time from a measured state that noise pushed 3 cm towards
// the cylinder, where the plan touched its tightened boundary: its iterate
// cuts 3 cm into what it plans, which is within a 6 cm back-off and keeps the
// scenario's radius, so it is flown (from where the robot is). Without a
// back-off the same cut makes it infeasible, and the kept plan is flown.
TEST(PlannerBackoff, AReplanOutOfTimeWithinTheBackoffIsFlown) {
  Game game = quadPastCylinderAndWall();
  game.agents[0].x0(0) = -0.7;  // the cylinder within the plan's 1 s
  for (const double backoff : {0.06, 0.0}) {
    PlannerOptions options;
    options.plan_horizon = 10;
    options.rate = 20.0;
    options.constraint_backoff = backoff;
    options.solver.time_budget = 1e-9;  // every update's solve stops at its first check
    Planner planner(game, options);
    const Plan& initial = planner.initialPlan(0.0, game.jointInitialState());  // no budget
    ASSERT_EQ(initial.status, SolverStatus::kConverged);
    // The knot where the initial plan comes closest to the cylinder, and the push towards its axis there.
    const double radius = argument(planner, "obstacle", "radius");
    int closest = 1;
    for (int k = 1; k <= options.plan_horizon; ++k)
      if (initial.states[k].head(2).norm() < initial.states[closest].head(2).norm()) closest = k;
    ASSERT_NEAR(initial.states[closest].head(2).norm(), radius, 2e-3) << "the plan does not touch its boundary";
    const Eigen::Vector2d inwards = -initial.states[closest].head(2).normalized();
    Vector measured = initial.states[0];
    measured.head(2) += 0.03 * inwards;
    const Plan& plan = planner.update(0.0, measured);
    EXPECT_EQ(plan.status, SolverStatus::kTimeBudget);
    if (backoff > 0.0) {
      EXPECT_TRUE(plan.replanned);
      EXPECT_EQ(plan.fallback, PlanFallback::kNone);
      EXPECT_TRUE(plan.states[0].isApprox(measured));  // planned from where the robot is
      for (const auto& x : plan.states) EXPECT_GT(x.head(2).norm(), 0.3);
    } else {
      EXPECT_FALSE(plan.replanned);
      EXPECT_EQ(plan.fallback, PlanFallback::kPreviousPlan);
    }
  }
}

// A push the first knot cannot undo: 9 cm towards the cylinder, where one
// step (0.05 s at up to 1 m/s per axis) moves 7 cm and the plan was
// tightened by 9.5 cm (the knot clearance and the back-off). The replan runs out of outer iterations
// short of what it plans (constraint_violation) by less than the back-off
// tightened it, and keeps the scenario's radius, so it is flown. A road's
// first knot cannot always get back inside its raised margin within one step
// either: onramp_merge (noise 0.02) came back constraint_violation 28 times
// in a row, fell back and braked off the road.
TEST(PlannerBackoff, AReplanShortOfItsTightenedConstraintsWithinTheBackoffIsFlown) {
  Game game = test::quadPastCylinder(0.05, 0.3);
  game.agents[0].x0(0) = -0.5;
  PlannerOptions options;
  options.plan_horizon = 10;
  options.rate = 20.0;
  options.constraint_backoff = 0.06;
  Planner planner(game, options);
  const Plan& initial = planner.initialPlan(0.0, game.jointInitialState());
  ASSERT_EQ(initial.status, SolverStatus::kConverged);
  const double radius = argument(planner, "obstacle", "radius");
  ASSERT_NEAR(radius, 0.3 + 0.5 * std::sqrt(2.0) * 0.05 + 0.06, 1e-9);
  int closest = 1;
  for (int k = 1; k <= options.plan_horizon; ++k)
    if (initial.states[k].head(2).norm() < initial.states[closest].head(2).norm()) closest = k;
  ASSERT_NEAR(initial.states[closest].head(2).norm(), radius, 2e-3);
  Vector measured = initial.states[closest];
  measured.head(2) -= 0.09 * initial.states[closest].head(2).normalized();
  ASSERT_GT(measured.head(2).norm(), 0.3);  // still out of the scenario's cylinder
  const Plan& plan = planner.update(0.0, measured);
  ASSERT_EQ(plan.status, SolverStatus::kConstraintViolation);
  EXPECT_TRUE(plan.replanned);
  EXPECT_EQ(plan.fallback, PlanFallback::kNone);
  EXPECT_TRUE(plan.states[0].isApprox(measured));  // planned from where the robot is
  for (std::size_t k = 1; k < plan.states.size(); ++k) EXPECT_GT(plan.states[k].head(2).norm(), 0.3) << k;
}

}  // namespace
}  // namespace pilqr
