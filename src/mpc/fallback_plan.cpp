// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/mpc/fallback_plan.hpp"

#include <algorithm>
#include <cmath>

#include "pilqr/dynamics/dynamics_model.hpp"

namespace pilqr {

std::string_view fallbackName(PlanFallback fallback) {
  switch (fallback) {
    case PlanFallback::kNone: return "none";
    case PlanFallback::kPreviousPlan: return "previous_plan";
    case PlanFallback::kBraking: return "braking";
  }
  return "none";
}

BrakingPlanner::BrakingPlanner(const Game& game, int horizon)
    : game_(&game),
      horizon_(horizon),
      dynamics_(game),
      pursuit_(game, horizon),
      x_(game.stateDim()),
      next_(game.stateDim()),
      u_(game.controlDim()),
      gradient_(game.stateDim()) {}

void BrakingPlanner::brakingControl(int agent, const ConstVectorRef& x, VectorRef u) const {
  const Agent& a = game_->agents[agent];
  a.dynamics->brakingControl(x, game_->dt, u);
  if (a.hasControlBounds()) {
    const int m = static_cast<int>(u.size());
    auto lower = [&](int c) { return a.u_min.size() ? a.u_min(c) : -INFINITY; };
    auto upper = [&](int c) { return a.u_max.size() ? a.u_max(c) : INFINITY; };
    // Scaled as a whole, the braking control keeps its direction (decelerating
    // along the path) when the box holds zero; else entry by entry into the box.
    bool zero_inside = true;
    for (int c = 0; c < m; ++c) zero_inside = zero_inside && lower(c) <= 0.0 && upper(c) >= 0.0;
    if (zero_inside) {
      double scale = 1.0;
      for (int c = 0; c < m; ++c) {
        if (u(c) > upper(c)) scale = std::min(scale, upper(c) / u(c));
        if (u(c) < lower(c)) scale = std::min(scale, lower(c) / u(c));
      }
      u *= scale;
    }
    for (int c = 0; c < m; ++c) u(c) = std::clamp(u(c), lower(c), upper(c));
  }
  // After the scaling: the steering is no part of the deceleration the bounds scale down.
  pursuit_.steer(agent, x, u);
}

void BrakingPlanner::plan(const ConstVectorRef& x0, std::vector<Vector>& states, std::vector<Vector>& controls) {
  const Game& game = *game_;
  states[0] = x0;
  for (int k = 0; k < horizon_; ++k) {
    for (int i = 0; i < game.agentCount(); ++i) {
      const auto xi = states[k].segment(game.stateOffset(i), game.agents[i].dynamics->stateDim());
      brakingControl(i, xi, controls[k].segment(game.controlOffset(i), game.agents[i].dynamics->controlDim()));
    }
    dynamics_.step(states[k], controls[k], states[k + 1]);
  }
}

double BrakingPlanner::brakingExcess(const ConstVectorRef& x0, const ConstraintSet& rows, const Vector* first,
                                     double margin, bool pairs, Vector* per_agent) {
  const Game& game = *game_;
  double largest = 0.0;
  if (per_agent) per_agent->setZero();
  x_ = x0;
  for (int k = 0; k < kStoppingSteps; ++k) {
    if (k == 0 && first) {
      u_ = *first;
    } else {
      for (int i = 0; i < game.agentCount(); ++i) {
        const auto xi = x_.segment(game.stateOffset(i), game.agents[i].dynamics->stateDim());
        brakingControl(i, xi, u_.segment(game.controlOffset(i), game.agents[i].dynamics->controlDim()));
      }
    }
    dynamics_.step(x_, u_, next_);
    // The noise of n steps adds up like a random walk's: the margin grows with its square root. The speed's
    // noise adds up too, and moves the agent along its motion by the sum of that walk: margin dt sqrt(n^3 / 3)
    // (a car braking from 20 m/s for 24 steps of 0.2 s ran 0.46 m further than its rollout).
    const double n = k + 1.0;
    const double walk = margin * std::sqrt(n), along = margin * game.dt * std::sqrt(n * n * n / 3.0);
    for (int r = 0; r < rows.rowCount(); ++r) {
      if (!pairs && rows.row(r).agent_b >= 0) continue;
      double value = rows.value(r, 1, next_);
      // Along the motion only: what lies ahead (a block), not an edge the agent drives beside; and an agent's
      // own rows only (a pair's other agent brakes too, and the pair's planned distance covers both noises).
      const ConstraintRow& row = rows.row(r);
      // (Only where it could raise the largest excess it counts for: computing it is the rollout's main cost.)
      const double counted = per_agent ? (*per_agent)(row.agent_a) : largest;
      if (row.constraint >= 0 && row.agent_b < 0 && walk + along > 0.0 && value + walk + along > counted)
        value += (walk + along) * aheadOfMotion(rows, r);
      largest = std::max(largest, value);
      if (per_agent) {
        (*per_agent)(row.agent_a) = std::max((*per_agent)(row.agent_a), value);
        if (row.agent_b >= 0) (*per_agent)(row.agent_b) = std::max((*per_agent)(row.agent_b), value);
      }
    }
    const bool at_rest = (k > 0 || !first) && (next_ - x_).cwiseAbs().maxCoeff() <= 1e-9;
    x_ = next_;
    if (at_rest) break;
  }
  return largest;
}

double BrakingPlanner::aheadOfMotion(const ConstraintSet& rows, int r) {
  // The row's rate along the agent's motion over the step x_ -> next_, per metre, at next_: 1 for a block
  // straight ahead, about 0 for an edge alongside. Counted from 0.5 (60 degrees off the motion) up: a road's
  // edge on a curve, whose row grows a little along the motion (roundabout_entry: 2-4 cm of margin that
  // braked converged replans), is not what a car must stop before.
  const ConstraintRow& row = rows.row(r);
  gradient_.segment(row.offset_a, row.size_a).setZero();
  rows.addGradient(r, 1, next_, 1.0, gradient_);
  const int o = game_->stateOffset(row.agent_a), dims = game_->agents[row.agent_a].dynamics->positionDim();
  const auto step = next_.segment(o, dims) - x_.segment(o, dims);
  const double length = step.norm();
  if (!(length > 1e-12)) return 0.0;
  const double rate = gradient_.segment(o, dims).dot(step) / length;
  return std::clamp(2.0 * rate - 1.0, 0.0, 1.0);
}

PlanTracker::PlanTracker(const Game& game, int horizon)
    : horizon_(horizon),
      dynamics_(game),
      lower_(Vector::Constant(game.controlDim(), -INFINITY)),
      upper_(Vector::Constant(game.controlDim(), INFINITY)),
      dx_(game.stateDim()),
      reference_(game.stateDim()) {
  for (int i = 0; i < game.agentCount(); ++i) {
    const Agent& a = game.agents[i];
    const int o = game.controlOffset(i), m = a.dynamics->controlDim();
    if (a.u_min.size()) lower_.segment(o, m) = a.u_min;
    if (a.u_max.size()) upper_.segment(o, m) = a.u_max;
  }
}

void PlanTracker::track(const ConstVectorRef& x0, double fraction, const std::vector<Vector>& reference_states,
                        const std::vector<Vector>& reference_controls, const std::vector<Matrix>& gains,
                        std::vector<Vector>& states, std::vector<Vector>& controls) {
  const double a = std::clamp(fraction, 0.0, 1.0);
  states[0] = x0;
  for (int k = 0; k < horizon_; ++k) {
    const int next = std::min(k + 1, horizon_ - 1);
    controls[k] = (1.0 - a) * reference_controls[k] + a * reference_controls[next];
    if (!gains.empty()) {
      reference_ = (1.0 - a) * reference_states[k] + a * reference_states[k + 1];
      dx_ = states[k] - reference_;
      controls[k].noalias() += gains[k] * dx_;
    }
    controls[k] = controls[k].cwiseMax(lower_).cwiseMin(upper_);
    dynamics_.step(states[k], controls[k], states[k + 1]);
  }
}

StepGuard::StepGuard(const Game& game, const ConstraintSet& rows, double margin)
    : rows_(&rows),
      margin_(margin),
      dynamics_(game),
      lower_(Vector::Constant(game.controlDim(), -INFINITY)),
      upper_(Vector::Constant(game.controlDim(), INFINITY)),
      next_(game.stateDim()),
      gradient_(game.stateDim()),
      direction_(game.controlDim()),
      best_(game.controlDim()) {
  for (int i = 0; i < game.agentCount(); ++i) {
    const Agent& a = game.agents[i];
    const int o = game.controlOffset(i), n = a.dynamics->stateDim(), m = a.dynamics->controlDim();
    if (a.u_min.size()) lower_.segment(o, m) = a.u_min;
    if (a.u_max.size()) upper_.segment(o, m) = a.u_max;
    A_.push_back(Matrix::Zero(n, n));
    B_.push_back(Matrix::Zero(n, m));
  }
}

StepGuard::Excess StepGuard::excessOf(const ConstVectorRef& x, const ConstVectorRef& u) {
  dynamics_.step(x, u, next_);
  Excess e;
  int worst_bound = -1, worst_other = -1;
  for (int r = 0; r < rows_->rowCount(); ++r) {
    // A state bound (constraint -1) exactly; a constraint with the margin.
    const bool bound = rows_->row(r).constraint < 0;
    const double excess = rows_->value(r, 1, next_) - (bound ? 0.0 : -margin_);
    double& largest = bound ? e.bound : e.other;
    if (excess > largest) largest = excess, (bound ? worst_bound : worst_other) = r;
  }
  // The bounds first: a speed that cannot go below 0 is not traded for a wider berth.
  e.row = worst_bound >= 0 ? worst_bound : worst_other;
  e.row_excess = worst_bound >= 0 ? e.bound : e.other;
  return e;
}

bool StepGuard::Excess::betterThan(const Excess& o) const {
  constexpr double kTie = 1e-12;
  if (bound < o.bound - kTie) return true;
  return bound <= o.bound + kTie && other < o.other;
}

double StepGuard::guard(const ConstVectorRef& x, VectorRef u, const std::vector<bool>& active) {
  // Aimed a little inside each limit, so that a linear row is kept after its Newton step despite rounding.
  constexpr double kSlack = 1e-6;
  constexpr int kIterations = 20;
  if (rows_->rowCount() == 0) return 0.0;
  Excess e = excessOf(x, u);
  if (e.row < 0) return 0.0;
  best_ = u;
  Excess best = e;
  for (int it = 0; it < kIterations && e.row >= 0; ++it) {
    dynamics_.linearize(x, u, A_, B_);
    gradient_.setZero();
    rows_->addGradient(e.row, 1, next_, 1.0, gradient_);
    // d row / du through the step: B' grad, agent by agent (B is block diagonal).
    for (int i = 0; i < dynamics_.agentCount(); ++i) {
      auto d = direction_.segment(dynamics_.controlOffset(i), dynamics_.controlDim(i));
      if (!active.empty() && !active[i]) d.setZero();
      else d.noalias() = B_[i].transpose() * gradient_.segment(dynamics_.stateOffset(i), dynamics_.stateDim(i));
    }
    const double norm2 = direction_.squaredNorm();
    if (!(norm2 > 1e-18)) break;  // no control reaches this row within one step
    u -= ((e.row_excess + kSlack) / norm2) * direction_;
    u = u.cwiseMax(lower_).cwiseMin(upper_);
    e = excessOf(x, u);
    if (e.betterThan(best)) {
      best = e;
      best_ = u;
    }
  }
  u = best_;
  return std::max(best.bound, best.other);
}

}  // namespace pilqr
