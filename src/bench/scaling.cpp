#include "pilqr/bench/scaling.hpp"

#include <cmath>
#include <cstdio>

#include "pilqr/bench/statistics.hpp"
#include "pilqr/solvers/ilqgames.hpp"
#include "pilqr/solvers/ilqr.hpp"

namespace pilqr {

Game scalingGame(int agents, int horizon, ScalingVariant variant) {
  Game g;
  g.name = std::string(variant == ScalingVariant::kCircle ? "circle" : "spread") + std::to_string(agents);
  g.dt = 0.1;
  g.horizon = horizon;
  const double radius = 10.0 * std::max(1.0, agents / 6.0);  // keeps neighbours ~d_prox apart on the circle
  for (int i = 0; i < agents; ++i) {
    Agent a;
    a.name = "robot" + std::to_string(i);
    a.dynamics_name = "unicycle";
    a.dynamics = makeDynamics("unicycle");
    Vector start(4), goal(4);
    if (variant == ScalingVariant::kCircle) {
      const double angle = 2.0 * M_PI * i / agents;
      const double x = radius * std::cos(angle), y = radius * std::sin(angle);
      const double heading = std::atan2(-y, -x);
      start << x, y, heading, 2.0;
      goal << -x, -y, heading, 2.0;
    } else {
      // Lanes 5 m apart, all heading +x: only neighbours can come near (d_prox 2 m).
      start << 0.0, 5.0 * i, 0.0, 2.0;
      goal << 2.0 * radius, 5.0 * i + ((i % 2) ? 1.0 : -1.0), 0.0, 2.0;
    }
    a.x0 = start;
    a.tracking.goal = goal;
    a.tracking.u_ref = Vector::Zero(2);
    a.tracking.Q = Vector((Vector(4) << 0.5, 0.5, 0.0, 1.0).finished()).asDiagonal();
    a.tracking.R = Vector((Vector(2) << 2.0, 1.0).finished()).asDiagonal();
    a.tracking.Qf = Vector((Vector(4) << 20.0, 20.0, 0.0, 5.0).finished()).asDiagonal();
    g.agents.push_back(a);
  }
  for (int i = 0; i < agents; ++i)
    for (int j = i + 1; j < agents; ++j) {
      ProximityCoupling c;
      c.first = i;
      c.second = j;
      c.cost.d_prox = 2.0;
      c.cost.dim = 2;
      c.weight_first = c.weight_second = 100.0;
      g.couplings.push_back(c);
    }
  return g;
}

namespace {
// The log's last entry is the last iteration; the final gains solve comes after it.
double perIterationMs(const SolveResult& r) {
  if (r.log.empty() || r.log.back().iteration == 0) return r.solve_time_ms / std::max(1, r.iterations);
  return r.log.back().time_ms / r.log.back().iteration;
}
}  // namespace

std::vector<ScalingRow> runScaling(const ScalingOptions& options,
                                   const std::function<void(const ScalingRow&)>& progress) {
  std::vector<ScalingRow> rows;
  for (ScalingVariant variant : {ScalingVariant::kCircle, ScalingVariant::kSpread}) {
    const std::string variant_name = variant == ScalingVariant::kCircle ? "circle" : "spread";
    for (int n : options.agents) {
      const Game game = scalingGame(n, options.horizon, variant);
      SolverOptions baseline = options.solver;
      if (n > options.baseline_full_solve_max_agents) baseline.max_iterations = options.baseline_probe_iterations;
      PotentialIlqr potential(game, options.solver);
      IlqGamesSolver game_solver(game, Equilibrium::kFeedback, baseline);
      for (const char* solver : {"potential_ilqr", "ilqgames"}) {
        std::vector<double> per_iteration, per_solve;
        ScalingRow row{n, solver, variant_name, 0.0, 0.0, 0, SolverStatus::kConverged};
        for (int r = 0; r < std::max(1, options.repeat); ++r) {
          const SolveResult& result = std::string(solver) == "potential_ilqr" ? potential.solve() : game_solver.solve();
          per_iteration.push_back(perIterationMs(result));
          per_solve.push_back(result.solve_time_ms);
          row.iterations = result.iterations;  // deterministic: the same every repeat
          row.status = result.status;
        }
        row.per_iteration_ms = stats::median(per_iteration);
        row.per_solve_ms = stats::median(per_solve);
        rows.push_back(row);
        if (progress) progress(row);
      }
    }
  }
  return rows;
}

std::string scalingCsv(const std::vector<ScalingRow>& rows) {
  std::string out = "agents,solver,variant,per_iteration_ms,per_solve_ms,iterations,status\n";
  char line[256];
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line, "%d,%s,%s,%.6f,%.6f,%d,%s\n", r.agents, r.solver.c_str(), r.variant.c_str(),
                  r.per_iteration_ms, r.per_solve_ms, r.iterations, std::string(statusName(r.status)).c_str());
    out += line;
  }
  return out;
}

double fittedExponent(const std::vector<ScalingRow>& rows, const std::string& solver, const std::string& variant) {
  std::vector<double> agents, per_iteration;
  for (const auto& r : rows) {
    if (r.solver != solver || r.variant != variant) continue;
    agents.push_back(r.agents);
    per_iteration.push_back(r.per_iteration_ms);
  }
  return stats::logLogSlope(agents, per_iteration);
}

}  // namespace pilqr
