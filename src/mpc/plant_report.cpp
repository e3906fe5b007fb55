// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/mpc/plant_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pilqr {
namespace {


// Closest approach over s in [0, 1] of a + s (b - a) to the origin.
double closestApproach(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double span = (b - a).squaredNorm();
  const double s = span > 0.0 ? std::clamp(-a.dot(b - a) / span, 0.0, 1.0) : 0.0;
  return (a + s * (b - a)).norm();
}

}  // namespace

bool PlantReport::violated() const {
  if (collisions > 0) return true;
  for (const auto& [type, count] : violations)
    if (count > 0) return true;
  return false;
}

PlantMonitor::PlantMonitor(const Game& game, double dt, const PlantReportOptions& options)
    : game_(&game), dt_(dt), options_(options), set_(game) {
  const int N = game.agentCount();
  pair_collision_.assign(static_cast<std::size_t>(N) * N, options.collision_distance);
  for (const auto& c : game.constraints) {
    if (c->type() != "min_distance") continue;
    const double distance = c->arguments().number("distance");
    for (int a : c->agents())
      for (int b : c->agents())
        if (a != b) pair_collision_[a * N + b] = std::max(pair_collision_[a * N + b], distance);
  }
  // Each row's report key ("x_bounds" or its type), made here: observe() does not allocate.
  for (int r = 0; r < set_.rowCount(); ++r) row_types_.push_back(set_.typeName(r));
  previous_.setZero(game.stateDim());
  before_previous_.setZero(game.stateDim());
  scratch_.setZero(game.stateDim());
  report_.tolerance = options.tolerance;
  report_.peak_acceleration.assign(N, 0.0);
  report_.peak_longitudinal_acceleration.assign(N, 0.0);
  report_.peak_lateral_acceleration.assign(N, 0.0);
  for (const Agent& agent : game.agents) {
    const int nx = agent.dynamics->stateDim(), nu = agent.dynamics->controlDim();
    rate_.push_back(Vector::Zero(nx));
    rate_fx_.push_back(Matrix::Zero(nx, nx));
    rate_fu_.push_back(Matrix::Zero(nx, nu));
  }
  reset();
}

void PlantMonitor::reset() {
  observed_ = 0;
  report_.steps = 0;
  report_.collisions = 0;
  report_.min_swept_distance = kInf;
  report_.min_knot_distance = kInf;
  for (const char* type : {"u_bounds", "x_bounds", "min_distance", "obstacle", "halfplane"}) {
    report_.max_violation[type] = 0.0;
    report_.violations[type] = 0;
  }
  for (const std::string& type : row_types_) {
    report_.max_violation[type] = 0.0;
    report_.violations[type] = 0;
  }
  report_.worst = PlantViolation{};
  report_.worst.agents.reserve(2);  // observe() then allocates nothing
  std::fill(report_.peak_acceleration.begin(), report_.peak_acceleration.end(), 0.0);
  std::fill(report_.peak_longitudinal_acceleration.begin(), report_.peak_longitudinal_acceleration.end(), 0.0);
  std::fill(report_.peak_lateral_acceleration.begin(), report_.peak_lateral_acceleration.end(), 0.0);
}

void PlantMonitor::noteHeadingAccelerations(int i, const ConstVectorRef& x, const ConstVectorRef& u) {
  const DynamicsModel& model = *game_->agents[i].dynamics;
  model.evaluateWithJacobians(x, u, rate_[i], rate_fx_[i], rate_fu_[i]);
  // The position rate depends on the state (and on u, held over the interval): its time derivative.
  const double ax = rate_fx_[i].row(0).dot(rate_[i]), ay = rate_fx_[i].row(1).dot(rate_[i]);
  const double heading = model.yaw(x), c = std::cos(heading), s = std::sin(heading);
  double& lon = report_.peak_longitudinal_acceleration[i];
  double& lat = report_.peak_lateral_acceleration[i];
  lon = std::max(lon, std::abs(c * ax + s * ay));
  lat = std::max(lat, std::abs(-s * ax + c * ay));
}

void PlantMonitor::note(const std::string& type, int agent_a, int agent_b, double violation) {
  if (!(violation > 0.0)) return;
  double& largest = report_.max_violation[type];
  largest = std::max(largest, violation);
  if (violation > options_.tolerance) ++report_.violations[type];
  if (violation > report_.worst.violation) {
    report_.worst.type = type;
    report_.worst.agents.clear();
    report_.worst.agents.push_back(agent_a);
    if (agent_b >= 0) report_.worst.agents.push_back(agent_b);
    report_.worst.step = observed_;
    report_.worst.violation = violation;
  }
}

int PlantMonitor::knot() const {
  const double at = game_->dt > 0.0 ? std::round(observed_ * dt_ / game_->dt) : 1.0;
  return static_cast<int>(std::clamp(at, 1.0, static_cast<double>(std::max(1, game_->horizon))));
}

double PlantMonitor::sweptRow(int r, const ConstVectorRef& next) {
  const ConstraintRow& row = set_.row(r);
  const int k = knot();
  const double at_end = std::max(set_.value(r, k, previous_), set_.value(r, k, next));
  // Linear rows (bounds, half-planes): their largest value on a segment is at an end.
  if (row.source->linear()) return at_end;
  // Distance rows (required distance - distance to a point moving on a line)
  // are concave along the segment: golden-section search for their maximum.
  auto valueAt = [&](double s) {
    for (int agent : {row.agent_a, row.agent_b}) {
      if (agent < 0) continue;
      const int o = game_->stateOffset(agent), n = game_->agents[agent].dynamics->stateDim();
      scratch_.segment(o, n) = (1.0 - s) * previous_.segment(o, n) + s * next.segment(o, n);
    }
    return set_.value(r, k, scratch_);
  };
  scratch_ = previous_;
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = 0.0, hi = 1.0;
  double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
  double fa = valueAt(a), fb = valueAt(b);
  for (int it = 0; it < 30; ++it) {
    if (fa > fb) {
      hi = b, b = a, fb = fa;
      a = hi - golden * (hi - lo);
      fa = valueAt(a);
    } else {
      lo = a, a = b, fa = fb;
      b = lo + golden * (hi - lo);
      fb = valueAt(b);
    }
  }
  return std::max({at_end, fa, fb});
}

void PlantMonitor::measureInterval(const ConstVectorRef& next, const ConstVectorRef& applied) {
  const Game& game = *game_;
  const int N = game.agentCount();
  // Every hard constraint and state bound, swept.
  for (int r = 0; r < set_.rowCount(); ++r) {
    const ConstraintRow& row = set_.row(r);
    note(row_types_[r], row.agent_a, row.agent_b, sweptRow(r, next));
  }
  // Control bounds on the control applied.
  if (applied.size() == game.controlDim()) {
    for (int i = 0; i < N; ++i) {
      const Agent& agent = game.agents[i];
      if (!agent.hasControlBounds()) continue;
      const auto u = applied.segment(game.controlOffset(i), agent.dynamics->controlDim());
      double worst = 0.0;
      for (int c = 0; c < u.size(); ++c) {
        if (agent.u_min.size()) worst = std::max(worst, agent.u_min(c) - u(c));
        if (agent.u_max.size()) worst = std::max(worst, u(c) - agent.u_max(c));
      }
      note(control_bounds_key_, i, -1, worst);
    }
    // Along and across the heading, at both ends of the interval (a unicycle's v omega is linear in time within
    // it, so its largest value is at an end).
    for (int i = 0; i < N; ++i) {
      const int o = game.stateOffset(i), n = game.agents[i].dynamics->stateDim();
      const auto u = applied.segment(game.controlOffset(i), game.agents[i].dynamics->controlDim());
      noteHeadingAccelerations(i, previous_.segment(o, n), u);
      noteHeadingAccelerations(i, next.segment(o, n), u);
    }
  }
  // Every pair of agents: the closest approach of the straight line between the knots.
  for (int i = 0; i < N; ++i) {
    const int oi = game.stateOffset(i), di = game.agents[i].dynamics->positionDim();
    for (int j = i + 1; j < N; ++j) {
      const int oj = game.stateOffset(j), d = std::min(di, game.agents[j].dynamics->positionDim());
      Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
      a.head(d) = previous_.segment(oi, d) - previous_.segment(oj, d);
      b.head(d) = next.segment(oi, d) - next.segment(oj, d);
      const double swept = closestApproach(a, b);
      report_.min_swept_distance = std::min(report_.min_swept_distance, swept);
      report_.min_knot_distance = std::min(report_.min_knot_distance, b.norm());
      const double limit = pair_collision_[i * N + j];
      if (limit > 0.0 && swept < limit - options_.tolerance) ++report_.collisions;
    }
  }
  // Peak accelerations from the positions' second differences.
  if (observed_ >= 2 && dt_ > 0.0) {
    for (int i = 0; i < N; ++i) {
      const int o = game.stateOffset(i), d = game.agents[i].dynamics->positionDim();
      const double acc = (next.segment(o, d) - 2.0 * previous_.segment(o, d) + before_previous_.segment(o, d)).norm() /
                         (dt_ * dt_);
      report_.peak_acceleration[i] = std::max(report_.peak_acceleration[i], acc);
    }
  }
}

void PlantMonitor::observe(const ConstVectorRef& state, const ConstVectorRef& applied) {
  if (observed_ == 0) {
    // The first state: its pair distances at the knot.
    const int N = game_->agentCount();
    for (int i = 0; i < N; ++i)
      for (int j = i + 1; j < N; ++j) {
        const int d = std::min(game_->agents[i].dynamics->positionDim(), game_->agents[j].dynamics->positionDim());
        const double dist =
            (state.segment(game_->stateOffset(i), d) - state.segment(game_->stateOffset(j), d)).norm();
        report_.min_knot_distance = std::min(report_.min_knot_distance, dist);
        report_.min_swept_distance = std::min(report_.min_swept_distance, dist);
      }
  } else {
    measureInterval(state, applied);
    ++report_.steps;
  }
  before_previous_ = previous_;
  previous_ = state;
  ++observed_;
}

}  // namespace pilqr
