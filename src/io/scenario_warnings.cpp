// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/io/scenario_warnings.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pilqr/dynamics/dynamics_model.hpp"
#include "pilqr/game/speed_bound.hpp"
#include "pilqr/game/trajectory.hpp"
#include "pilqr/mpc/fallback_plan.hpp"

namespace pilqr {
namespace {

std::string label(const Game& game, std::size_t c) {
  return "constraints[" + std::to_string(c) + "] (" + std::string(game.constraints[c]->type()) + ")";
}

void boundWarnings(const Agent& a, std::vector<std::string>& out) {
  if (!a.hasStateBounds()) return;
  for (int e = 0; e < a.x0.size(); ++e) {
    std::ostringstream line;
    if (a.x_min.size() && a.x0(e) < a.x_min(e))
      line << "agent '" << a.name << "': x0[" << e << "] = " << a.x0(e) << " is below x_min[" << e << "] = " << a.x_min(e);
    else if (a.x_max.size() && a.x0(e) > a.x_max(e))
      line << "agent '" << a.name << "': x0[" << e << "] = " << a.x0(e) << " is above x_max[" << e << "] = " << a.x_max(e);
    else
      continue;
    out.push_back(line.str() + " (bounds hold from x_1 on; the start is given)");
  }
}

// Tunnelling: between two knots an agent moves speed x dt; further than a
// coupling's d_prox or an obstacle's diameter, it may pass through a
// neighbour or an obstacle with both knots clear.
void tunnellingWarnings(const Game& game, std::vector<std::string>& out) {
  for (int i = 0; i < game.agentCount(); ++i) {
    const Agent& a = game.agents[i];
    const double step = positionSpeedBound(a) * game.dt;
    if (!(step > 0.0)) continue;
    double d_prox = INFINITY;
    for (const auto& c : game.couplings)
      if (c.first == i || c.second == i) d_prox = std::min(d_prox, c.reach());
    std::ostringstream line;
    line << "agent '" << a.name << "' can move " << step << " m between two knots (" << step / game.dt
         << " m/s x dt " << game.dt << " s)";
    if (step > d_prox) {
      std::ostringstream l;
      l << line.str() << ", more than its coupling's d_prox " << d_prox
        << " m: it may pass through a neighbour between knots (tunnelling); a smaller dt or a speed bound prevents it";
      out.push_back(l.str());
    }
    for (std::size_t c = 0; c < game.constraints.size(); ++c) {
      const Constraint& s = *game.constraints[c];
      if (s.type() != "obstacle" || !std::binary_search(s.agents().begin(), s.agents().end(), i)) continue;
      const double radius = s.arguments().number("radius");
      if (step <= 2.0 * radius) continue;
      std::ostringstream l;
      l << line.str() << ", more than the diameter " << 2.0 * radius << " m of " << label(game, c)
        << ": it may pass through it between knots (tunnelling)";
      out.push_back(l.str());
    }
  }
}

// A receding horizon shorter than an agent's stopping time is not recursively feasible: a plan that keeps a
// hard constraint within its horizon can end too fast to stop before it, and the replans after it find no
// feasible plan (onramp_merge with a stalled car: 5 s to stop from 20 m/s at 4 m/s^2, 3 s plans). The
// stopping time is the braking plan's (fallback_plan.hpp) from the start, within the control bounds.
void stoppingWarnings(const Game& game, std::vector<std::string>& out) {
  if (game.constraints.empty()) return;
  const int plan = game.mpc_defaults.horizon_steps.value_or(game.horizon);
  BrakingPlanner braking(game, 1);
  JointDynamics dynamics(game);
  Vector x = game.jointInitialState(), next(x.size()), u(game.controlDim());
  const int N = game.agentCount();
  std::vector<int> moving(N, 0);
  std::vector<double> distance(N, 0.0);
  std::vector<bool> stopped(N, false);
  for (int k = 0; k < BrakingPlanner::kStoppingSteps; ++k) {
    for (int i = 0; i < N; ++i) {
      const int n = game.agents[i].dynamics->stateDim(), m = game.agents[i].dynamics->controlDim();
      braking.brakingControl(i, x.segment(game.stateOffset(i), n), u.segment(game.controlOffset(i), m));
    }
    dynamics.step(x, u, next);
    bool all = true;
    for (int i = 0; i < N; ++i) {
      const int o = game.stateOffset(i), p = game.agents[i].dynamics->positionDim();
      const double moved = (next.segment(o, p) - x.segment(o, p)).norm();
      if (!stopped[i] && moved > 1e-6) {
        ++moving[i];
        distance[i] += moved;
      } else {
        stopped[i] = true;
      }
      all = all && stopped[i];
    }
    x = next;
    if (all) break;
  }
  for (int i = 0; i < N; ++i) {
    if (moving[i] <= plan) continue;
    std::ostringstream line;
    line << "agent '" << game.agents[i].name << "' needs " << moving[i] * game.dt << " s (" << distance[i]
         << " m) to brake to rest from its start within its control bounds, longer than its " << plan
         << "-step plans (" << plan * game.dt << " s): a plan may end too fast to stop before a hard constraint "
         << "beyond it (the closed loop then brakes in time, docs/mpc.md); plans of " << moving[i]
         << " steps see the stop";
    out.push_back(line.str());
  }
}

}  // namespace

std::vector<std::string> scenarioWarnings(const Game& game) {
  std::vector<std::string> out;
  for (const auto& a : game.agents) boundWarnings(a, out);
  tunnellingWarnings(game, out);
  stoppingWarnings(game, out);
  for (std::size_t c = 0; c < game.constraints.size(); ++c) {
    const Constraint& constraint = *game.constraints[c];
    for (int j = 0; j < constraint.rowCount(); ++j) {
      const RowAgents row = constraint.rowAgents(j);
      const Agent& a = game.agents[row.a];
      const Vector none;
      const Vector& xb = row.pair() ? game.agents[row.b].x0 : none;
      const std::string warning =
          constraint.startWarning(j, a.x0, xb, a.name, row.pair() ? game.agents[row.b].name : std::string());
      if (!warning.empty()) out.push_back(label(game, c) + ": " + warning);
    }
  }
  return out;
}

}  // namespace pilqr
