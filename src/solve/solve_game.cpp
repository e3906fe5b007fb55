// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/solve/solve_game.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "pilqr/ilqr/constrained_ilqr.hpp"
#include "pilqr/decomposition/decomposed_solve.hpp"
#include "pilqr/game/constraint_report.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/solver/solver_option_table.hpp"

namespace pilqr {

std::optional<SolverChoice> parseSolverChoice(const std::string& name) {
  if (name == "auto") return SolverChoice::kAuto;
  if (name == "potential_ilqr") return SolverChoice::kPotentialIlqr;
  if (name == "ilqgames") return SolverChoice::kIlqGames;
  return std::nullopt;
}

std::optional<SolveMode> parseSolveMode(const std::string& name) {
  if (name == "centralized") return SolveMode::kCentralized;
  if (name == "decentralized") return SolveMode::kDecentralized;
  return std::nullopt;
}

std::optional<WarmStart> parseWarmStart(const std::string& name) {
  if (name == "none") return WarmStart::kNone;
  if (name == "potential") return WarmStart::kPotential;
  return std::nullopt;
}

Game symmetrized(const Game& game) {
  Game out = game;
  for (auto& c : out.couplings) {
    const double mean = 0.5 * (c.weight_first + c.weight_second);
    c.weight_first = mean;
    c.weight_second = mean;
  }
  return out;
}

namespace {

// The request's own numbers (its options, decomposition and sweeps are checked by the solves they reach):
// std::invalid_argument naming the field.
void validateSolveRequest(const SolveRequest& request) {
  auto fail = [](const char* field, const char* expected, double got) {
    std::ostringstream msg;
    msg << "solve request " << field << ": expected " << expected << ", got " << got;
    throw std::invalid_argument(msg.str());
  };
  if (request.equilibria < 0) fail("equilibria", "a non-negative integer (0: one solve)", request.equilibria);
  // NaN compares false: it would silently mean "never assemble the gains".
  if (!(request.max_joint_gains_bytes >= 0.0))
    fail("max_joint_gains_bytes", "a non-negative number (inf: no limit)", request.max_joint_gains_bytes);
}

// Many equilibria of the (symmetrized) potential game, the selected one as the result.
GameSolution solveEquilibria(GameSolution solution, const SolveRequest& request) {
  if (request.mode == SolveMode::kDecentralized)
    throw std::invalid_argument("--equilibria enumerates joint solves; it does not combine with --mode decentralized");
  if (request.solver == SolverChoice::kIlqGames)
    throw std::invalid_argument(
        "--equilibria needs a potential game solved by Potential iLQR; --solver ilqgames finds one equilibrium");
  EnumerationOptions enumeration = request.enumeration;
  enumeration.count = request.equilibria;
  enumeration.threads = request.threads;
  enumeration.decompose = request.decompose;
  enumeration.decomposition.joint_step = request.joint_step;
  enumeration.decomposition.max_gains_bytes = request.max_joint_gains_bytes;
  EquilibriumSet set = enumerateEquilibria(solution.game, *request.options, enumeration, request.initial_controls);
  solution.solver = "potential_ilqr";
  solution.selection = request.selection;
  solution.selected = selectEquilibrium(solution.game, set.equilibria, request.selection);
  solution.result = solution.selected >= 0 ? set.equilibria[solution.selected].result : set.default_result;
  solution.equilibria = std::move(set);
  return solution;
}

// Every hard row binds one agent (bounds, obstacles, road edges; no
// min_distance pair): the agents' groups then interact through costs alone.
bool rowsBindSingleAgents(const Game& game) {
  for (const auto& c : game.constraints)
    for (int j = 0; j < c->rowCount(); ++j)
      if (c->rowAgents(j).pair()) return false;
  return true;
}

// A constrained potential game whose rows each bind one agent and whose
// agents fall into groups apart: the decomposed solve of the game without its
// rows, kept only if it converged and every row holds there (violation within
// constraint_tolerance). Such a point is a KKT point of the constrained game
// with every multiplier zero, the point the joint constrained solve would
// look for, found at the decomposition's cost (docs/scaling.md). nullopt: the
// joint constrained solve runs as before.
std::optional<DecomposedSolution> solveDecomposedWhereRowsHold(const Game& game, const SolveRequest& request) {
  if (!request.decompose || !rowsBindSingleAgents(game)) return std::nullopt;
  DecompositionOptions split_options;
  split_options.threads = request.threads;
  split_options.max_gains_bytes = request.max_joint_gains_bytes;
  split_options.joint_step = request.joint_step;
  auto split = solveDecomposedIfSplit(withoutHardConstraints(game, /*keep_control_bounds=*/false), *request.options, split_options, request.initial_controls);
  if (!split || split->result.status != SolverStatus::kConverged) return std::nullopt;
  ConstraintReport report =
      measureConstraints(game, split->result.trajectory, request.options->constraint_tolerance);
  if (!(report.max_violation <= report.tolerance)) return std::nullopt;
  split->result.constraints = std::move(report);
  return split;
}

}  // namespace

GameSolution solveGame(const Game& game, const SolveRequest& request_in) {
  // Options left unset: the defaults with the scenario's solver: block, as the CLI has them.
  SolveRequest request = request_in;
  if (!request.options) request.options = scenarioSolverOptions(game.solver_defaults.settings);
  validateSolverOptions(*request.options);
  validateSolveRequest(request);
  GameSolution solution;
  solution.symmetrized = request.symmetrize;
  solution.game = request.symmetrize ? symmetrized(game) : game;
  const Game& g = solution.game;
  const PotentialCheck check = checkPotential(g);

  if (request.equilibria > 0) return solveEquilibria(std::move(solution), request);
  if (request.mode == SolveMode::kDecentralized) {
    if (request.solver == SolverChoice::kIlqGames)
      throw std::invalid_argument(
          "--mode decentralized runs best responses on the potential; --solver ilqgames is a joint solve only");
    DecentralizedResult run = solveDecentralized(g, *request.options, request.decentralized, request.initial_controls);
    solution.result = std::move(run.result);
    solution.sweeps = std::move(run.sweeps);
    solution.solver = "decentralized";
    return solution;
  }
  // Bounds and hard constraints: the augmented-Lagrangian Potential iLQR,
  // whose KKT points are variational generalized Nash equilibria. A
  // non-potential game has no potential to constrain.
  if (g.constrained()) {
    if (!check.is_potential)
      throw std::invalid_argument(
          "constrained games need a potential game: " + check.violations.front() +
          ". Bounds and hard constraints are solved as a generalized Nash equilibrium of the potential; "
          "solve the symmetrized game (each pair's weights averaged) with --symmetrize");
    if (request.solver == SolverChoice::kIlqGames)
      throw std::invalid_argument(
          "iLQGames does not handle bounds or hard constraints; use --solver potential_ilqr (or auto)");
    solution.solver = "potential_ilqr";
    if (auto split = solveDecomposedWhereRowsHold(g, request)) {
      solution.result = std::move(split->result);
      solution.decomposition = split->stats;
      return solution;
    }
    ConstrainedPotentialIlqr solver(g, *request.options);
    solution.result = request.initial_controls.empty() ? solver.solve() : solver.solve(request.initial_controls);
    return solution;
  }

  SolverChoice choice = request.solver;
  if (choice == SolverChoice::kAuto)
    choice = check.is_potential ? SolverChoice::kPotentialIlqr : SolverChoice::kIlqGames;

  if (choice == SolverChoice::kPotentialIlqr) {
    if (!check.is_potential)
      throw std::invalid_argument(
          "not a potential game: " + check.violations.front() +
          ". Potential iLQR needs every pair's weights equal. Either solve the game itself with "
          "--solver ilqgames, or solve the symmetrized game (each pair's weights averaged) with --symmetrize");
    solution.solver = "potential_ilqr";
    if (request.decompose) {  // independent groups of agents: solved apart (docs/scaling.md)
      DecompositionOptions split_options;
      split_options.threads = request.threads;
      split_options.max_gains_bytes = request.max_joint_gains_bytes;
      split_options.joint_step = request.joint_step;
      if (auto split = solveDecomposedIfSplit(g, *request.options, split_options, request.initial_controls)) {
        solution.result = std::move(split->result);
        solution.decomposition = split->stats;
        return solution;
      }
    }
    PotentialIlqr solver(g, *request.options);
    solution.result = request.initial_controls.empty() ? solver.solve() : solver.solve(request.initial_controls);
    solution.solver = "potential_ilqr";
    return solution;
  }

  solution.solver = "ilqgames";
  solution.equilibrium = request.equilibrium;
  // Unless told otherwise, iLQGames starts from the symmetrized game's
  // potential minimizer: from zero controls the game iteration often stalls
  // on crossings, from there it converges (docs/benchmarks.md).
  solution.warm_start = request.warm_start.value_or(WarmStart::kPotential);
  IlqGamesSolver solver(g, request.equilibrium, *request.options);
  if (!request.initial_controls.empty()) {
    solution.warm_start = WarmStart::kNone;
    solution.result = solver.solve(request.initial_controls);
  } else if (solution.warm_start == WarmStart::kPotential) {
    const Game averaged = symmetrized(g);
    PotentialIlqr warm(averaged, *request.options);
    const SolveResult& start = warm.solve();
    solution.warm_start_time_ms = start.solve_time_ms;
    solution.result = solver.solve(start.trajectory.u);
  } else {
    solution.result = solver.solve();
  }
  return solution;
}

}  // namespace pilqr
