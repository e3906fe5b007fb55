// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// A test game of the constrained receding-horizon suites: a velocity-controlled
// quadrotor (1 m/s per axis) flying along y = 0.05 past a vertical cylinder of
// radius `radius` at the origin, from x = -1.5 to 1.5, at 1 m height.
#include <cmath>
#include <limits>

#include "pilqr/dynamics/registry.hpp"
#include "pilqr/game/game.hpp"

namespace pilqr::test {

inline Game quadPastCylinder(double dt, double radius) {
  Game game;
  game.dt = dt;
  game.horizon = 15;
  Agent a;
  a.name = "cf";
  a.dynamics_name = "quadrotor6d";
  a.dynamics = makeDynamics("quadrotor6d");
  a.x0 = (Vector(6) << -1.5, 0.05, 1.0, 0.0, 0.0, 0.0).finished();
  a.tracking.goal = (Vector(6) << 1.5, 0.05, 1.0, 0.0, 0.0, 0.0).finished();
  a.tracking.u_ref = Vector::Zero(6);
  a.tracking.Q = Vector::Constant(6, 1.0).asDiagonal();
  a.tracking.R = Vector::Constant(6, 1.0).asDiagonal();
  a.tracking.Qf = Vector::Constant(6, 10.0).asDiagonal();
  const double inf = std::numeric_limits<double>::infinity();
  a.u_min = (Vector(6) << -1.0, -1.0, -1.0, -inf, -inf, -inf).finished();
  a.u_max = (Vector(6) << 1.0, 1.0, 1.0, inf, inf, inf).finished();
  game.agents.push_back(a);
  game.constraints.push_back(makeConstraint(
      game, "obstacle", TermArguments().with("center", Eigen::Vector2d(0.0, 0.0)).with("radius", radius), {0}));
  return game;
}

}  // namespace pilqr::test
