// iLQR's regularization strategy on the paper's intersection: no backward
// pass is spent on a mu already known to fail, and the mu values tried stay
// those of the Levenberg-Marquardt schedule (so the iterates are the
// schedule's own).
#include <gtest/gtest.h>

#include <cmath>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/solvers/best_response.hpp"
#include "pilqr/solvers/ilqr.hpp"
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

}  // namespace
}  // namespace pilqr
