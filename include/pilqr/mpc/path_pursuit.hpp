// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Steering that keeps a braking vehicle on the path it was driving: the
// braking plan (fallback_plan.hpp) decelerates along the heading, and with
// the wheels straight a car braking on a curving lane leaves it (the
// stalled-car merge: 6-22 cm over a road edge). PathPursuit follows the last
// feasible plan's positions by pure pursuit: the curvature of the arc from
// the agent's position, tangent to its heading, through the point a lookahead
// distance further along the path; past the path's end the path goes on
// straight along its last segment. Unicycles (yaw rate = v kappa) and
// bicycles (tan delta = L kappa) steer; other models have no steering here.
#include <vector>

#include "pilqr/game/game.hpp"

namespace pilqr {

class PathPursuit {
 public:
  // Paths of up to `horizon` + 1 points per agent (sized once).
  PathPursuit(const Game& game, int horizon);  // `game` must outlive the pursuit
  PathPursuit(Game&&, int) = delete;
  // Each steerable agent's path: its positions in `states` (joint states, at most horizon + 1), points
  // closer than 1 mm to the last kept one left out. A path of fewer than two points is none. No heap use.
  void setPath(const std::vector<Vector>& states);
  // Whether agent i has a path and a steering entry.
  bool follows(int agent) const;
  // Agent i's steering entry of u (its bounds applied) towards its path, from state x, with the speed the
  // step from x will have on average (its acceleration already in u). No effect without a path.
  void steer(int agent, const ConstVectorRef& x, VectorRef u) const;
  // The lookahead distance at speed v: what the path is followed over.
  double lookahead(int agent, double speed) const;

 private:
  enum class Steering { kNone, kYawRate, kWheelAngle };
  struct AgentPath {
    Steering steering = Steering::kNone;
    double wheelbase = 0.0;
    double u_min = 0.0, u_max = 0.0;  // the steering entry's bounds (infinite: none)
    Matrix points;                    // 2 x (horizon + 1)
    int count = 0;
  };
  // The point `distance` along the path from the projection of p onto it.
  Eigen::Vector2d ahead(const AgentPath& path, const Eigen::Vector2d& p, double distance) const;

  const Game* game_;
  std::vector<AgentPath> paths_;
};

}  // namespace pilqr
