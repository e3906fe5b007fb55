// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/game/game.hpp"

#include <sstream>

#include "pilqr/constraints/constraint_registry.hpp"
#include "pilqr/costs/proximity_term.hpp"
#include "pilqr/game/sub_game.hpp"

namespace pilqr {

int Game::stateDim() const {
  int n = 0;
  for (const auto& a : agents) n += a.dynamics->stateDim();
  return n;
}

int Game::controlDim() const {
  int m = 0;
  for (const auto& a : agents) m += a.dynamics->controlDim();
  return m;
}

int Game::stateOffset(int agent) const {
  int n = 0;
  for (int i = 0; i < agent; ++i) n += agents[i].dynamics->stateDim();
  return n;
}

int Game::controlOffset(int agent) const {
  int m = 0;
  for (int i = 0; i < agent; ++i) m += agents[i].dynamics->controlDim();
  return m;
}

Vector Game::jointInitialState() const {
  Vector x(stateDim());
  for (int i = 0; i < agentCount(); ++i) x.segment(stateOffset(i), agents[i].x0.size()) = agents[i].x0;
  return x;
}

bool Game::constrained() const {
  if (!constraints.empty()) return true;
  for (const auto& a : agents)
    if (a.hasControlBounds() || a.hasStateBounds()) return true;
  return false;
}

Game subGameWithCouplings(const Game& game, const std::vector<int>& agents, const std::vector<int>& couplings) {
  Game sub;
  sub.name = game.name;
  sub.dt = game.dt;
  sub.horizon = game.horizon;
  sub.integrator = game.integrator;
  sub.solver_defaults = game.solver_defaults;
  sub.mpc_defaults = game.mpc_defaults;
  std::vector<int> local(game.agentCount(), -1);
  sub.agents.reserve(agents.size());
  for (std::size_t s = 0; s < agents.size(); ++s) {
    local[agents[s]] = static_cast<int>(s);
    sub.agents.push_back(game.agents[agents[s]]);
  }
  sub.couplings.reserve(couplings.size());
  for (int c : couplings) {
    Coupling copy = game.couplings[c];
    copy.first = local[copy.first];
    copy.second = local[copy.second];
    sub.couplings.push_back(copy);
  }
  for (const auto& c : game.constraints)
    if (ConstraintPtr restricted = c->restrictedTo(local)) sub.constraints.push_back(std::move(restricted));
  return sub;
}

Game withoutHardConstraints(const Game& game, bool keep_control_bounds) {
  Game out = game;
  out.constraints.clear();
  for (auto& a : out.agents) {
    a.x_min.resize(0);
    a.x_max.resize(0);
    if (keep_control_bounds) continue;
    a.u_min.resize(0);
    a.u_max.resize(0);
  }
  return out;
}

Game subGame(const Game& game, const std::vector<int>& agents) {
  std::vector<char> inside(game.agentCount(), 0);
  for (int a : agents) inside[a] = 1;
  std::vector<int> couplings;
  for (std::size_t c = 0; c < game.couplings.size(); ++c)
    if (inside[game.couplings[c].first] && inside[game.couplings[c].second]) couplings.push_back(static_cast<int>(c));
  return subGameWithCouplings(game, agents, couplings);
}

PotentialCheck checkPotential(const Game& game) {
  PotentialCheck check;
  for (const auto& c : game.couplings) {
    if (c.symmetric()) continue;
    check.is_potential = false;
    std::ostringstream line;
    line << "pair (" << game.agents[c.first].name << ", " << game.agents[c.second].name
         << "): proximity weights differ (" << game.agents[c.first].name << ": " << c.weight_first
         << ", " << game.agents[c.second].name << ": " << c.weight_second
         << "), so C_ij != C_ji and the pair has no common potential term";
    check.violations.push_back(line.str());
  }
  return check;
}

ConstraintContext constraintContext(const Game& game) {
  ConstraintContext context;
  context.dt = game.dt;
  context.horizon = game.horizon;
  for (const auto& a : game.agents)
    context.agents.push_back(
        {a.dynamics->stateDim(), a.dynamics->controlDim(), a.dynamics->positionDim(), a.dynamics_name, a.route});
  return context;
}

ConstraintPtr makeConstraint(const Game& game, std::string_view type, const TermArguments& args,
                             std::vector<int> agents) {
  try {
    return makeConstraint(type, args, agents, constraintContext(game));
  } catch (const TermArgumentError& e) {
    throw std::invalid_argument("constraint '" + std::string(type) + "': " + e.key() + ": " + e.what());
  }
}

int proximityDim(const DynamicsModel& a, const DynamicsModel& b) {
  return (a.positionDim() == 3 && b.positionDim() == 3) ? 3 : 2;
}

}  // namespace pilqr

namespace pilqr {

Coupling proximityCoupling(int first, int second, double d_prox, double weight_first, double weight_second, int dim) {
  Coupling c;
  c.first = std::min(first, second);
  c.second = std::max(first, second);
  c.dim = dim;
  c.term = std::make_shared<ProximityTerm>(d_prox);
  c.weight_first = first < second ? weight_first : weight_second;
  c.weight_second = first < second ? weight_second : weight_first;
  return c;
}

}  // namespace pilqr
