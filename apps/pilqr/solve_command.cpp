// `pilqr solve SCENARIO`: Potential iLQR from zero controls, summary and result JSON.
#include <cstdio>
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "pilqr/io/result_json.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/objective.hpp"
#include "pilqr/solvers/ilqr.hpp"

namespace pilqr::cli {
namespace {

struct SolveFlags {
  std::string scenario;
  std::string output;
  std::optional<int> max_iterations;
  std::optional<double> tolerance;
  bool quiet = false;
  bool gains = false;
};

void printSummary(const Game& game, const SolveResult& result) {
  const std::vector<double> costs = agentCosts(game, result.trajectory);
  std::cout << std::setprecision(6);
  std::cout << game.name << ": " << statusName(result.status) << " after " << result.iterations
            << " iterations in " << std::fixed << std::setprecision(3) << result.solve_time_ms
            << " ms (potential_ilqr)\n"
            << std::defaultfloat << std::setprecision(8) << "potential " << result.cost << "\n";
  for (int i = 0; i < game.agentCount(); ++i)
    std::cout << "  " << std::left << std::setw(12) << game.agents[i].name << " cost " << costs[i] << "\n";
  if (!game.couplings.empty()) {
    double d_prox = 0.0;
    for (const auto& c : game.couplings) d_prox = std::max(d_prox, c.cost.d_prox);
    std::cout << "min distance " << std::setprecision(4) << minPairDistance(game, result.trajectory.x)
              << " m (largest d_prox " << d_prox << " m)\n";
  }
}

}  // namespace

Command addSolveCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("solve", "Solve a scenario's potential game by Potential iLQR");
  auto flags = std::make_shared<SolveFlags>();
  sub->add_option("scenario", flags->scenario, "Scenario YAML file")->required();
  sub->add_option("-o,--output", flags->output, "Write the result JSON here");
  sub->add_option("--max-iterations", flags->max_iterations, "Iteration cap (default: scenario's, else 100)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--tolerance", flags->tolerance, "Relative cost-decrease tolerance (default 1e-6)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--gains", flags->gains, "Include feedback gains in the result JSON");
  sub->add_flag("-q,--quiet", flags->quiet, "Print nothing but errors");
  return [flags]() {
    const Game game = loadScenarioFile(flags->scenario);
    SolverOptions options;
    options.max_iterations =
        flags->max_iterations.value_or(game.solver_defaults.max_iterations.value_or(options.max_iterations));
    options.tolerance = flags->tolerance.value_or(game.solver_defaults.tolerance.value_or(options.tolerance));
    PotentialIlqr solver(game, options);
    const SolveResult& result = solver.solve();
    if (!flags->output.empty()) {
      ResultJsonOptions json_options;
      json_options.include_gains = flags->gains;
      writeFileAtomically(flags->output, resultToJson(game, result, json_options));
    }
    if (!flags->quiet) printSummary(game, result);
    return result.converged() ? kExitOk : kExitNotConverged;
  };
}

}  // namespace pilqr::cli
