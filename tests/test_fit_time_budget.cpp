// SPDX-License-Identifier: BSD-3-Clause
// A fit's time budget (FitOptions::time_budget): on expiry the fit returns the
// lowest objective it has evaluated, with status time_budget, and its progress
// counters agree with its result.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/sensitivity/game_fit.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

// intersection3 with other goals, its equilibrium's positions at every second knot with 0.1 m noise: a fit of
// several iterations.
struct NoisyIntersection {
  Game scenario = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  ParameterSet params{scenario,
                      {"agents[car1].goal[0,1,3]", "agents[car2].goal[0,1,3]", "agents[car3].goal[0,1,3]",
                       "couplings[0].weight"}};
  ObservationSet obs;

  NoisyIntersection() {
    Game truth = scenario;
    params.apply(truth, (Vector(10) << 0.8, 7.0, 0.5, -7.0, 0.6, 0.8, 6.0, 5.2, 0.3, 140.0).finished());
    const EquilibriumSolution s = solveEquilibrium(truth, equilibriumKindOf(truth), SolverOptions{});
    std::vector<int> knots;
    for (int k = 0; k <= truth.horizon; k += 2) knots.push_back(k);
    obs = observe(truth, s.result.trajectory, {}, knots, true);
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.1);
    for (auto& o : obs.items)
      for (int e = 0; e < o.value.size(); ++e) o.value(e) += noise(rng);
  }
};

TEST(FitTimeBudget, ABudgetSpentBeforeTheStartReturnsTheStartsValues) {
  const NoisyIntersection c;
  FitOptions options;
  options.time_budget = 1e-9;  // over before the first solve ends
  const FitResult fit = fitGame(c.scenario, c.obs, c.params, options);
  ASSERT_EQ(fit.status, FitStatus::kTimeBudget) << fit.message;
  EXPECT_EQ(fitStatusName(fit.status), "time_budget");
  EXPECT_NE(fit.message.find("time budget"), std::string::npos) << fit.message;
  ASSERT_EQ(fit.theta.size(), c.params.size());
  EXPECT_TRUE(fit.theta.allFinite());
  EXPECT_EQ(fit.theta, fit.theta_start);
  EXPECT_TRUE(std::isnan(fit.rms));  // its equilibrium was not solved: no residual, no deviations
  ASSERT_EQ(fit.identifiable.size(), static_cast<std::size_t>(c.params.size()));
  for (int j = 0; j < c.params.size(); ++j) EXPECT_TRUE(std::isinf(fit.standard_deviation(j)));
  EXPECT_EQ(c.params.values(fit.game), fit.theta);
}

TEST(FitTimeBudget, ABudgetSpentMidwayReturnsTheBestPointSoFar) {
  const NoisyIntersection c;
  FitProgress counted;
  FitOptions unlimited;
  unlimited.progress = &counted;
  const FitResult full = fitGame(c.scenario, c.obs, c.params, unlimited);
  ASSERT_EQ(full.status, FitStatus::kConverged) << full.message;
  ASSERT_GE(full.iterations, 3);
  // The counters a progress display reads end at the result's.
  EXPECT_EQ(counted.solves.load(), full.solves);
  EXPECT_EQ(counted.continuations.load(), full.continuations);
  EXPECT_EQ(counted.start.load(), full.starts);

  FitOptions cut;
  cut.time_budget = 0.4 * full.time_ms / 1000.0;
  const FitResult fit = fitGame(c.scenario, c.obs, c.params, cut);
  ASSERT_EQ(fit.status, FitStatus::kTimeBudget) << fit.message;
  EXPECT_LT(fit.solves + fit.continuations, full.solves + full.continuations);
  // The point kept is one Levenberg-Marquardt accepted: no farther from the observations than its start, and
  // not below where the whole fit ends (it minimizes the same objective from the same start).
  ASSERT_TRUE(std::isfinite(fit.rms));
  EXPECT_LE(fit.rms, fit.rms_start);
  EXPECT_GE(fit.rms, full.rms * (1.0 - 1e-6));
  EXPECT_EQ(c.params.values(fit.game), fit.theta);
}

TEST(FitTimeBudget, RefusesANegativeBudget) {
  const NoisyIntersection c;
  FitOptions options;
  options.time_budget = -1.0;
  EXPECT_THROW(fitGame(c.scenario, c.obs, c.params, options), std::invalid_argument);
  options.time_budget = NAN;
  EXPECT_THROW(fitGame(c.scenario, c.obs, c.params, options), std::invalid_argument);
}

// Where the equilibrium has no derivative (here: solves stopped after one iteration, which Newton's method cannot
// polish into an equilibrium), the fit differences re-solves, each from the point's own controls: one solve per
// column (the branch the point is on), not a second one from zero controls that may land on another branch.
TEST(FitDifferences, OneWarmSolvePerColumnWhereTheEquilibriumHasNoDerivative) {
  const NoisyIntersection c;
  FitOptions options;
  options.solver.max_iterations = 1;
  options.inverse_kkt_start = false;  // the start: one solve of the scenario
  options.max_iterations = 0;         // then one Jacobian, no step
  const FitResult fit = fitGame(c.scenario, c.obs, c.params, options);
  ASSERT_NE(fit.status, FitStatus::kFailed) << fit.message;
  ASSERT_EQ(fit.sensitivity.status, SensitivityStatus::kNotStationary) << fit.sensitivity.message;
  EXPECT_EQ(fit.differenced_columns, c.params.size());
  EXPECT_EQ(fit.solves, 1 + fit.differenced_columns);
  // Which columns they were: every entry once.
  EXPECT_EQ(fit.differenced_per_entry, std::vector<int>(c.params.size(), 1));
}

}  // namespace
}  // namespace pilqr
