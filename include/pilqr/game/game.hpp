// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// A multi-agent game: agents with decoupled dynamics and own costs (a tracking
// term and any others), coupled pairwise by pair terms (proximity, ...).
// Horizon, dt and integrator are data.
#include <memory>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pilqr/constraints/constraint.hpp"
#include "pilqr/costs/agent_cost_term.hpp"
#include "pilqr/costs/pair_cost_term.hpp"
#include "pilqr/costs/tracking_cost.hpp"
#include "pilqr/dynamics/discrete_dynamics.hpp"
#include "pilqr/dynamics/dynamics_model.hpp"
#include "pilqr/dynamics/registry.hpp"
#include "pilqr/game/noise_model.hpp"
#include "pilqr/game/scene_origin.hpp"

namespace pilqr {

struct Agent {
  std::string name;
  std::string dynamics_name;
  ModelParams params;
  std::shared_ptr<const DynamicsModel> dynamics;
  Vector x0;  // nx
  TrackingCost tracking;
  // The agent's other cost terms (the scenario's `costs:` list), each
  // weighed by the agent alone; immutable and shared by copies of the game.
  std::vector<AgentCostTermPtr> costs;
  // The scenario's `route:` through its map (the road constraint reads it); null when none.
  std::shared_ptr<const AgentRoute> route;
  // Bounds (docs/constraints.md): empty means none; otherwise nu (controls) or
  // nx (states, enforced at x_1..x_K) entries, +-infinity where unbounded.
  Vector u_min, u_max;
  Vector x_min, x_max;
  // The simulated plant's noise per entry, as factors of its standard deviation
  // (MpcOptions::noise; docs/mpc.md, "Noise per entry"): nx entries for the
  // state model, nu for the input model; empty means 1 for every entry.
  Vector state_noise_scale, input_noise_scale;

  bool hasControlBounds() const { return u_min.size() > 0 || u_max.size() > 0; }
  bool hasStateBounds() const { return x_min.size() > 0 || x_max.size() > 0; }
};

// One pair term between agents `first` < `second`; each agent weighs it by
// its own weight. The game is a potential game iff every pair's weights agree.
struct Coupling {
  int first = 0;
  int second = 1;
  int dim = 2;  // the pair's position dimension: 3 (xyz) when both agents are 3-D, else 2 (proximityDim)
  PairCostTermPtr term;  // shared by the pairs of one scenario entry
  double weight_first = 0.0;
  double weight_second = 0.0;

  bool symmetric() const { return weight_first == weight_second; }
  // Beyond this distance between the positions the term is exactly zero (PairCostTerm::reach).
  double reach() const { return term->reach(); }
};

// A proximity coupling (the paper's C = (d - d_prox)^2 below d_prox), for games built in code.
Coupling proximityCoupling(int first, int second, double d_prox, double weight_first, double weight_second,
                           int dim = 2);

// The scenario's `solver:` block. `settings` holds every option it sets by
// name (pilqr/solver/solver_option_table.hpp: applySolverSettings); the two
// most used are also kept typed.
struct SolverDefaults {
  std::optional<int> max_iterations;
  std::optional<double> tolerance;
  std::map<std::string, double> settings;
};

// Receding-horizon defaults a scenario may carry (`mpc:` block).
struct MpcDefaults {
  std::optional<int> horizon_steps;
  std::optional<double> duration;
  std::optional<double> noise;
  std::optional<NoiseModel> noise_model;
  std::optional<int> seed;
  std::optional<double> rate;
  std::optional<double> goal_tolerance;
};

struct Game {
  std::string name;
  double dt = 0.1;
  int horizon = 50;  // number of control steps K
  Integrator integrator = Integrator::kRk4;
  std::vector<Agent> agents;
  std::vector<Coupling> couplings;
  // Hard constraints (the scenario's `constraints:` list), shared by the
  // agents each binds; immutable and shared by copies of the game.
  std::vector<ConstraintPtr> constraints;
  SolverDefaults solver_defaults;
  MpcDefaults mpc_defaults;
  // The recorded scene the scenario was imported from (`commonroad:` block); results carry it.
  std::optional<SceneOrigin> origin;

  int agentCount() const { return static_cast<int>(agents.size()); }
  int stateDim() const;    // joint n
  int controlDim() const;  // joint m
  int stateOffset(int agent) const;
  int controlOffset(int agent) const;
  Vector jointInitialState() const;
  // Any bound or hard constraint: the solve is then a generalized Nash problem.
  bool constrained() const;
};

// The game restricted to some agents (ascending indices): their bounds, the
// couplings among them and the constraints restricted to them
// (Constraint::restrictedTo: a min_distance keeps the pairs inside the
// subset; one left without rows is dropped). Same dt, horizon, integrator.
Game subGame(const Game& game, const std::vector<int>& agents);

// The game without its hard constraints and state bounds (costs and
// couplings kept), and without control bounds unless `keep_control_bounds`.
Game withoutHardConstraints(const Game& game, bool keep_control_bounds);

// What a constraint's factory knows of the game (each agent's dimensions, dt, horizon).
ConstraintContext constraintContext(const Game& game);
// A constraint of a registered type (pilqr/constraints/constraint_registry.hpp)
// for a game built in code, as a scenario's `constraints:` entry with these
// fields and agents (ascending indices) makes it; std::invalid_argument
// naming the field for a bad one.
ConstraintPtr makeConstraint(const Game& game, std::string_view type, const TermArguments& args,
                             std::vector<int> agents);

// Whether the game is a potential game (Theorem 2): every coupling symmetric.
struct PotentialCheck {
  bool is_potential = true;
  std::vector<std::string> violations;  // one human-readable line per asymmetric pair
};
PotentialCheck checkPotential(const Game& game);

// Proximity dimension of a pair: xyz when both agents are 3D (quadrotors), xy otherwise.
int proximityDim(const DynamicsModel& a, const DynamicsModel& b);

}  // namespace pilqr
