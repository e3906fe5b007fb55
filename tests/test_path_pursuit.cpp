// SPDX-License-Identifier: BSD-3-Clause
// The braking plan steers along the last feasible plan's path (path_pursuit.hpp): a car braking on a curving
// lane with its wheels straight left the lane (onramp_merge with a stalled car: 6-22 cm over a road edge).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "pilqr/dynamics/registry.hpp"
#include "pilqr/mpc/fallback_plan.hpp"
#include "pilqr/mpc/path_pursuit.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

using pilqr::kInf;
constexpr double kRadius = 60.0;  // m: the lane's arc, centred at (0, kRadius), turning left from the origin

// One vehicle at the origin heading along +x at 15 m/s: stopping at 4 m/s^2 takes 28 m, 0.47 rad of the arc.
Game oneVehicle(const std::string& dynamics) {
  Game game;
  game.dt = 0.2;
  game.horizon = 15;
  Agent a;
  a.name = "car";
  a.dynamics_name = dynamics;
  a.dynamics = makeDynamics(dynamics);
  a.x0 = (Vector(4) << 0.0, 0.0, 0.0, 15.0).finished();
  a.tracking.goal = Vector::Zero(4);
  a.tracking.u_ref = Vector::Zero(2);
  a.tracking.Q = Vector::Zero(4).asDiagonal();
  a.tracking.R = Vector::Constant(2, 1.0).asDiagonal();
  a.tracking.Qf = Vector::Zero(4).asDiagonal();
  a.u_min = (Vector(2) << -0.3, -4.0).finished();  // steering (rad, or rad/s), acceleration
  a.u_max = (Vector(2) << 0.3, 3.0).finished();
  a.x_min = (Vector(4) << -kInf, -kInf, -kInf, 0.0).finished();
  game.agents.push_back(a);
  return game;
}

// A plan's states along the arc at 15 m/s, one knot per 3 m (a 15-step plan, 45 m).
std::vector<Vector> arcPlan(int horizon) {
  std::vector<Vector> states;
  for (int k = 0; k <= horizon; ++k) {
    const double angle = 3.0 * k / kRadius;
    const double x = kRadius * std::sin(angle), y = kRadius * (1.0 - std::cos(angle));
    states.push_back((Vector(4) << x, y, angle, 15.0).finished());
  }
  return states;
}

double offArc(const Vector& x) { return std::hypot(x(0), x(1) - kRadius) - kRadius; }

class BrakingAlongThePath : public ::testing::TestWithParam<std::string> {};

TEST_P(BrakingAlongThePath, StaysOnTheCurvingLaneItWasDrivingWithinItsBounds) {
  const Game game = oneVehicle(GetParam());
  const int H = 30;  // long enough to come to rest (19 steps)
  BrakingPlanner braking(game, H);
  std::vector<Vector> states(H + 1, Vector::Zero(4)), controls(H, Vector::Zero(2));

  // Wheels straight (no path): the car leaves the arc by the chord's sagitta, about 6 m.
  braking.plan(game.agents[0].x0, states, controls);
  EXPECT_NEAR(states[H](3), 0.0, 1e-9);
  EXPECT_GT(std::abs(offArc(states[H])), 5.0);

  braking.followPath(arcPlan(15));
  braking.plan(game.agents[0].x0, states, controls);
  double worst = 0.0;
  for (int k = 0; k < H; ++k) {
    worst = std::max(worst, std::abs(offArc(states[k + 1])));
    for (int e = 0; e < 2; ++e) {
      EXPECT_GE(controls[k](e), game.agents[0].u_min(e) - 1e-12) << k;
      EXPECT_LE(controls[k](e), game.agents[0].u_max(e) + 1e-12) << k;
    }
    EXPECT_LE(states[k + 1](3), states[k](3) + 1e-12) << k;  // never faster: the deceleration is kept
  }
  // Pure pursuit cuts a curve by about lookahead^2 / (8 R): 0.11 m at 15 m/s (9 m ahead) on this 60 m arc.
  EXPECT_LT(worst, 0.2);
  EXPECT_NEAR(states[H](3), 0.0, 1e-9);  // at rest
  EXPECT_LT(controls[0](1), -3.99);      // braking at the bound from the first step
  // Aligned with the lane where it stopped: the arc's tangent there.
  const double along = std::atan2(states[H](0), kRadius - states[H](1));
  EXPECT_NEAR(states[H](2), along, 0.05);
}

INSTANTIATE_TEST_SUITE_P(SteeringModels, BrakingAlongThePath, ::testing::Values("bicycle", "unicycle"));

// Past the path's end the path goes on along its last segment: a car 1 m to the right of a short straight path
// joins its line and keeps it.
TEST(PathPursuit, PastTheEndFollowsTheLastSegmentOn) {
  const Game game = oneVehicle("bicycle");
  PathPursuit pursuit(game, 4);
  std::vector<Vector> path;
  for (int k = 0; k < 3; ++k) path.push_back((Vector(4) << 1.0 * k, 1.0, 0.0, 10.0).finished());
  pursuit.setPath(path);
  ASSERT_TRUE(pursuit.follows(0));
  JointDynamics dynamics(game);
  Vector x = (Vector(4) << 0.0, 0.0, 0.0, 10.0).finished(), u(2), next(4);
  for (int k = 0; k < 60; ++k) {
    u << 0.0, 0.0;  // cruising: only the steering is the pursuit's
    pursuit.steer(0, x, u);
    EXPECT_LE(std::abs(u(0)), 0.3 + 1e-12);
    dynamics.step(x, u, next);
    x = next;
  }
  EXPECT_GT(x(0), 100.0);
  EXPECT_NEAR(x(1), 1.0, 0.02);
  EXPECT_NEAR(x(2), 0.0, 0.01);
}

// A plan at rest (every knot at one place) is no path: the wheels stay as the braking control has them.
TEST(PathPursuit, APlanAtRestIsNoPath) {
  const Game game = oneVehicle("bicycle");
  PathPursuit pursuit(game, 4);
  pursuit.setPath(std::vector<Vector>(5, game.agents[0].x0));
  EXPECT_FALSE(pursuit.follows(0));
  Vector u = (Vector(2) << 0.1, -4.0).finished();
  pursuit.steer(0, game.agents[0].x0, u);
  EXPECT_EQ(u(0), 0.1);
}

}  // namespace
}  // namespace pilqr
