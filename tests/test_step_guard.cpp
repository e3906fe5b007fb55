// SPDX-License-Identifier: BSD-3-Clause
// The guard on a fallback's command (StepGuard, fallback_plan.hpp): a kept
// plan's control, flown from a measured state it was not solved from, must
// not carry the next state over a bound or into an obstacle.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pilqr/dynamics/registry.hpp"
#include "pilqr/game/constraint_set.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/mpc/fallback_plan.hpp"
#include "quad_past_cylinder.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

using pilqr::kInf;

// A double integrator from (-3, 0) at rest to (3, 0), |a| <= 2 per axis and |v| <= 1 per axis.
Game speedBoundedIntegrator() {
  Game game;
  game.dt = 0.1;
  game.horizon = 40;
  Agent a;
  a.name = "di";
  a.dynamics_name = "double_integrator";
  a.dynamics = makeDynamics("double_integrator");
  a.x0 = (Vector(4) << -3.0, 0.0, 0.0, 0.0).finished();
  a.tracking.goal = (Vector(4) << 3.0, 0.0, 0.0, 0.0).finished();
  a.tracking.u_ref = Vector::Zero(2);
  a.tracking.Q = (Vector(4) << 1.0, 1.0, 0.0, 0.0).finished().asDiagonal();
  a.tracking.R = Vector::Constant(2, 1.0).asDiagonal();
  a.tracking.Qf = (Vector(4) << 20.0, 20.0, 5.0, 5.0).finished().asDiagonal();
  a.u_min = Vector::Constant(2, -2.0);
  a.u_max = Vector::Constant(2, 2.0);
  a.x_min = (Vector(4) << -kInf, -kInf, -1.0, -1.0).finished();
  a.x_max = (Vector(4) << kInf, kInf, 1.0, 1.0).finished();
  game.agents.push_back(a);
  return game;
}

TEST(StepGuard, LowersTheControlThatWouldCarryTheSpeedOverItsBoundByNoMoreThanNeeded) {
  const Game game = speedBoundedIntegrator();
  const ConstraintSet rows(game);
  StepGuard guard(game, rows, 0.06);
  const Vector x = (Vector(4) << 0.0, 0.0, 0.95, 0.2).finished();
  Vector u = (Vector(2) << 2.0, 1.0).finished();  // vx would reach 1.15
  EXPECT_NEAR(guard.guard(x, u), 0.0, 0.0);
  // vx + ax dt = 1 (a hair inside): ax = 0.5; ay keeps the bounds and is left alone.
  EXPECT_NEAR(u(0), 0.5, 1e-4);
  EXPECT_LE(x(2) + game.dt * u(0), 1.0);
  EXPECT_DOUBLE_EQ(u(1), 1.0);
  // A control that keeps every bound is not touched.
  Vector kept = (Vector(2) << 0.3, -2.0).finished();
  const Vector before = kept;
  EXPECT_EQ(guard.guard(x, kept), 0.0);
  EXPECT_EQ(kept, before);
  // Out of reach within the control bounds (vx 1.5 needs -5 m/s^2): the least excess, at the bound.
  const Vector fast = (Vector(4) << 0.0, 0.0, 1.5, 0.0).finished();
  Vector braking = (Vector(2) << 0.0, 0.0).finished();
  EXPECT_NEAR(guard.guard(fast, braking), 0.3, 1e-9);
  EXPECT_DOUBLE_EQ(braking(0), -2.0);
}

TEST(StepGuard, KeepsTheNextPositionOutOfAnObstacleWithTheMargin) {
  // The velocity-controlled quadrotor 0.35 m from the cylinder's axis (radius 0.3), flying at it at 1 m/s.
  const Game game = test::quadPastCylinder(0.1, 0.3);
  const ConstraintSet rows(game);
  StepGuard guard(game, rows, 0.06);
  Vector x = Vector::Zero(6);
  x << -0.35, 0.0, 1.0, 0.0, 0.0, 0.0;
  Vector u = Vector::Zero(6);
  u(0) = 1.0;  // would end 0.25 m from the axis: inside
  EXPECT_EQ(guard.guard(x, u), 0.0);
  JointDynamics dynamics(game);
  Vector next(6);
  dynamics.step(x, u, next);
  EXPECT_GE(next.head(2).norm(), 0.3 + 0.06 - 1e-9);
  EXPECT_LT(next.head(2).norm(), 0.3 + 0.06 + 1e-3);  // no further than it needs
}

// A unicycle that cannot reverse (v >= 0), 5 cm short of a wall at x = 1,
// heading into it at 0.6 m/s: the wall's 6 cm margin is out of reach within
// one step, and braking harder than to rest would only reverse. The bound
// comes first: it stops at rest, the wall's excess is what is left.
TEST(StepGuard, NeverTradesABoundForAConstraint) {
  Game game;
  game.dt = 0.1;
  game.horizon = 10;
  Agent a;
  a.name = "car";
  a.dynamics_name = "unicycle";
  a.dynamics = makeDynamics("unicycle");
  a.x0 = (Vector(4) << 0.95, 0.0, 0.0, 0.6).finished();
  a.tracking.goal = Vector::Zero(4);
  a.tracking.u_ref = Vector::Zero(2);
  a.tracking.Q = Vector::Zero(4).asDiagonal();
  a.tracking.R = Vector::Constant(2, 1.0).asDiagonal();
  a.tracking.Qf = Vector::Zero(4).asDiagonal();
  a.u_min = (Vector(2) << -1.0, -20.0).finished();
  a.u_max = (Vector(2) << 1.0, 20.0).finished();
  a.x_min = (Vector(4) << -kInf, -kInf, -kInf, 0.0).finished();
  game.agents.push_back(a);
  game.constraints.push_back(makeConstraint(
      game, "halfplane", TermArguments().with("normal", Eigen::Vector2d(-1.0, 0.0)).with("offset", -1.0), {0}));
  const ConstraintSet rows(game);
  StepGuard guard(game, rows, 0.06);
  Vector u = Vector::Zero(2);  // coasting: x 1.01, past the wall
  const double left = guard.guard(a.x0, u);
  JointDynamics dynamics(game);
  Vector next(4);
  dynamics.step(a.x0, u, next);
  EXPECT_GE(next(3), -1e-6);  // not reversing
  EXPECT_LT(next(0), 1.0);    // it braked: short of the wall
  EXPECT_GT(left, 0.0);       // but not 6 cm short
  EXPECT_NEAR(left, next(0) - 0.94, 1e-9);
}

// The cause it fixes: with replans that never finish (a budget of 1 ns) every
// update falls back to the kept plan, which accelerates to the speed bound;
// flown as solved from speeds the noise raised, its accelerations carried
// the executed speed over the bound (bottleneck4, noise 0.02). Guarded, the
// executed motion keeps it.
TEST(StepGuard, TheKeptPlanFlownFromNoisyStatesKeepsTheSpeedBound) {
  const Game game = speedBoundedIntegrator();
  MpcOptions loop;
  loop.plan_horizon = 30;
  loop.duration = 2.5;
  loop.noise = 0.02;
  loop.solver.time_budget = 1e-9;
  int fallbacks = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    loop.seed = seed;
    const MpcRun run = runClosedLoop(game, loop);
    fallbacks += run.fallbacks[static_cast<int>(PlanFallback::kPreviousPlan)];
    double fastest = 0.0;
    for (const Vector& x : run.states) fastest = std::max({fastest, std::abs(x(2)), std::abs(x(3))});
    EXPECT_LE(fastest, 1.0 + 1e-6) << "seed " << seed;
    EXPECT_EQ(run.plant.violations.at("x_bounds"), 0) << "seed " << seed;
  }
  EXPECT_GT(fallbacks, 20) << "the kept plan was hardly flown: the test shows nothing";
}

}  // namespace
}  // namespace pilqr
