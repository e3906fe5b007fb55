#include "pilqr/bench/monte_carlo.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "pilqr/objective.hpp"
#include "pilqr/solvers/ilqr.hpp"

namespace pilqr {
namespace {

MonteCarloRow row(int instance, const char* solver, const Game& game, const SolveResult& r) {
  return {instance, solver, r.solve_time_ms, r.iterations, r.status, potentialCost(game, r.trajectory),
          minPairDistance(game, r.trajectory.x)};
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::max<size_t>(rank, 1) - 1];
}

SolverSummary summarizeSolver(const std::vector<MonteCarloRow>& rows, const std::string& solver, int instances) {
  std::vector<double> t;
  int ok = 0;
  for (const auto& r : rows) {
    if (r.solver != solver) continue;
    t.push_back(r.time_ms);
    ok += r.status == SolverStatus::kConverged;
  }
  SolverSummary s;
  if (t.empty()) return s;
  double sum = 0.0, sq = 0.0;
  for (double x : t) sum += x;
  s.mean_ms = sum / t.size();
  for (double x : t) sq += (x - s.mean_ms) * (x - s.mean_ms);
  s.sd_ms = t.size() > 1 ? std::sqrt(sq / (t.size() - 1)) : 0.0;
  s.median_ms = percentile(t, 0.5);
  s.p95_ms = percentile(t, 0.95);
  s.max_ms = *std::max_element(t.begin(), t.end());
  s.successes = ok;
  s.success_rate = static_cast<double>(ok) / std::max(1, instances);
  return s;
}

}  // namespace

Game perturbedInstance(const Game& base, const MonteCarloOptions& o, int instance) {
  std::mt19937 rng(o.seed * 1000003u + static_cast<unsigned>(instance));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Game g = base;
  for (auto& a : g.agents) {
    a.x0(0) += o.position_spread * unit(rng);
    a.x0(1) += o.position_spread * unit(rng);
    const auto name = a.dynamics_name;
    if (name == "unicycle" || name == "bicycle") {
      a.x0(2) += o.heading_spread * unit(rng);
      a.x0(3) += o.speed_spread * unit(rng);
    }
  }
  return g;
}

std::vector<MonteCarloRow> runMonteCarlo(const Game& base, const MonteCarloOptions& options,
                                         const std::function<void(int, int)>& progress) {
  const int threads = options.threads > 0 ? options.threads
                                          : std::max(1u, std::thread::hardware_concurrency());
  std::vector<MonteCarloRow> rows(2 * static_cast<size_t>(options.instances));
  std::atomic<int> next{0}, done{0};
  std::mutex progress_mutex;
  SolverOptions baseline = options.solver;
  auto worker = [&]() {
    // Model/data split: each thread owns its games and solver workspaces;
    // nothing mutable is shared but the row slots it alone writes.
    for (int i = next++; i < options.instances; i = next++) {
      const Game game = perturbedInstance(base, options, i);
      PotentialIlqr potential(game, options.solver);
      IlqGamesSolver game_solver(game, options.baseline_equilibrium, baseline);
      // Interleaved: both solvers on the same instance back to back; the
      // order alternates so neither always runs on a warmer cache.
      if (i % 2 == 0) {
        rows[2 * i] = row(i, "potential_ilqr", game, potential.solve());
        rows[2 * i + 1] = row(i, "ilqgames", game, game_solver.solve());
      } else {
        rows[2 * i + 1] = row(i, "ilqgames", game, game_solver.solve());
        rows[2 * i] = row(i, "potential_ilqr", game, potential.solve());
      }
      const int d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(d, options.instances);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  return rows;
}

MonteCarloSummary summarize(const std::vector<MonteCarloRow>& rows, int instances) {
  MonteCarloSummary s;
  s.instances = instances;
  s.potential_ilqr = summarizeSolver(rows, "potential_ilqr", instances);
  s.ilqgames = summarizeSolver(rows, "ilqgames", instances);
  std::vector<double> ratios;
  for (int i = 0; i < instances; ++i) {
    const MonteCarloRow *p = nullptr, *g = nullptr;
    for (const auto* r : {&rows[2 * i], &rows[2 * i + 1]}) (r->solver == "potential_ilqr" ? p : g) = r;
    if (p && g && p->status == SolverStatus::kConverged && g->status == SolverStatus::kConverged && p->time_ms > 0)
      ratios.push_back(g->time_ms / p->time_ms);
  }
  s.both_solved = static_cast<int>(ratios.size());
  if (!ratios.empty()) {
    s.ratio_median = percentile(ratios, 0.5);
    double sum = 0.0;
    for (double r : ratios) sum += r;
    s.ratio_mean = sum / ratios.size();
  }
  return s;
}

std::string monteCarloCsv(const std::vector<MonteCarloRow>& rows) {
  std::string out = "instance,solver,time_ms,iterations,status,potential,min_distance\n";
  char line[256];
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line, "%d,%s,%.6f,%d,%s,%.10g,%.6g\n", r.instance, r.solver.c_str(), r.time_ms,
                  r.iterations, std::string(statusName(r.status)).c_str(), r.potential, r.min_distance);
    out += line;
  }
  return out;
}

std::string monteCarloSummaryJson(const MonteCarloSummary& s, const MonteCarloOptions& o) {
  using nlohmann::json;
  auto solver = [](const SolverSummary& x) {
    return json{{"mean_ms", x.mean_ms}, {"sd_ms", x.sd_ms},     {"median_ms", x.median_ms},
                {"p95_ms", x.p95_ms},   {"max_ms", x.max_ms},   {"success_rate", x.success_rate},
                {"successes", x.successes}};
  };
  json doc{{"instances", s.instances},
           {"potential_ilqr", solver(s.potential_ilqr)},
           {"ilqgames", solver(s.ilqgames)},
           {"ratio_median", s.ratio_median},
           {"ratio_mean", s.ratio_mean},
           {"both_solved", s.both_solved},
           {"baseline_equilibrium", std::string(equilibriumName(o.baseline_equilibrium))},
           {"seed", o.seed},
           {"distribution",
            {{"position_spread_m", o.position_spread},
             {"heading_spread_rad", o.heading_spread},
             {"speed_spread_mps", o.speed_spread}}}};
  return doc.dump(1) + "\n";
}

}  // namespace pilqr
