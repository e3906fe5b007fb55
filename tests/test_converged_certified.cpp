// SPDX-License-Identifier: BSD-3-Clause
// "converged" against the certificate, on random games where an audit of
// status against `pilqr verify` found the two disagreeing
// (tests/data/convergence/, drawn by the audit's generator): a status of
// converged must be certified, and a certified equilibrium the solver reaches
// must be reported converged.
#include <gtest/gtest.h>

#include <string>

#include "pilqr/games/ilqgames.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/solve/solve_game.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

Game load(const std::string& name) { return loadScenarioFile(test::dataPath("convergence/" + name)); }

// The verdict of `pilqr verify` (default certificate options and tolerance).
NashVerdict verdictOf(const Game& game, const Trajectory& trajectory) {
  return nashVerdict(game, certifyNash(game, trajectory, defaultCertificateOptions()));
}

// An asymmetric game through auto (open-loop iLQGames warm-started from the
// potential minimizer): its iterates reach a certified equilibrium with own
// gradients about 1e-2, which the stop test's curvature lower bound
// 2 dt lambda_min(R_i) turned into predicted gains above the tolerance for
// all 100 iterations (max_iterations, exit 1, certified gap 4e-9).
TEST(ConvergedCertified, AsymmetricIlqGamesReportsItsCertifiedEquilibrium) {
  const Game game = load("n1_ilqgames_maxit_certified.yaml");
  const GameSolution solution = solveGame(game, SolveRequest{});
  ASSERT_EQ(solution.solver, "ilqgames");
  const NashVerdict verdict = verdictOf(game, solution.result.trajectory);
  EXPECT_TRUE(verdict.holds) << verdict.text;
  EXPECT_EQ(solution.result.status, SolverStatus::kConverged) << "after " << solution.result.iterations;
  EXPECT_LE(solution.result.stationarity, SolverOptions{}.stationarity_tolerance);
}

// state_change_tolerance (the original iLQGames stop) may end the iteration
// only where the first-order conditions hold too: it once replaced them, and
// five unicycles from zero controls "converged" with stationarity 0.34 and
// gaps up to 0.5.
TEST(ConvergedCertified, StateChangeStopKeepsTheStationarityTest) {
  const Game game = load("p6_ilqgames_state_change.yaml");
  SolverOptions options;
  options.state_change_tolerance = 0.1;
  IlqGamesSolver solver(game, Equilibrium::kOpenLoop, options);
  const SolveResult& result = solver.solve();
  if (result.status == SolverStatus::kConverged) {
    EXPECT_LE(result.stationarity, options.stationarity_tolerance);
    const NashVerdict verdict = verdictOf(game, result.trajectory);
    EXPECT_TRUE(verdict.holds) << verdict.text;
  } else {
    EXPECT_GT(result.stationarity, options.stationarity_tolerance) << statusName(result.status);
  }
}

// Decentralized, a decision maker is a cluster of up to max_cluster_size
// agents: its change must be small relative to its smallest member's cost,
// not to the cluster's summed cost (which let each agent keep up to about
// cluster-size times the tolerance: gap 1.1e-6 on twelve unicycles).
TEST(ConvergedCertified, DecentralizedClusterToleranceIsPerAgent) {
  const Game game = load("p3_decentralized_circle12.yaml");
  SolveRequest request;
  request.mode = SolveMode::kDecentralized;
  const GameSolution solution = solveGame(game, request);
  ASSERT_EQ(solution.result.status, SolverStatus::kConverged);
  const NashVerdict verdict = verdictOf(game, solution.result.trajectory);
  EXPECT_TRUE(verdict.holds) << verdict.text;
}

}  // namespace
}  // namespace pilqr
