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
#include "pilqr/ilqr/ilqr.hpp"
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

// Asymmetric games through auto (open-loop iLQGames warm-started from the
// potential minimizer): the iterates of asym37 reached a certified
// equilibrium (gap 3e-7) with own gradients about 1e-2, which the stop test's
// curvature lower bound 2 dt lambda_min(R_i) turned into predicted gains above
// the tolerance for all 100 iterations (max_iterations, exit 1). n1 did the
// same (gap 4e-9); from today's warm start it ends elsewhere, and whatever
// the status, it must agree with the certificate.
TEST(ConvergedCertified, AsymmetricIlqGamesReportsItsCertifiedEquilibrium) {
  const Game game = load("asym37_ilqgames_maxit_certified.yaml");
  const GameSolution solution = solveGame(game, SolveRequest{});
  ASSERT_EQ(solution.solver, "ilqgames");
  const NashVerdict verdict = verdictOf(game, solution.result.trajectory);
  EXPECT_TRUE(verdict.holds) << verdict.text;
  EXPECT_EQ(solution.result.status, SolverStatus::kConverged) << "after " << solution.result.iterations;
  EXPECT_LE(solution.result.stationarity, SolverOptions{}.stationarity_tolerance);
}

TEST(ConvergedCertified, AsymmetricIlqGamesStatusAgreesWithTheCertificate) {
  const Game game = load("n1_ilqgames_maxit_certified.yaml");
  const GameSolution solution = solveGame(game, SolveRequest{});
  const NashVerdict verdict = verdictOf(game, solution.result.trajectory);
  EXPECT_EQ(solution.result.status == SolverStatus::kConverged, verdict.holds)
      << statusName(solution.result.status) << " after " << solution.result.iterations << ": " << verdict.text;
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

// Potential iLQR on three unicycles in exact three-way symmetry under RK4:
// its second-order model takes RK4's dynamics curvature with the Euler part,
// too curved along the symmetric mode, so the iteration converges linearly
// and each prediction understates the gain left (it stopped at gap 1.2e-6
// against the tolerance 1e-6). The Euler version converges quadratically.
TEST(ConvergedCertified, PotentialIlqrLinearConvergenceUnderRk4) {
  const Game game = load("p1_potential_rk4_3unicycles.yaml");
  PotentialIlqr solver(game);
  const SolveResult& result = solver.solve();
  ASSERT_EQ(result.status, SolverStatus::kConverged) << "after " << result.iterations;
  const NashVerdict verdict = verdictOf(game, result.trajectory);
  EXPECT_TRUE(verdict.holds) << verdict.text;
  const Game euler = load("p1_euler_control.yaml");
  PotentialIlqr euler_solver(euler);
  ASSERT_EQ(euler_solver.solve().status, SolverStatus::kConverged);
  EXPECT_TRUE(verdictOf(euler, euler_solver.result().trajectory).holds);
}

}  // namespace
}  // namespace pilqr
