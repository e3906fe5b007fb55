// SPDX-License-Identifier: BSD-3-Clause
// The benchmark drivers: deterministic instances, the promised rows and
// summary, fitted exponents.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "pilqr/bench/certified_time.hpp"
#include "pilqr/bench/monte_carlo.hpp"
#include "pilqr/bench/statistics.hpp"
#include "pilqr/bench/scaling.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/games/ilqgames.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

TEST(MonteCarlo, InstancesAreDeterministicAndPerturbed) {
  const Game base = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  MonteCarloOptions o;
  const Game a = perturbedInstance(base, o, 3), b = perturbedInstance(base, o, 3), c = perturbedInstance(base, o, 4);
  EXPECT_EQ(a.agents[0].x0, b.agents[0].x0);
  EXPECT_NE(a.agents[0].x0, c.agents[0].x0);
  for (int i = 0; i < base.agentCount(); ++i) {
    EXPECT_LE(std::abs(a.agents[i].x0(0) - base.agents[i].x0(0)), o.position_spread);
    EXPECT_LE(std::abs(a.agents[i].x0(3) - base.agents[i].x0(3)), o.speed_spread);
  }
}

TEST(MonteCarlo, RowsAndSummary) {
  const Game base = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  MonteCarloOptions o;
  o.instances = 4;
  o.threads = 2;
  o.baseline_equilibrium = Equilibrium::kOpenLoop;
  const auto rows = runMonteCarlo(base, o);
  ASSERT_EQ(rows.size(), 8u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(rows[2 * i].instance, i);
    EXPECT_EQ(rows[2 * i].solver, "potential_ilqr");
    EXPECT_EQ(rows[2 * i + 1].solver, "ilqgames");
    EXPECT_GT(rows[2 * i].time_ms, 0.0);
    EXPECT_EQ(rows[2 * i].status, SolverStatus::kConverged);
  }
  const MonteCarloSummary s = summarize(rows, 4);
  EXPECT_DOUBLE_EQ(s.potential_ilqr.success_rate, 1.0);
  EXPECT_LE(s.potential_ilqr.median_ms, s.potential_ilqr.p95_ms);
  EXPECT_LE(s.potential_ilqr.p95_ms, s.potential_ilqr.max_ms);
  const auto doc = nlohmann::json::parse(monteCarloSummaryJson(s, o));
  for (const char* key : {"instances", "potential_ilqr", "ilqgames", "ratio_median", "ratio_mean"})
    EXPECT_TRUE(doc.contains(key)) << key;
  for (const char* key : {"mean_ms", "sd_ms", "median_ms", "p95_ms", "max_ms", "success_rate"})
    EXPECT_TRUE(doc["ilqgames"].contains(key)) << key;
  const std::string csv = monteCarloCsv(rows);
  EXPECT_EQ(csv.rfind("instance,solver,time_ms,iterations,status,potential,min_distance,final_gap,"
                      "time_to_gap_1e-3_ms,time_to_gap_1e-6_ms,warm_start_ms\n",
                      0),
            0u);
  // Potential iLQR's answers are certified open-loop Nash equilibria, reached within the solve.
  for (int i = 0; i < 4; ++i) {
    EXPECT_LE(rows[2 * i].final_gap, 1e-6);
    EXPECT_LE(rows[2 * i].time_to_gap_ms[0], rows[2 * i].time_to_gap_ms[1]);
    EXPECT_LE(rows[2 * i].time_to_gap_ms[1], rows[2 * i].time_ms);
  }
  ASSERT_EQ(s.matched.size(), 2u);
  EXPECT_EQ(s.matched[0].potential_ilqr.reached, 4);
  EXPECT_EQ(doc["matched"][0]["gap"], 1e-3);
  EXPECT_EQ(doc["matched"][0]["baseline"], "ilqgames_open_loop");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9);
  EXPECT_FALSE(s.warm_baseline);
  EXPECT_FALSE(doc.contains("matched_warm"));
}

TEST(MonteCarlo, WarmBaselineStartsFromThePotentialSolutionAndCountsIt) {
  const Game base = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  MonteCarloOptions o;
  o.instances = 3;
  o.threads = 2;
  o.warm_baseline = true;
  const auto rows = runMonteCarlo(base, o);
  ASSERT_EQ(rows.size(), 9u);
  for (int i = 0; i < 3; ++i) {
    const MonteCarloRow &p = rows[3 * i], &g = rows[3 * i + 1], &w = rows[3 * i + 2];
    EXPECT_EQ(p.solver, kPotentialIlqr);
    EXPECT_EQ(g.solver, kBaseline);
    ASSERT_EQ(w.solver, kWarmBaseline);
    EXPECT_EQ(w.instance, i);
    EXPECT_TRUE(std::isnan(p.warm_start_ms) && std::isnan(g.warm_start_ms));
    // The warm start is Potential iLQR's whole solve, inside every warm time.
    EXPECT_EQ(w.warm_start_ms, p.time_ms);
    EXPECT_GT(w.time_ms, w.warm_start_ms);
    // Started at Potential iLQR's certified answer, the baseline stays certified from its first iterate on.
    ASSERT_TRUE(std::isfinite(w.time_to_gap_ms[1])) << i;
    EXPECT_GE(w.time_to_gap_ms[1], w.warm_start_ms);
    EXPECT_LE(w.time_to_gap_ms[1], w.time_ms);
    EXPECT_LE(w.final_gap, 1e-6);
    EXPECT_NEAR(w.potential, p.potential, 1e-6 * std::abs(p.potential));
  }
  const MonteCarloSummary s = summarize(rows, 3);
  ASSERT_TRUE(s.warm_baseline);
  ASSERT_EQ(s.matched_warm.size(), 2u);
  EXPECT_EQ(s.matched_warm[1].both_reached, 3);
  EXPECT_GE(s.matched_warm[1].ratio_median, 1.0);  // the warm start is counted
  // The cold comparison is the same as without the warm rows.
  EXPECT_EQ(s.matched[1].potential_ilqr.reached, 3);
  const auto doc = nlohmann::json::parse(monteCarloSummaryJson(s, o));
  EXPECT_EQ(doc["matched_warm"][0]["baseline"], "ilqgames_open_loop_warm");
  EXPECT_EQ(doc["ilqgames_warm"]["successes"], s.ilqgames_warm.successes);
  EXPECT_TRUE(doc["cpu_level"] == "portable" || doc["cpu_level"] == "x86-64-v3");
  const std::string csv = monteCarloCsv(rows);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 10);
}

// A recorder holding iterates whose controls encode a prescribed gap, with
// times 1, 2, 3, ... ms (less the recorder's own copying time, measured on a
// real clock: expectTimeNear allows for it).
IterateRecorder syntheticIterates(const std::vector<double>& gaps) {
  Trajectory shape;
  shape.x.assign(2, Vector::Zero(1));
  shape.u.assign(1, Vector::Zero(1));
  IterateRecorder recorder(static_cast<int>(gaps.size()), shape);
  for (size_t i = 0; i < gaps.size(); ++i) {
    shape.u[0](0) = gaps[i];
    recorder.capture(shape, static_cast<double>(i + 1));
  }
  return recorder;
}

// A recorded time is the given one less the copying time before it: within
// [expected - total overhead, expected].
void expectTimeNear(double recorded, double expected, const IterateRecorder& recorder) {
  EXPECT_LE(recorded, expected);
  EXPECT_GE(recorded, expected - recorder.overheadMs() - 1e-12);
}

TEST(CertifiedTime, FirstIterateAfterWhichTheGapStaysBelow) {
  // Not monotone: below 1e-3 at iterate 1, above again at 2, below for good from 3.
  const auto recorder = syntheticIterates({0.5, 1e-4, 2e-3, 5e-4, 1e-7, 1e-5, 1e-8, 1e-9});
  int calls = 0;
  const auto c = certifiedTimes(recorder, [&](const Trajectory& t) {
    ++calls;
    return t.u[0](0);
  });
  expectTimeNear(c.time_to_gap_ms[0], 4.0, recorder);  // iterate 3
  expectTimeNear(c.time_to_gap_ms[1], 7.0, recorder);  // iterate 6: 1e-5 at iterate 5 breaks 1e-6
  EXPECT_DOUBLE_EQ(c.final_gap, 1e-9);
  EXPECT_EQ(calls, 6);  // the walk back stops at the first iterate above 1e-3
}

TEST(CertifiedTime, NeverReachedAndRepeatedIterates) {
  const auto above = syntheticIterates({0.5, 0.1, 2e-3});
  const auto c = certifiedTimes(above, [](const Trajectory& t) { return t.u[0](0); });
  EXPECT_TRUE(std::isnan(c.time_to_gap_ms[0]));
  EXPECT_TRUE(std::isnan(c.time_to_gap_ms[1]));
  // A rejected step repeats the iterate: one certificate, the earliest time.
  const auto repeated = syntheticIterates({0.5, 1e-7, 1e-7, 1e-7});
  int calls = 0;
  const auto r = certifiedTimes(repeated, [&](const Trajectory& t) {
    ++calls;
    return t.u[0](0);
  });
  expectTimeNear(r.time_to_gap_ms[1], 2.0, repeated);
  EXPECT_EQ(calls, 2);
  // A NaN gap is no certificate.
  const auto nan = syntheticIterates({1e-9, std::nan("")});
  EXPECT_TRUE(std::isnan(certifiedTimes(nan, [](const Trajectory& t) { return t.u[0](0); }).time_to_gap_ms[0]));
}

TEST(Statistics, OneDefinitionEach) {
  EXPECT_DOUBLE_EQ(stats::median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_DOUBLE_EQ(stats::median({4.0, 1.0, 2.0, 3.0}), 2.5);
  EXPECT_DOUBLE_EQ(stats::percentile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.95), 10.0);
  EXPECT_DOUBLE_EQ(stats::percentile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.5), 5.0);
  const std::vector<double> v{1.0, 1.2, 0.9, 5.0, 1.1, 1.05, 0.95, 1.3, 0.8, 1.15};
  const auto ci = stats::bootstrapMedianCi95(v);
  EXPECT_LT(ci[0], stats::median(v));
  EXPECT_GT(ci[1], stats::median(v));
  EXPECT_GE(ci[0], 0.8);
  EXPECT_LE(ci[1], 1.3);  // the median resists the outlier
  EXPECT_EQ(ci, stats::bootstrapMedianCi95(v));  // deterministic
  EXPECT_NEAR(stats::logLogSlope({2, 4, 8}, {0.04, 0.16, 0.64}), 2.0, 1e-12);
}

TEST(MonteCarlo, NonPotentialGameRunsAgainstSymmetrizedPotentialIlqr) {
  const Game base = loadScenarioFile(test::dataPath("asymmetric_merge3.yaml"));
  ASSERT_FALSE(checkPotential(base).is_potential);
  EXPECT_TRUE(solvesSymmetrized(base));
  MonteCarloOptions o;
  o.instances = 2;
  o.threads = 1;
  const auto rows = runMonteCarlo(base, o);
  ASSERT_EQ(rows.size(), 4u);
  // The symmetrized solution is judged on the real game: a positive gap.
  EXPECT_GT(rows[0].final_gap, 0.0);
  EXPECT_TRUE(std::isfinite(rows[0].potential));
}

TEST(Scaling, GamesAndExponent) {
  const Game g = scalingGame(6, 20, ScalingVariant::kCircle);
  EXPECT_EQ(g.agentCount(), 6);
  EXPECT_EQ(g.couplings.size(), 15u);
  EXPECT_TRUE(checkPotential(g).is_potential);
  // Goals antipodal: every path crosses the centre.
  for (const auto& a : g.agents) EXPECT_NEAR((a.x0.head(2) + a.tracking.goal.head(2)).norm(), 0.0, 1e-9);
  // The fit recovers a known power law.
  std::vector<ScalingRow> rows;
  for (int n : {2, 4, 8, 16}) rows.push_back({n, "s", "v", 0.01 * std::pow(n, 2.5), 0.0, 1, SolverStatus::kConverged});
  EXPECT_NEAR(fittedExponent(rows, "s", "v"), 2.5, 1e-9);
}

TEST(BaselineOptions, NoPolishAndTheOriginalStoppingRule) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  SolverOptions polished, plain;
  plain.best_response_polishes = 0;
  IlqGamesSolver with(game, Equilibrium::kOpenLoop, polished), without(game, Equilibrium::kOpenLoop, plain);
  // From zero controls the LQ games' steps stall on this crossing: the
  // default moves on by best responses (another iterate), the benchmark's
  // baseline cannot.
  const SolveResult& a = with.solve();
  const SolveResult& b = without.solve();
  EXPECT_TRUE(a.iterations != b.iterations || a.cost != b.cost) << a.iterations << " " << a.cost;
  // Original rule: a state-change bound no step can exceed stands in for the gain test, but
  // converged still needs the stationarity test (docs/algorithm.md): not the first accepted step.
  SolverOptions loose;
  loose.state_change_tolerance = 1e9;
  IlqGamesSolver feedback(game, Equilibrium::kFeedback, loose);
  const SolveResult& r = feedback.solve();
  EXPECT_EQ(r.status, SolverStatus::kConverged);
  EXPECT_GT(r.iterations, 1);
  EXPECT_LE(r.stationarity, loose.stationarity_tolerance);
  // A tight bound stops no sooner.
  loose.state_change_tolerance = 1e-9;
  IlqGamesSolver tight(game, Equilibrium::kFeedback, loose);
  EXPECT_GE(tight.solve().iterations, r.iterations);
}

TEST(Scaling, RepeatReportsMediansWithoutTheFinalGainsSolve) {
  ScalingOptions o;
  o.agents = {2, 3};
  o.horizon = 10;
  o.repeat = 3;
  const auto rows = runScaling(o);
  ASSERT_EQ(rows.size(), 8u);  // one row per variant, N and solver, not per repeat
  for (const auto& r : rows) {
    EXPECT_GT(r.per_iteration_ms, 0.0);
    // Iterations' time alone: below the whole solve, which adds the final gains.
    EXPECT_LE(r.per_iteration_ms * r.iterations, r.per_solve_ms) << r.solver << " N=" << r.agents;
  }
}

}  // namespace
}  // namespace pilqr
