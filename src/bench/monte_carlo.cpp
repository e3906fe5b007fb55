// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/bench/monte_carlo.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>

#include "pilqr/bench/certified_time.hpp"
#include "pilqr/bench/statistics.hpp"
#include "pilqr/core/parallel_for.hpp"
#include "pilqr/core/version.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/solve/solve_game.hpp"

namespace pilqr {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Times are kept at the CSV's resolution (1e-6 ms), so the summary is
// exactly what a re-computation from results.csv gives.
double atCsvResolution(double ms) { return std::isfinite(ms) ? std::round(ms * 1e6) / 1e6 : kNaN; }

MonteCarloRow row(int instance, const char* solver, const Game& solved, const SolveResult& r,
                  const IterateRecorder& recorder, const GapFunction* gap) {
  MonteCarloRow out{instance, solver, atCsvResolution(r.solve_time_ms - recorder.overheadMs()), r.iterations,
                    r.status, potentialCost(solved, r.trajectory), minPairDistance(solved, r.trajectory.x)};
  if (gap) {
    const CertifiedTimes c = certifiedTimes(recorder, *gap);
    out.final_gap = c.final_gap;
    for (size_t t = 0; t < kMatchedGaps.size(); ++t) out.time_to_gap_ms[t] = atCsvResolution(c.time_to_gap_ms[t]);
  }
  return out;
}

SolverSummary summarizeSolver(const std::vector<MonteCarloRow>& rows, const std::string& solver, int instances) {
  std::vector<double> t, converged;
  for (const auto& r : rows) {
    if (r.solver != solver) continue;
    t.push_back(r.time_ms);
    if (r.status == SolverStatus::kConverged) converged.push_back(r.time_ms);
  }
  SolverSummary s;
  if (t.empty()) return s;
  s.mean_ms = stats::mean(t);
  s.mean_converged_ms = converged.empty() ? kNaN : stats::mean(converged);
  s.sd_ms = stats::sampleSd(t);
  s.median_ms = stats::median(t);
  s.p95_ms = stats::percentile(t, 0.95);
  s.max_ms = *std::max_element(t.begin(), t.end());
  s.successes = static_cast<int>(converged.size());
  s.success_rate = static_cast<double>(converged.size()) / std::max(1, instances);
  return s;
}

// The row of `solver` for instance i (null when there is none): rows hold
// `per_instance` consecutive rows per instance.
const MonteCarloRow* rowOf(const std::vector<MonteCarloRow>& rows, int i, int per_instance, const char* solver) {
  for (int k = 0; k < per_instance; ++k) {
    const size_t at = static_cast<size_t>(per_instance) * i + k;
    if (at < rows.size() && rows[at].solver == solver) return &rows[at];
  }
  return nullptr;
}

int rowsPerInstance(const std::vector<MonteCarloRow>& rows, int instances) {
  return instances > 0 ? static_cast<int>(rows.size()) / instances : 0;
}

ReachedSummary reached(const std::vector<MonteCarloRow>& rows, const std::string& solver, size_t target) {
  std::vector<double> t;
  for (const auto& r : rows)
    if (r.solver == solver && std::isfinite(r.time_to_gap_ms[target])) t.push_back(r.time_to_gap_ms[target]);
  if (t.empty()) return {0, kNaN, kNaN};
  return {static_cast<int>(t.size()), stats::median(t), stats::mean(t)};
}

// Potential iLQR against `baseline` (kBaseline or kWarmBaseline) at one gap target.
MatchedSummary summarizeMatched(const std::vector<MonteCarloRow>& rows, int instances, size_t target,
                                const char* baseline) {
  MatchedSummary m;
  m.gap = kMatchedGaps[target];
  m.potential_ilqr = reached(rows, kPotentialIlqr, target);
  m.ilqgames = reached(rows, baseline, target);
  const int per_instance = rowsPerInstance(rows, instances);
  std::vector<double> ratios;
  for (int i = 0; i < instances; ++i) {
    const MonteCarloRow *p = rowOf(rows, i, per_instance, kPotentialIlqr), *g = rowOf(rows, i, per_instance, baseline);
    if (!p || !g) continue;
    const double tp = p->time_to_gap_ms[target], tg = g->time_to_gap_ms[target];
    if (std::isfinite(tp) && std::isfinite(tg) && tp > 0) ratios.push_back(tg / tp);
  }
  m.both_reached = static_cast<int>(ratios.size());
  if (ratios.empty()) {
    m.ratio_median = kNaN;
    m.ratio_ci95 = {kNaN, kNaN};
  } else {
    m.ratio_median = stats::median(ratios);
    m.ratio_ci95 = stats::bootstrapMedianCi95(ratios);
  }
  return m;
}

std::string stoppingRule(const MonteCarloOptions& o, bool potential) {
  char text[160];
  if (potential) {
    std::snprintf(text, sizeof text, "relative cost decrease below %g (Potential iLQR)", o.solver.tolerance);
  } else if (o.baseline_state_tolerance > 0) {
    std::snprintf(text, sizeof text, "largest state change at most %g (original iLQGames)",
                  o.baseline_state_tolerance);
  } else if (o.baseline_equilibrium == Equilibrium::kOpenLoop) {
    // Where some agent's own model is indefinite the run ends saddle, which counts as not converged.
    std::snprintf(text, sizeof text,
                  "every agent's predicted unilateral improvement below %g (relative), its own model positive definite",
                  o.solver.tolerance);
  } else {
    std::snprintf(text, sizeof text, "every agent's cost change below step * %g (relative), mu = 0",
                  o.solver.tolerance);
  }
  return text;
}

}  // namespace

std::string baselineName(const MonteCarloOptions& o) {
  return "ilqgames_" + std::string(equilibriumName(o.baseline_equilibrium));
}

bool solvesSymmetrized(const Game& base) { return !checkPotential(base).is_potential; }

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
  const int per_instance = options.warm_baseline ? 3 : 2;
  std::vector<MonteCarloRow> rows(static_cast<size_t>(per_instance) * static_cast<size_t>(options.instances));
  std::atomic<int> done{0};
  std::atomic<bool> failed{false};  // after a failure the remaining instances are not started
  std::mutex progress_mutex;
  const bool symmetrize = solvesSymmetrized(base);
  // The baseline does no iLQR work of its own during benchmarks.
  SolverOptions baseline = options.solver;
  baseline.best_response_polishes = 0;
  baseline.state_change_tolerance = options.baseline_state_tolerance;
  const bool feedback_baseline = options.baseline_equilibrium == Equilibrium::kFeedback;
  const int capacity = 2 * std::max(options.solver.max_iterations, 1) + 2;
  // Model/data split: each task owns its games and solver workspaces;
  // nothing mutable is shared but the row slots it alone writes.
  parallelFor(options.instances, options.threads, [&](int i) {
    if (failed) return;
    try {
      {
        const Game game = perturbedInstance(base, options, i);
        const Game potential_game = symmetrize ? symmetrized(game) : game;
        PotentialIlqr potential(potential_game, options.solver);
        IlqGamesSolver game_solver(game, options.baseline_equilibrium, baseline);
        IterateRecorder potential_iterates(capacity, Trajectory::zeros(game));
        IterateRecorder game_iterates(capacity, Trajectory::zeros(game));
        potential.setIterateRecorder(&potential_iterates);
        game_solver.setIterateRecorder(&game_iterates);
        std::optional<IlqGamesSolver> warm_solver;
        std::optional<IterateRecorder> warm_iterates;
        if (options.warm_baseline) {
          warm_solver.emplace(game, options.baseline_equilibrium, baseline);
          warm_iterates.emplace(capacity, Trajectory::zeros(game));
          warm_solver->setIterateRecorder(&*warm_iterates);
        }
        // Interleaved: both solvers on the same instance back to back; the
        // order alternates so neither always runs on a warmer cache.
        // Certification comes after both solves, outside the timed region.
        const SolveResult *p = nullptr, *g = nullptr;
        if (i % 2 == 0) {
          p = &potential.solve();
          g = &game_solver.solve();
        } else {
          g = &game_solver.solve();
          p = &potential.solve();
        }
        // The warm-started baseline starts where Potential iLQR ended.
        const SolveResult* w = warm_solver ? &warm_solver->solve(p->trajectory.u) : nullptr;
        // Both are certified on the game itself (for a non-potential game, the
        // symmetrized solution is judged as an answer to the real game).
        const GapFunction gap = openLoopGap(game);
        // A feedback equilibrium is judged by the feedback certificate.
        const GapFunction baseline_gap = feedback_baseline ? feedbackGap(game) : gap;
        const size_t first = static_cast<size_t>(per_instance) * i;
        rows[first] = row(i, kPotentialIlqr, potential_game, *p, potential_iterates, options.certify ? &gap : nullptr);
        rows[first + 1] = row(i, kBaseline, game, *g, game_iterates, options.certify ? &baseline_gap : nullptr);
        if (w) {
          MonteCarloRow warm =
              row(i, kWarmBaseline, game, *w, *warm_iterates, options.certify ? &baseline_gap : nullptr);
          // Counted: the warm start is Potential iLQR's whole solve of this instance.
          warm.warm_start_ms = rows[first].time_ms;
          warm.time_ms = atCsvResolution(warm.time_ms + warm.warm_start_ms);
          for (double& t : warm.time_to_gap_ms) t = atCsvResolution(t + warm.warm_start_ms);
          rows[first + 2] = warm;
        }
        const int d = ++done;
        if (progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress(d, options.instances);
        }
      }
    } catch (...) {
      failed = true;
      throw;  // parallelFor rethrows the first failure once every thread has joined
    }
  });
  return rows;
}

MonteCarloSummary summarize(const std::vector<MonteCarloRow>& rows, int instances) {
  MonteCarloSummary s;
  s.instances = instances;
  s.potential_ilqr = summarizeSolver(rows, kPotentialIlqr, instances);
  s.ilqgames = summarizeSolver(rows, kBaseline, instances);
  const int per_instance = rowsPerInstance(rows, instances);
  std::vector<double> ratios;
  for (int i = 0; i < instances; ++i) {
    const MonteCarloRow *p = rowOf(rows, i, per_instance, kPotentialIlqr), *g = rowOf(rows, i, per_instance, kBaseline);
    if (p && g && p->status == SolverStatus::kConverged && g->status == SolverStatus::kConverged && p->time_ms > 0)
      ratios.push_back(g->time_ms / p->time_ms);
  }
  s.both_solved = static_cast<int>(ratios.size());
  s.ratio_median = ratios.empty() ? kNaN : stats::median(ratios);
  s.ratio_mean = ratios.empty() ? kNaN : stats::mean(ratios);
  for (size_t t = 0; t < kMatchedGaps.size(); ++t) s.matched.push_back(summarizeMatched(rows, instances, t, kBaseline));
  s.warm_baseline =
      std::any_of(rows.begin(), rows.end(), [](const MonteCarloRow& r) { return r.solver == kWarmBaseline; });
  if (s.warm_baseline) {
    s.ilqgames_warm = summarizeSolver(rows, kWarmBaseline, instances);
    for (size_t t = 0; t < kMatchedGaps.size(); ++t)
      s.matched_warm.push_back(summarizeMatched(rows, instances, t, kWarmBaseline));
  }
  return s;
}

std::string monteCarloCsv(const std::vector<MonteCarloRow>& rows) {
  std::string out =
      "instance,solver,time_ms,iterations,status,potential,min_distance,final_gap,"
      "time_to_gap_1e-3_ms,time_to_gap_1e-6_ms,warm_start_ms\n";
  auto optional = [](double v, const char* format) {
    char text[64] = "";
    if (std::isfinite(v)) std::snprintf(text, sizeof text, format, v);
    return std::string(text);
  };
  char line[256];
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line, "%d,%s,%.6f,%d,%s,%.10g,%.6g,", r.instance, r.solver.c_str(), r.time_ms,
                  r.iterations, std::string(statusName(r.status)).c_str(), r.potential, r.min_distance);
    out += line + optional(r.final_gap, "%.6g") + "," + optional(r.time_to_gap_ms[0], "%.6f") + "," +
           optional(r.time_to_gap_ms[1], "%.6f") + "," + optional(r.warm_start_ms, "%.6f") + "\n";
  }
  return out;
}

std::string monteCarloSummaryJson(const MonteCarloSummary& s, const MonteCarloOptions& o) {
  using nlohmann::json;
  auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  auto solver = [&finite](const SolverSummary& x, const std::string& rule) {
    return json{{"stopping_rule", rule},
                {"statistics", "time_ms of results.csv; mean_ms over all runs, mean_converged_ms over converged runs "
                               "(the histogram's legend), the rest over all runs"},
                {"mean_ms", x.mean_ms},
                {"mean_converged_ms", finite(x.mean_converged_ms)},
                {"sd_ms", x.sd_ms},
                {"median_ms", x.median_ms},
                {"p95_ms", x.p95_ms},
                {"max_ms", x.max_ms},
                {"success_rate", x.success_rate},
                {"successes", x.successes}};
  };
  auto reached = [](const ReachedSummary& x) {
    return json{{"reached", x.reached},
                {"median_ms", std::isfinite(x.median_ms) ? json(x.median_ms) : json(nullptr)},
                {"mean_ms", std::isfinite(x.mean_ms) ? json(x.mean_ms) : json(nullptr)}};
  };
  const char* certificate = !o.certify ? "none"
                            : o.baseline_equilibrium == Equilibrium::kFeedback ? "feedback" : "open_loop";
  auto matchedList = [&](const std::vector<MatchedSummary>& list, const std::string& baseline) {
    json out = json::array();
    for (const auto& m : list)
      out.push_back({{"gap", m.gap},
                     {"baseline", baseline},
                     {"certificate", certificate},
                     {"potential_ilqr", reached(m.potential_ilqr)},
                     {"ilqgames", reached(m.ilqgames)},
                     {"ratio_median", finite(m.ratio_median)},
                     {"ratio_ci95", {finite(m.ratio_ci95[0]), finite(m.ratio_ci95[1])}},
                     {"both_reached", m.both_reached}});
    return out;
  };
  json doc{{"instances", s.instances},
           {"matched", matchedList(s.matched, baselineName(o))},
           {"potential_ilqr", solver(s.potential_ilqr, stoppingRule(o, true))},
           {"ilqgames", solver(s.ilqgames, stoppingRule(o, false))},
           {"ratio_median", finite(s.ratio_median)},
           {"ratio_mean", finite(s.ratio_mean)},
           {"ratio_over", "instances both converged under their own stopping rules"},
           {"both_solved", s.both_solved},
           {"baseline", baselineName(o)},
           {"potential_ilqr_game", s.symmetrized ? "symmetrized (the scenario is not a potential game)" : "scenario"},
           {"baseline_equilibrium", std::string(equilibriumName(o.baseline_equilibrium))},
           {"baseline_stop", o.baseline_state_tolerance > 0 ? "state_change" : "tolerance"},
           {"tolerance", o.solver.tolerance},
           {"seed", o.seed},
           {"distribution",
            {{"position_spread_m", o.position_spread},
             {"heading_spread_rad", o.heading_spread},
             {"speed_spread_mps", o.speed_spread}}},
           {"cpu_level", std::string(compiledCpuLevel())}};
  if (s.warm_baseline) {
    doc["warm_baseline"] = "the baseline started from Potential iLQR's controls of the same instance; every "
                           "ilqgames_warm time counts that solve (its time_ms, warm_start_ms in results.csv)";
    doc["ilqgames_warm"] = solver(s.ilqgames_warm, stoppingRule(o, false));
    doc["matched_warm"] = matchedList(s.matched_warm, baselineName(o) + "_warm");
  }
  return doc.dump(1) + "\n";
}

}  // namespace pilqr
