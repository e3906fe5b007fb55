// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/mpc/path_pursuit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pilqr/dynamics/bicycle.hpp"
#include "pilqr/dynamics/unicycle.hpp"

namespace pilqr {

PathPursuit::PathPursuit(const Game& game, int horizon) : game_(&game), paths_(game.agentCount()) {
  for (int i = 0; i < game.agentCount(); ++i) {
    const Agent& a = game.agents[i];
    AgentPath& path = paths_[i];
    if (const auto* bicycle = dynamic_cast<const Bicycle*>(a.dynamics.get())) {
      path.steering = Steering::kWheelAngle;
      path.wheelbase = bicycle->wheelbase();
    } else if (dynamic_cast<const Unicycle*>(a.dynamics.get())) {
      path.steering = Steering::kYawRate;
    }
    // Both models steer with u(0).
    path.u_min = a.u_min.size() ? a.u_min(0) : -std::numeric_limits<double>::infinity();
    path.u_max = a.u_max.size() ? a.u_max(0) : std::numeric_limits<double>::infinity();
    if (path.steering != Steering::kNone) path.points = Matrix::Zero(2, horizon + 1);
  }
}

void PathPursuit::setPath(const std::vector<Vector>& states) {
  constexpr double kMinSpacing = 1e-3;  // m
  for (int i = 0; i < game_->agentCount(); ++i) {
    AgentPath& path = paths_[i];
    path.count = 0;
    if (path.steering == Steering::kNone) continue;
    const int o = game_->stateOffset(i), capacity = static_cast<int>(path.points.cols());
    for (std::size_t k = 0; k < states.size() && path.count < capacity; ++k) {
      const Eigen::Vector2d p = states[k].segment<2>(o);
      if (path.count > 0 && (p - path.points.col(path.count - 1)).norm() < kMinSpacing) continue;
      path.points.col(path.count++) = p;
    }
    if (path.count < 2) path.count = 0;
  }
}

bool PathPursuit::follows(int agent) const { return paths_[agent].count >= 2; }

double PathPursuit::lookahead(int agent, double speed) const {
  // Two to three steps of travel or more: a pursuit point nearer than a step or two makes the discrete
  // loop overshoot; never shorter than 2.5 wheelbases (a unicycle: half a metre): braking, a car is to stay
  // aligned with its path, and a short pursuit point near rest swung one 0.2 rad to regain 0.3 m.
  const double time = std::max(3.0 * game_->dt, 0.5);
  const double least = paths_[agent].steering == Steering::kWheelAngle ? 2.5 * paths_[agent].wheelbase : 0.5;
  return std::max(std::abs(speed) * time, least);
}

Eigen::Vector2d PathPursuit::ahead(const AgentPath& path, const Eigen::Vector2d& p, double distance) const {
  // The nearest point of the path, its last segment continued as a ray (a braking car may pass the end).
  int best_segment = 0;
  double best_t = 0.0, best = std::numeric_limits<double>::infinity();
  for (int s = 0; s + 1 < path.count; ++s) {
    const Eigen::Vector2d a = path.points.col(s), d = path.points.col(s + 1) - a;
    double t = d.dot(p - a) / d.squaredNorm();
    t = std::max(t, 0.0);
    if (s + 2 < path.count) t = std::min(t, 1.0);
    const double gap = (a + t * d - p).squaredNorm();
    if (gap < best) best = gap, best_segment = s, best_t = t;
  }
  // Then `distance` further along it.
  double left = distance;
  for (int s = best_segment; s + 1 < path.count; ++s) {
    const Eigen::Vector2d a = path.points.col(s), d = path.points.col(s + 1) - a;
    const double length = d.norm(), from = s == best_segment ? best_t * length : 0.0;
    if (s + 2 == path.count || from + left <= length) return a + (from + left) / length * d;
    left -= length - from;
  }
  return path.points.col(path.count - 1);  // not reached: the last segment takes what is left
}

void PathPursuit::steer(int agent, const ConstVectorRef& x, VectorRef u) const {
  const AgentPath& path = paths_[agent];
  if (path.count < 2) return;
  const double v = x(3), dt = game_->dt;
  const double v_step = std::max(0.0, v + 0.5 * u(1) * dt);  // the step's mean speed under its acceleration
  const Eigen::Vector2d p = x.head<2>();
  const Eigen::Vector2d target = ahead(path, p, lookahead(agent, v));
  // The target in the vehicle's frame; the arc tangent to the heading through it has curvature 2 y / d^2.
  const double c = std::cos(x(2)), s = std::sin(x(2));
  const Eigen::Vector2d d = target - p;
  const double forward = c * d.x() + s * d.y(), left = -s * d.x() + c * d.y();
  const double d2 = forward * forward + left * left;
  if (!(d2 > 1e-12)) return;
  const double curvature = 2.0 * left / d2;
  const double steering =
      path.steering == Steering::kWheelAngle ? std::atan(path.wheelbase * curvature) : v_step * curvature;
  u(0) = std::clamp(steering, path.u_min, path.u_max);
}

}  // namespace pilqr
