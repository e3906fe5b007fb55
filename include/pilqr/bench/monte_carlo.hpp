#pragma once
// The paper's Monte Carlo study (Fig. 2): random initial conditions around a
// scenario, each instance solved cold by Potential iLQR and by iLQGames
// (feedback Nash, same tolerances), interleaved so that machine drift hits
// both solvers alike.
#include <functional>
#include <string>
#include <vector>

#include "pilqr/game.hpp"
#include "pilqr/solvers/ilqgames.hpp"

namespace pilqr {

struct MonteCarloOptions {
  int instances = 1000;
  unsigned seed = 1;
  int threads = 0;  // 0: every core
  // Initial-condition distribution, uniform around each agent's x0:
  double position_spread = 1.0;  // m, each of px, py
  double heading_spread = 0.1;   // rad (unicycle/bicycle heading)
  double speed_spread = 0.5;     // m/s (unicycle/bicycle speed)
  Equilibrium baseline_equilibrium = Equilibrium::kFeedback;
  SolverOptions solver;
};

struct MonteCarloRow {
  int instance = 0;
  std::string solver;
  double time_ms = 0.0;
  int iterations = 0;
  SolverStatus status = SolverStatus::kConverged;
  double potential = 0.0;
  double min_distance = 0.0;
};

struct SolverSummary {
  double mean_ms = 0, sd_ms = 0, median_ms = 0, p95_ms = 0, max_ms = 0, success_rate = 0;
  int successes = 0;
};

struct MonteCarloSummary {
  int instances = 0;
  SolverSummary potential_ilqr, ilqgames;
  double ratio_median = 0.0, ratio_mean = 0.0;  // iLQGames / Potential iLQR over instances both solved
  int both_solved = 0;
};

// The instance'th perturbed game (deterministic in seed and instance).
Game perturbedInstance(const Game& base, const MonteCarloOptions& options, int instance);

std::vector<MonteCarloRow> runMonteCarlo(const Game& base, const MonteCarloOptions& options,
                                         const std::function<void(int done, int total)>& progress = {});
MonteCarloSummary summarize(const std::vector<MonteCarloRow>& rows, int instances);

std::string monteCarloCsv(const std::vector<MonteCarloRow>& rows);
std::string monteCarloSummaryJson(const MonteCarloSummary& summary, const MonteCarloOptions& options);

}  // namespace pilqr
