// The benchmark drivers: deterministic instances, the promised rows and
// summary, fitted exponents.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pilqr/bench/monte_carlo.hpp"
#include "pilqr/bench/scaling.hpp"
#include "pilqr/io/scenario_loader.hpp"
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
  EXPECT_EQ(csv.rfind("instance,solver,time_ms,iterations,status,potential,min_distance\n", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9);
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

}  // namespace
}  // namespace pilqr
