// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// One entry point for solving a game, shared by the CLI and the Python
// bindings: picks the solver, symmetrizes or warm-starts on request.
#include <optional>
#include <string>

#include "pilqr/decomposition/decomposition_stats.hpp"
#include "pilqr/decomposition/decentralized.hpp"
#include "pilqr/equilibria/enumerate_equilibria.hpp"
#include "pilqr/equilibria/equilibrium_selection.hpp"
#include "pilqr/games/ilqgames.hpp"
#include "pilqr/solver/solver_types.hpp"

namespace pilqr {

enum class SolverChoice {
  kAuto,           // Potential iLQR for potential games, iLQGames otherwise
  kPotentialIlqr,
  kIlqGames,
};
enum class WarmStart {
  kNone,       // zero controls (Algorithm 1)
  kPotential,  // iLQGames from the Potential iLQR solution of the symmetrized game
};

// Who decides (docs/decentralized.md): one joint solve, or every agent best-responding
// to its neighbours' plans in Gauss-Seidel sweeps (potential games only).
enum class SolveMode { kCentralized, kDecentralized };

std::optional<SolverChoice> parseSolverChoice(const std::string& name);
std::optional<SolveMode> parseSolveMode(const std::string& name);
std::optional<WarmStart> parseWarmStart(const std::string& name);

struct SolveRequest {
  SolverChoice solver = SolverChoice::kAuto;
  Equilibrium equilibrium = Equilibrium::kOpenLoop;  // for iLQGames
  bool symmetrize = false;  // average each pair's two weights and solve that potential game
  std::optional<WarmStart> warm_start;  // iLQGames' start; default kPotential
  // When set (one joint control per step), the solve starts from these
  // controls instead: no warm start runs.
  std::vector<Vector> initial_controls;
  // Unset: SolverOptions' defaults with the scenario's `solver:` block
  // applied (Game::solver_defaults), as `pilqr solve` has them before its
  // flags. Set: these options exactly.
  std::optional<SolverOptions> options;
  // Potential iLQR on an unconstrained game whose agents split into
  // independent groups: solve the groups apart, `threads` at a time
  // (<= 0: every core), until the partition is stable (docs/scaling.md).
  bool decompose = true;
  int threads = 0;
  // The decomposed solve's joint step (DecompositionOptions::joint_step): one
  // mu and one step size for all groups, the joint solve's iterates.
  bool joint_step = false;
  // The decomposed solve's joint gains are block diagonal but stored dense
  // (K m n doubles): filled only up to this many bytes, else left empty.
  double max_joint_gains_bytes = 4.0 * 1024 * 1024;
  SolveMode mode = SolveMode::kCentralized;
  DecentralizedOptions decentralized;  // used with SolveMode::kDecentralized
  // Many equilibria (docs/equilibria.md): when positive, up to this many
  // distinct certified equilibria are enumerated (Potential iLQR on a
  // potential game, or its constrained form) and `selection` picks the one
  // returned as `result`; 0 is the single solve above. `enumeration.count`,
  // `threads` and `decompose` are taken from this request.
  int equilibria = 0;
  EnumerationOptions enumeration;
  Selection selection;
};

struct GameSolution {
  Game game;             // the game solved (the symmetrized copy with `symmetrize`)
  SolveResult result;
  std::string solver;    // "potential_ilqr", "ilqgames" or "decentralized"
  std::optional<Equilibrium> equilibrium;  // set for iLQGames
  bool symmetrized = false;
  WarmStart warm_start = WarmStart::kNone;
  double warm_start_time_ms = 0.0;  // the Potential iLQR solve of a warm start (not in result.solve_time_ms)
  std::optional<DecompositionStats> decomposition;  // set when the decomposed solve ran
  std::vector<SweepRecord> sweeps;  // SolveMode::kDecentralized: one per sweep
  // With SolveRequest::equilibria: what the enumeration found, and which one
  // `result` is (-1: none was found; `result` is then the default start's solve).
  std::optional<EquilibriumSet> equilibria;
  int selected = -1;
  Selection selection;
};

// The game with each pair's weights replaced by their mean: a potential game.
Game symmetrized(const Game& game);

// Throws std::invalid_argument when Potential iLQR is requested for a
// non-potential game, naming the pair and the two ways on, and for a bad
// option or request field (equilibria < 0, max_joint_gains_bytes NaN or
// negative), naming it, before any work.
GameSolution solveGame(const Game& game, const SolveRequest& request);

}  // namespace pilqr
