// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The side on which an agent passes a round obstacle: a class of equilibria
// that the pairs' topology (topology.hpp) does not see. An agent whose path
// leads through an obstacle goes round it left or right, and the two are
// distinct local minima of the potential (the enumeration's outside audit,
// scripts/equilibria_audit.py, met one that neither the pairs' classes nor
// the perturbed starts reached). The enumeration flips each such pass of
// its best equilibrium so far, by a short guided solve, and solves again.
#include <vector>

#include "pilqr/equilibria/topology_seeds.hpp"
#include "pilqr/game/game.hpp"

namespace pilqr {

struct ObstaclePass {
  int agent = 0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // the obstacle's (x, y)
  double radius = 0.0;
  int step = 0;              // knot of the agent's closest approach to the center
  double distance = 0.0;     // there, from the center (x, y)
  int side = 0;              // +1: the obstacle on the agent's left, -1: on its right, 0: level
};

// The passes of a joint state trajectory near the game's round obstacles
// (constraints whose geometry is a circle or a sphere, seen from above):
// every bound agent that comes within twice the radius of the center at an
// inner knot.
std::vector<ObstaclePass> obstaclePasses(const Game& game, const std::vector<Vector>& states);

// A guide for the pass's agent (PositionGuide's weights and targets) that
// moves it round the other side: around the closest knot (options.half_width
// either way, tapering) its offset from the center is mirrored across its
// line of motion and put at least options.clearance radii from the center.
GuideTargets flippedPassGuide(const Game& game, const std::vector<Vector>& states, const ObstaclePass& pass,
                              const GuideOptions& options);

}  // namespace pilqr
