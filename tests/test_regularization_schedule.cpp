// SPDX-License-Identifier: BSD-3-Clause
// iLQR's regularization strategy on the paper's intersection: no backward
// pass is spent on a mu already known to fail, and the mu values tried stay
// those of the Levenberg-Marquardt schedule (so the iterates are the
// schedule's own).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

TEST(RegularizationSchedule, IntersectionSpendsAtMostTwoBackwardPassesPerIteration) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  PotentialIlqr solver(game);
  const SolveResult& result = solver.solve();
  ASSERT_EQ(result.status, SolverStatus::kConverged);
  // One second-order attempt and at most one Gauss-Newton pass per
  // iteration, plus the saddle test and the final gains. Doubling mu from 0
  // through every value of the schedule took 41 passes in 16 iterations.
  EXPECT_LE(result.backward_passes, 2 * result.iterations + 2)
      << result.backward_passes << " backward passes in " << result.iterations << " iterations";
  // Every mu used is 0 or regularization_min times a power of the factor.
  const SolverOptions& options = solver.options();
  for (const auto& record : result.log) {
    if (record.regularization == 0.0) continue;
    const double power = std::log(record.regularization / options.regularization_min) /
                         std::log(options.regularization_factor);
    EXPECT_NEAR(power, std::round(power), 1e-9) << "iteration " << record.iteration;
  }
  // Near convergence mu is small enough for the stopping test.
  EXPECT_LE(result.log.back().regularization, options.converged_regularization_max);
}

TEST(RegularizationSchedule, CircleConvergesWithoutStallingAtLargeMu) {
  // Eight unicycles swapping to antipodal points: the second-order model
  // stays indefinite at mu = 1 for most of the solve. When the Gauss-Newton
  // passes kept running at that mu, mu never fell below
  // converged_regularization_max and the solve took 98 iterations; once its
  // steps stall, the Gauss-Newton model runs at its own shrinking mu, and the
  // solve converges in 39.
  const Game game = loadScenarioFile(std::string(PILQR_TEST_DATA_DIR) + "/circle8.yaml");
  PotentialIlqr solver(game);
  const SolveResult& result = solver.solve();
  ASSERT_EQ(result.status, SolverStatus::kConverged);
  EXPECT_LE(result.iterations, 60);
  EXPECT_LE(result.stationarity, solver.options().stationarity_tolerance);
  const NashCertificate certificate = certifyNash(game, result.trajectory);
  EXPECT_LE(certificate.max_gap, 1e-6);
}

TEST(RegularizationSchedule, SixteenOnACircleLeaveDampedGaussNewtonForConvexCosts) {
  // Sixteen unicycles: the second-order model stays indefinite at mu = 1.34
  // throughout, and the damped Gauss-Newton steps, which drop the dynamics'
  // curvature, backtracked to alpha 1/4 .. 1/2 for 50 iterations and
  // stopped 3e-3 short of an equilibrium. After three backtracked steps in
  // a row the solve keeps the dynamics' curvature and convexifies only the
  // costs' Hessians, and reaches the stall in 16 iterations. That point is a
  // saddle of P (slight negative curvature) where each agent's best response
  // still gains 1e-5: with no escapes allowed the solve ends there, saddle
  // (with them, it leaves by a best response: test_converged_certified.cpp).
  const Game game = loadScenarioFile(std::string(PILQR_TEST_DATA_DIR) + "/circle16.yaml");
  SolverOptions stay;
  stay.max_saddle_escapes = 0;
  PotentialIlqr solver(game, stay);
  const SolveResult& result = solver.solve();
  ASSERT_EQ(result.status, SolverStatus::kSaddle);
  EXPECT_LE(result.iterations, 25);
  EXPECT_LE(result.log.back().regularization, solver.options().converged_regularization_max);
  // The stall test's rollouts stop where the quadratic model says no step
  // along the joint negative curvature can pass the acceptance test (the
  // halvings down to 1e-4 took 28 rollouts); the agent-by-agent test then
  // runs its best responses in a solver of its own.
  EXPECT_LT(result.forward_passes, 2 * result.iterations + 6 * game.agentCount());
  // Best responses run to a tight tolerance (as pilqr verify does): at the
  // default one they stop before they resolve a gap of this size. Two
  // agents a quarter-turn apart stand for all sixteen (the game is symmetric
  // up to rounding, and the gap is the same for every agent).
  SolverOptions tight;
  tight.tolerance = 1e-12;
  tight.max_iterations = 500;
  for (int agent : {0, 4}) {
    const AgentCertificate certificate = certifyAgent(game, result.trajectory, agent, tight);
    EXPECT_TRUE(certificate.best_response_ok) << "agent " << agent;
    EXPECT_LE(certificate.gap, 1e-4) << "agent " << agent;
    EXPECT_GT(certificate.gap, 1e-6) << "agent " << agent;
  }

  SolverOptions damped_only = stay;
  damped_only.convex_costs_after = 0;
  PotentialIlqr without(game, damped_only);
  const SolveResult& slow = without.solve();
  EXPECT_GT(slow.iterations, 2 * result.iterations);
}

// Games where the damped Gauss-Newton steps backtrack early but the exact
// model is positive definite again near the solution: there the endgame
// must run on it (a solve that kept the convex-costs model to the end
// converged linearly and stopped at stationarity 7e-4 on t_junction3, a
// Nash gap of 5e-7 on intersection3_limits).
TEST(RegularizationSchedule, TheEndgameRunsOnTheExactModel) {
  SolverOptions tight;
  tight.tolerance = 1e-12;
  tight.max_iterations = 500;
  for (const std::string path : {test::dataPath("t_junction3.yaml"),
                                 test::scenarioPath("intersection3_limits.yaml")}) {
    const Game game = loadScenarioFile(path);
    PotentialIlqr solver(game);
    const SolveResult& result = solver.solve();
    ASSERT_EQ(result.status, SolverStatus::kConverged) << path;
    EXPECT_LE(result.stationarity, 1e-6) << path;
    const NashCertificate certificate = certifyNash(game, result.trajectory, tight);
    EXPECT_LE(certificate.max_gap, 1e-9) << path;
  }
}

}  // namespace
}  // namespace pilqr
