// SPDX-License-Identifier: BSD-3-Clause
// `pilqr solve SCENARIO`: solve a game (Potential iLQR, or iLQGames for a
// non-potential game), print a summary, write the result JSON.
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <limits>

#include "flag_checks.hpp"
#include "commands.hpp"
#include "interrupts.hpp"
#include "output_paths.hpp"
#include "iteration_progress.hpp"
#include "progress_line.hpp"
#include "solver_flags.hpp"
#include "pilqr/io/result_reader.hpp"
#include "pilqr/io/result_json.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/geometry/culled_costs.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/games/feedback_certificate.hpp"
#include "pilqr/games/local_certificate.hpp"
#include "pilqr/solve/solve_game.hpp"
#include "view_option.hpp"
// Constraints (docs/constraints.md): warnings on load, the violation in the summary.
#include "constraint_summary.hpp"
#include "scenario_input.hpp"
#include "selection_flag.hpp"

namespace pilqr::cli {
namespace {

struct SolveFlags {
  std::string scenario;
  std::string output;
  std::string init;
  std::shared_ptr<SolverFlagValues> solver_options = std::make_shared<SolverFlagValues>();
  bool quiet = false;
  bool gains = false;
  bool verify = false;
  std::string solver = "auto";
  std::string equilibrium = "open_loop";
  bool symmetrize = false;
  std::optional<std::string> warm_start;
  int threads = 0;
  bool joint_step = false;
  // --mode decentralized (docs/decentralized.md)
  std::string mode = "centralized";
  DecentralizedOptions decentralized;
  // --equilibria N (docs/equilibria.md)
  int equilibria = 0;
  std::string select = "lowest_potential";
};

std::string solverLabel(const GameSolution& s) {
  std::string label = s.solver;
  if (s.equilibrium) label += ", " + std::string(equilibriumName(*s.equilibrium)) + " Nash";
  if (s.warm_start == WarmStart::kPotential) label += ", warm-started from the potential";
  if (s.symmetrized) label += ", symmetrized game";
  return label;
}

void printSummary(const GameSolution& solution, std::ostream& out) {
  const Game& game = solution.game;
  const SolveResult& result = solution.result;
  const std::vector<double> costs = agentCostsCulled(game, result.trajectory);
  out << game.name << ": " << statusName(result.status) << " after " << result.iterations
            << (solution.solver == "decentralized" ? " sweeps in " : " iterations in ") << std::fixed << std::setprecision(3) << result.solve_time_ms << " ms ("
            << solverLabel(solution) << ")\n"
            << std::defaultfloat << std::setprecision(8);
  if (checkPotential(game).is_potential)
    out << "potential " << potentialCostCulled(game, result.trajectory) << "\n";
  else
    out << "not a potential game (pilqr check names the asymmetric pairs)\n";
  for (int i = 0; i < game.agentCount(); ++i)
    out << "  " << std::left << std::setw(12) << game.agents[i].name << " cost " << costs[i] << "\n";
  if (!game.couplings.empty()) {
    double d_prox = 0.0;
    for (const auto& c : game.couplings) d_prox = std::max(d_prox, c.reach());
    out << "min distance " << std::setprecision(4) << minPairDistanceCulled(game, result.trajectory.x)
              << " m (largest d_prox " << d_prox << " m)\n";
  }
  printConstraintSummary(game, result.constraints, out);
}

// One line per pair that crossed paths or passed close: "car2 before car1", "car2 passes car1 on the left".
std::string topologyLine(const Game& game, const Topology& topology) {
  std::string line;
  for (const PairTopology& p : topology.pairs) {
    if (p.turn == 0) continue;
    std::string part;
    if (std::abs(p.turn) == 2) {
      part = game.agents[p.b].name + (p.turn > 0 ? " above " : " below ") + game.agents[p.a].name;
    } else if (p.first >= 0) {
      const int second = p.first == p.a ? p.b : p.a;
      part = game.agents[p.first].name + " before " + game.agents[second].name;
    } else {
      part = game.agents[p.b].name + " passes " + game.agents[p.a].name + " on the " + (p.side > 0 ? "left" : "right");
    }
    line += (line.empty() ? "" : ", ") + part;
  }
  return line.empty() ? "no close pair" : line;
}

void printEquilibria(const GameSolution& solution, std::ostream& out) {
  const EquilibriumSet& set = *solution.equilibria;
  const Game& game = solution.game;
  out << set.equilibria.size() << (set.equilibria.size() == 1 ? " equilibrium" : " equilibria") << " (" << set.starts
      << " starts, " << set.topology_classes << " topology classes; " << std::fixed << std::setprecision(1)
      << set.solve_time_ms << " ms solving, " << set.certify_time_ms << " ms certifying, " << set.threads
      << (set.threads == 1 ? " thread" : " threads") << ")" << std::defaultfloat << "\n";
  for (size_t e = 0; e < set.equilibria.size(); ++e) {
    const FoundEquilibrium& q = set.equilibria[e];
    out << (static_cast<int>(e) == solution.selected ? "* " : "  ") << "#" << e << " potential " << std::setprecision(10)
        << q.potential << std::defaultfloat << "  " << topologyLine(game, q.topology) << "\n";
  }
  if (solution.selected >= 0)
    out << "selected #" << solution.selected << " (" << selectionRuleName(solution.selection.rule) << ")\n";
  else
    out << "no equilibrium converged and passed its certificate: the result is the default start's solve\n";
}

void setEquilibriaJson(const GameSolution& solution, ResultJsonOptions& options) {
  if (!solution.equilibria) return;
  options.equilibria = &*solution.equilibria;
  options.selection = solution.selection;
  options.selected = solution.selected;
}

}  // namespace

Command addSolveCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("solve", "Solve a scenario: Potential iLQR, or iLQGames for a non-potential game");
  auto flags = std::make_shared<SolveFlags>();
  sub->add_option("scenario", flags->scenario, "Scenario YAML file")->required();
  sub->add_option("-o,--output", flags->output, "Write the result JSON here ('-': standard output, the summary "
                                                "then goes to standard error); never one of the inputs");
  sub->add_option("--init", flags->init,
                  "Start from this result JSON's controls (docs/result-format.md; agents, horizon and dynamics "
                  "must match the scenario's)");
  addSolverOptionFlags(*sub, flags->solver_options);
  sub->add_flag("--gains", flags->gains, "Include feedback gains in the result JSON");
  sub->add_flag("--verify", flags->verify,
                "Certify the result (each agent's best response) and add a \"nash\" block to the result JSON");
  sub->add_option("--solver", flags->solver,
                  "auto (Potential iLQR for potential games, else iLQGames) | potential_ilqr | ilqgames")
      ->check(CLI::IsMember({"auto", "potential_ilqr", "ilqgames"}));
  sub->add_option("--equilibrium", flags->equilibrium, "iLQGames equilibrium: open_loop (default) | feedback")
      ->check(CLI::IsMember({"open_loop", "feedback"}));
  sub->add_flag("--symmetrize", flags->symmetrize,
                "Average each pair's two weights and solve that potential game");
  sub->add_option("--warm-start", flags->warm_start,
                  "iLQGames start: potential (default: the symmetrized game's Potential iLQR solution) | "
                  "none (zero controls)")
      ->check(CLI::IsMember({"none", "potential"}));
  sub->add_option("--threads", flags->threads,
                  "Threads for the independent groups of agents of a decomposed solve (default: every core; "
                  "docs/scaling.md)")
      ->check(flag_checks::integerAtLeast(0));
  sub->add_flag("--joint-step", flags->joint_step,
                "Decomposed solve: one regularization and step size for all groups of agents, so the iterates "
                "are those of the joint solve (its backward pass block by block; docs/scaling.md)");
  // Decentralized mode: its flags in one block.
  sub->add_option("--mode", flags->mode,
                  "centralized (default: one joint solve) | decentralized (each agent best-responds to its "
                  "neighbours' plans in Gauss-Seidel sweeps; docs/decentralized.md)")
      ->check(CLI::IsMember({"centralized", "decentralized"}));
  sub->add_option("--communication-radius", flags->decentralized.communication_radius,
                  "Decentralized: distance (m) within which an agent hears another's plan (default 0: automatic, "
                  "3 d_prox + one step's travel)")
      ->check(flag_checks::nonNegativeNumber());
  sub->add_option("--max-sweeps", flags->decentralized.max_sweeps, "Decentralized: most sweeps (default 100)")
      ->check(flag_checks::positiveInteger());
  sub->add_option("--max-cluster-size", flags->decentralized.max_cluster_size,
                  "Decentralized: agents in contact decide together in clusters of at most this many (default 8; "
                  "1: every agent alone)")
      ->check(flag_checks::positiveInteger());
  sub->add_option("--sweep-threads", flags->decentralized.threads,
                  "Decentralized: threads planning one colour class side by side (default 1; 0: the "
                  "hardware concurrency)")
      ->check(flag_checks::integerAtLeast(0));
  sub->add_option("--equilibria", flags->equilibria,
                  "Enumerate up to N distinct certified equilibria (one start per topology class: who passes whom "
                  "first, on which side) and return the selected one; the JSON lists them all (docs/equilibria.md)")
      ->check(flag_checks::positiveInteger());
  sub->add_option("--select", flags->select,
                  "With --equilibria: lowest_potential (default) | total_cost | agent:NAME (that agent's lowest own "
                  "cost) | closest:RESULT.json (nearest to a previous plan)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            return isSelectionRuleText(text) ? "" : "expected lowest_potential, total_cost, agent:NAME or "
                                                    "closest:RESULT.json, got '" + text + "'";
          },
          "RULE"));
  sub->add_flag("-q,--quiet", flags->quiet, "Print nothing but errors");
  const auto view = addViewOption(sub);
  return [flags, view]() {
    requireViewerIfAsked(*view);
    flags->scenario = resolveScenarioArgument(flags->scenario);
    if (flags->select != "lowest_potential" && flags->equilibria == 0)
      throw std::invalid_argument("--select chooses among equilibria: it needs --equilibria N");
    OutputPaths()
        .input(flags->scenario)
        .input(flags->init)
        .input(selectionInput(flags->select))
        .file("--output", flags->output)
        .file("--view", *view)
        .check();
    const Game game = loadScenarioReportingWarnings(flags->scenario, flags->quiet);
    SolveRequest request;
    request.options = solverOptionsFor(game, *flags->solver_options);
    request.solver = *parseSolverChoice(flags->solver);
    request.equilibrium = *parseEquilibrium(flags->equilibrium);
    request.symmetrize = flags->symmetrize;
    request.threads = flags->threads;
    request.joint_step = flags->joint_step;
    if (flags->gains) request.max_joint_gains_bytes = std::numeric_limits<double>::infinity();
    if (flags->warm_start) request.warm_start = parseWarmStart(*flags->warm_start);
    request.mode = *parseSolveMode(flags->mode);
    request.decentralized = flags->decentralized;
    if (!flags->init.empty()) request.initial_controls = readResultFile(flags->init, game).u;
    request.equilibria = flags->equilibria;
    if (flags->equilibria > 0) request.selection = selectionFromFlag(flags->select, game);
    const bool to_stdout = toStdout(flags->output);
    std::ostream& log = to_stdout || toStdout(*view) ? std::cerr : std::cout;

    IterationProgress iterations(request.options->max_iterations);
    request.options->iteration_observer = &iterations;
    const GameSolution solution = [&] {
      ProgressLine progress("solving " + game.name + " (" + std::to_string(game.horizon) + " steps)", !flags->quiet,
                            [&iterations] { return iterations.progress(); });
      return solveGame(game, request);
    }();
    const SolveResult& result = solution.result;
    std::optional<NashCertificate> nash;
    // A feedback solve is certified as `pilqr verify --feedback` does: best
    // responses against the others' feedback policies (the result's gains).
    const bool feedback = solution.equilibrium == Equilibrium::kFeedback;
    if (flags->verify) {
      ProgressLine progress("certifying " + game.name, !flags->quiet);
      nash = feedback ? certifyFeedbackNash(solution.game, result.trajectory, result.gains, defaultCertificateOptions())
                      : certifyNashAtScale(solution.game, result.trajectory, defaultCertificateOptions());
    }
    if (!flags->output.empty()) {
      ResultJsonOptions json_options;
      json_options.solver = solution.solver;
      if (solution.equilibrium) json_options.equilibrium = equilibriumName(*solution.equilibrium);
      json_options.symmetrized = solution.symmetrized;
      if (solution.warm_start == WarmStart::kPotential) json_options.warm_start = "potential";
      json_options.include_gains = flags->gains;
      json_options.nash = nash ? &*nash : nullptr;
      json_options.nash_feedback = feedback;
      json_options.decomposition = solution.decomposition ? &*solution.decomposition : nullptr;
      setEquilibriaJson(solution, json_options);
      const std::string json = resultToJson(solution.game, result, json_options);
      HoldInterrupts hold;  // a result file is whole or absent
      if (to_stdout) {
        std::cout << json << std::flush;
        checkStdout();
      } else {
        writeFileAtomically(flags->output, json);
      }
    }
    if (!view->empty()) {
      ResultJsonOptions view_options;
      view_options.solver = solution.solver;
      view_options.nash = nash ? &*nash : nullptr;
      view_options.nash_feedback = feedback;
      setEquilibriaJson(solution, view_options);
      writeViewIfAsked(*view, resultToJson(solution.game, result, view_options), flags->scenario);
    }
    if (!flags->quiet) printSummary(solution, log);
    if (!flags->quiet && solution.equilibria) printEquilibria(solution, log);
    if (!flags->quiet && !solution.sweeps.empty()) {
      log << "potential after each sweep:" << std::setprecision(8);
      for (const auto& s : solution.sweeps) log << " " << s.potential;
      log << "\n";
    }
    // --verify: the certificate's verdict is part of the exit code (pilqr verify's).
    std::optional<NashVerdict> verdict;
    if (nash) verdict = nashVerdict(solution.game, *nash, kDefaultNashTolerance, feedback);
    if (!flags->quiet && verdict) log << "verify: " << verdict->text << " (pilqr verify for the table)\n";
    return result.converged() && (!verdict || verdict->holds) ? kExitOk : kExitNotConverged;
  };
}

}  // namespace pilqr::cli
