// SPDX-License-Identifier: BSD-3-Clause
// "converged" against the certificate, on random games where an audit of
// status against `pilqr verify` found the two disagreeing
// (tests/data/convergence/, drawn by the audit's generator): a status of
// converged must be certified, and a certified equilibrium the solver reaches
// must be reported converged.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include <Eigen/Eigenvalues>

#include "pilqr/games/ilqgames.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/io/result_reader.hpp"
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

// The smallest eigenvalue of the Hessian of agent i's own cost in its own
// controls (the others fixed) at `reported`'s controls: central differences
// of the adjoint gradient over the exact RK4 Jacobians. It shares nothing
// with the solvers' backward passes (whose second-order models take RK4's
// curvature with its Euler part) and says whether the point is a strict
// local minimum of J_i (positive) or a saddle of it (negative).
double smallestOwnHessianEigenvalue(const Game& game, const Trajectory& reported, int agent) {
  const int K = game.horizon, m = game.agents[agent].dynamics->controlDim();
  int offset = 0;
  for (int j = 0; j < agent; ++j) offset += game.agents[j].dynamics->controlDim();
  Trajectory t;
  t.u = reported.u;
  const double h = 1e-5;
  Matrix H(K * m, K * m);
  for (int c = 0; c < K * m; ++c) {
    double& entry = t.u[c / m][offset + c % m];
    const double saved = entry;
    entry = saved + h;
    t.x = rollout(game, t.u);
    const Vector plus = ownCostGradient(game, t, agent);
    entry = saved - h;
    t.x = rollout(game, t.u);
    const Vector minus = ownCostGradient(game, t, agent);
    entry = saved;
    H.col(c) = (plus - minus) / (2.0 * h);
  }
  const Matrix symmetric = 0.5 * (H + H.transpose());
  return Eigen::SelfAdjointEigenSolver<Matrix>(symmetric, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

double smallestOwnHessianEigenvalue(const Game& game, const Trajectory& t) {
  double lowest = kInf;
  for (int i = 0; i < game.agentCount(); ++i) lowest = std::min(lowest, smallestOwnHessianEigenvalue(game, t, i));
  return lowest;
}

// Open-loop iLQGames from zero controls, without best-response polishes (the
// setting of `pilqr bench`), stopped at a first-order point of a random
// crossing (stationarity 2.8e-5) and called it converged: car3's own cost
// has negative curvature there, and its best response gains 33 %. Started
// at that point (stored), the iteration's step (of a positive semidefinite
// pair model) does not leave it: it must end saddle.
TEST(ConvergedCertified, OpenLoopIlqGamesEndsSaddleAtAPlayersSaddle) {
  const Game game = load("mc9_ilqgames_cold_saddle.yaml");
  const Trajectory saddle = readResultFile(test::dataPath("convergence/mc9_ilqgames_cold_saddle.result.json"), game);
  ASSERT_LT(smallestOwnHessianEigenvalue(game, saddle), 0.0);
  const NashVerdict at_saddle = verdictOf(game, saddle);
  ASSERT_FALSE(at_saddle.holds);
  ASSERT_GT(at_saddle.max_gap, 0.1);

  SolverOptions options;
  options.best_response_polishes = 0;
  IlqGamesSolver solver(game, Equilibrium::kOpenLoop, options);
  const SolveResult& result = solver.solve(saddle.u);
  EXPECT_EQ(result.status, SolverStatus::kSaddle) << "after " << result.iterations;
  EXPECT_LE(result.stationarity, options.stationarity_tolerance);
  EXPECT_FALSE(verdictOf(game, result.trajectory).holds);
}

// With polishes (the default), a player's best response from that point
// leaves its saddle (iLQR's escape along the negative curvature) and the
// iteration resumes: whatever it ends with, its status agrees with the
// certificate, and a saddle status comes with negative curvature.
TEST(ConvergedCertified, OpenLoopIlqGamesPolishesLeaveAPlayersSaddle) {
  const Game game = load("mc9_ilqgames_cold_saddle.yaml");
  const Trajectory saddle = readResultFile(test::dataPath("convergence/mc9_ilqgames_cold_saddle.result.json"), game);
  IlqGamesSolver solver(game, Equilibrium::kOpenLoop);
  const SolveResult& result = solver.solve(saddle.u);
  const NashVerdict verdict = verdictOf(game, result.trajectory);
  EXPECT_EQ(result.status == SolverStatus::kConverged, verdict.holds)
      << statusName(result.status) << " after " << result.iterations << ": " << verdict.text;
  if (result.status == SolverStatus::kSaddle) EXPECT_LT(smallestOwnHessianEigenvalue(game, result.trajectory), 0.0);
  EXPECT_GT(result.iterations, 1);  // it did not stop where it started
}

// The same games from zero controls, as the benchmark runs them (where the
// iteration ends differs across CPUs' rounding): converged only where the
// certificate holds, and a saddle only where some player's own Hessian has
// negative curvature.
TEST(ConvergedCertified, OpenLoopIlqGamesFromZeroStatusAgreesWithTheCertificate) {
  for (const char* name : {"mc9_ilqgames_cold_saddle.yaml", "mc25_ilqgames_cold_saddle.yaml"}) {
    const Game game = load(name);
    for (int polishes : {0, SolverOptions{}.best_response_polishes}) {
      SolverOptions options;
      options.best_response_polishes = polishes;
      IlqGamesSolver solver(game, Equilibrium::kOpenLoop, options);
      const SolveResult& result = solver.solve();
      const NashVerdict verdict = verdictOf(game, result.trajectory);
      EXPECT_EQ(result.status == SolverStatus::kConverged, verdict.holds)
          << name << ", polishes " << polishes << ": " << statusName(result.status) << ", " << verdict.text;
      if (result.status == SolverStatus::kSaddle)
        EXPECT_LT(smallestOwnHessianEigenvalue(game, result.trajectory), 0.0) << name << ", polishes " << polishes;
    }
  }
}

// Sixteen unicycles swapping on a circle: Potential iLQR stalled at a saddle
// of P where every agent's own model is indefinite and no step along its own
// negative curvature gained, and called it converged, while the
// certificate's best responses gained 1e-5 (relative) each. Asked with that
// best response, the solve leaves the saddle; converged then means what
// `pilqr verify` says. (It needs about 100 iterations from there.)
TEST(ConvergedCertified, PotentialIlqrAtASaddleOfPAgreesWithTheCertificate) {
  const Game game = loadScenarioFile(test::dataPath("circle16.yaml"));
  PotentialIlqr solver(game);
  const SolveResult& result = solver.solve();
  const NashVerdict verdict = verdictOf(game, result.trajectory);
  EXPECT_TRUE(result.status != SolverStatus::kConverged || verdict.holds) << verdict.text;
  SolverOptions longer;
  longer.max_iterations = 200;
  PotentialIlqr patient(game, longer);
  const SolveResult& finished = patient.solve();
  ASSERT_EQ(finished.status, SolverStatus::kConverged) << "after " << finished.iterations;
  EXPECT_TRUE(verdictOf(game, finished.trajectory).holds);
}

// Four agents, one a bicycle steering near tan's pole (7.8 rad; condition
// number about 6e7): the second-order model, which takes RK4's dynamics
// curvature with its Euler part, is indefinite at the bicycle's own block
// where the exact Hessian is not. Potential iLQR stalled there for 90
// iterations (stationarity 1.6e-8) at mu 0.67-1.34 and ended max_iterations,
// and the bicycle's best response failed its line search at its optimum
// (gap inf). The exact Hessians say: a strict local Nash point.
TEST(ConvergedCertified, StrictLocalNashPointWithAnIndefiniteModelIsConverged) {
  const Game game = load("s4_bicycle_steering_near_pole.yaml");
  PotentialIlqr solver(game);
  const SolveResult& result = solver.solve();
  const NashVerdict verdict = verdictOf(game, result.trajectory);
  EXPECT_TRUE(verdict.holds) << verdict.text;
  EXPECT_EQ(result.status, SolverStatus::kConverged) << "after " << result.iterations;
  EXPECT_GT(smallestOwnHessianEigenvalue(game, result.trajectory), 0.0);

  // A best response started at its own optimum stops there, converged.
  std::vector<bool> bicycle(game.agentCount(), false);
  bicycle[0] = true;
  IlqrSolver response(game, Objective::agentCost(game, 0), defaultCertificateOptions());
  response.setControlledAgents(bicycle);
  const SolveResult& first = response.solve(result.trajectory.u);
  ASSERT_EQ(first.status, SolverStatus::kConverged);
  const Trajectory optimum = first.trajectory;
  const double cost = first.cost;
  const SolveResult& again = response.solve(optimum.u);
  EXPECT_EQ(again.status, SolverStatus::kConverged);
  EXPECT_LE(cost - again.cost, 1e-12 * std::abs(cost));
}

}  // namespace
}  // namespace pilqr
