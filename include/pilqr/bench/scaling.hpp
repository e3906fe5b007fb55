#pragma once
// Scaling in the number of agents: N unicycles swapping to antipodal points
// of a circle (every pair meets at the centre), and a spread-out variant
// (parallel lanes far apart: few pairs ever interact).
#include <functional>
#include <string>
#include <vector>

#include "pilqr/game.hpp"
#include "pilqr/solvers/solver_types.hpp"

namespace pilqr {

enum class ScalingVariant { kCircle, kSpread };

Game scalingGame(int agents, int horizon, ScalingVariant variant);

struct ScalingRow {
  int agents = 0;
  std::string solver;
  std::string variant;
  // Up to the last iteration: the final gains solve after it is left out.
  double per_iteration_ms = 0.0;
  double per_solve_ms = 0.0;
  int iterations = 0;
  SolverStatus status = SolverStatus::kConverged;
};

struct ScalingOptions {
  std::vector<int> agents{2, 4, 8, 16, 32, 64};
  int horizon = 50;
  // iLQGames' per-iteration cost grows like N^4 (N players' dense value
  // functions of size n = 4N): above this many agents it runs only
  // `baseline_probe_iterations` iterations, enough for its per-iteration time.
  int baseline_full_solve_max_agents = 16;
  int baseline_probe_iterations = 3;
  // Solves per (variant, N, solver); each row reports the medians.
  int repeat = 1;
  SolverOptions solver;
};

std::vector<ScalingRow> runScaling(const ScalingOptions& options,
                                   const std::function<void(const ScalingRow&)>& progress = {});
std::string scalingCsv(const std::vector<ScalingRow>& rows);
// Least-squares slope of log(per-iteration time) against log(N), over every
// row of that solver and variant, converged or not (a per-iteration cost
// means the same either way); python/pilqr/figures.py fits the same.
double fittedExponent(const std::vector<ScalingRow>& rows, const std::string& solver, const std::string& variant);

}  // namespace pilqr
