// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/equilibria/obstacle_sides.hpp"

#include <algorithm>
#include <cmath>

#include "pilqr/equilibria/topology.hpp"

namespace pilqr {
namespace {

Eigen::Vector2d motionAt(const Game& game, const std::vector<Vector>& states, int agent, int k) {
  const int last = static_cast<int>(states.size()) - 1;
  for (int reach = 1; reach <= last; ++reach) {
    const Eigen::Vector2d d =
        planar(game, states[std::min(k + reach, last)], agent) - planar(game, states[std::max(k - reach, 0)], agent);
    if (d.norm() > 1e-9) return d.normalized();
  }
  return Eigen::Vector2d::Zero();
}

}  // namespace

std::vector<ObstaclePass> obstaclePasses(const Game& game, const std::vector<Vector>& states) {
  std::vector<ObstaclePass> out;
  const int rows = static_cast<int>(states.size());
  if (rows < 3) return out;
  for (const ConstraintPtr& constraint : game.constraints)
    for (const ConstraintShape& shape : constraint->geometry()) {
      if (shape.kind != "circle" && shape.kind != "sphere") continue;
      const Vector center = shape.fields.vector("center");
      const double radius = shape.fields.number("radius");
      if (center.size() < 2 || !(radius > 0.0)) continue;
      for (int agent : shape.agents) {
        ObstaclePass pass;
        pass.agent = agent;
        pass.center = center.head<2>();
        pass.radius = radius;
        pass.distance = kInf;
        for (int k = 0; k < rows; ++k) {
          const double d = (planar(game, states[k], agent) - pass.center).norm();
          if (d < pass.distance) pass.distance = d, pass.step = k;
        }
        // At the first or last knot the agent is leaving it behind or not there yet: no pass to flip.
        if (pass.step == 0 || pass.step == rows - 1 || pass.distance > 2.0 * radius) continue;
        const Eigen::Vector2d motion = motionAt(game, states, agent, pass.step);
        const Eigen::Vector2d offset = pass.center - planar(game, states[pass.step], agent);
        const double c = motion.x() * offset.y() - motion.y() * offset.x();
        pass.side = c > 1e-12 ? 1 : (c < -1e-12 ? -1 : 0);
        out.push_back(pass);
      }
    }
  return out;
}

GuideTargets flippedPassGuide(const Game& game, const std::vector<Vector>& states, const ObstaclePass& pass,
                              const GuideOptions& options) {
  GuideTargets guide;
  const int K = static_cast<int>(states.size()) - 1;
  const int dim = game.agents[pass.agent].dynamics->positionDim();
  const int o = game.stateOffset(pass.agent);
  guide.weights.assign(K + 1, 0.0);
  guide.targets.assign(K + 1, Vector::Zero(dim));
  for (int k = 0; k <= K; ++k) guide.targets[k] = states[k].segment(o, dim);
  const Eigen::Vector2d motion = motionAt(game, states, pass.agent, pass.step);
  if (motion.norm() == 0.0) return {};
  // The agent goes to the side the obstacle is on now (level: its left), the obstacle to the other.
  const Eigen::Vector2d left(-motion.y(), motion.x());
  const double to = pass.side >= 0 ? 1.0 : -1.0;
  const double clearance = std::max(1.0, options.clearance) * pass.radius;
  const int lo = std::max(1, pass.step - options.half_width), hi = std::min(K - 1, pass.step + options.half_width);
  for (int k = lo; k <= hi; ++k) {
    const double taper = 1.0 - std::abs(k - pass.step) / (options.half_width + 1.0);
    const Eigen::Vector2d offset = planar(game, states[k], pass.agent) - pass.center;
    const double across = offset.dot(left);  // < 0 for `to` = +1 (the agent right of the center)
    const double wanted = to * std::max(std::abs(across), clearance);
    Eigen::Vector2d target = pass.center + offset + (wanted - across) * left;
    guide.targets[k].head<2>() = target;
    guide.weights[k] = options.weight * taper;
  }
  return guide;
}

}  // namespace pilqr
