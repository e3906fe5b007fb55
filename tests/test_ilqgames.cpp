// SPDX-License-Identifier: BSD-3-Clause
// iLQGames: agrees with Potential iLQR where theory says it must, and finds
// open-loop Nash equilibria of asymmetric games.
#include <gtest/gtest.h>

#include <limits>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/games/ilqgames.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/solve/solve_game.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

SolverOptions ilqgamesTolerances() {
  SolverOptions o;
  o.tolerance = 1e-12;
  return o;
}

Game asymmetric(Game game, double ratio) {
  for (auto& c : game.couplings) c.weight_second = ratio * c.weight_first;
  return game;
}

// Without couplings the agents' problems separate: both equilibria are each
// agent's own optimal control, which Potential iLQR computes too.
TEST(IlqGames, UncoupledGameEqualsEachAgentsOptimum) {
  Game game = loadScenarioFile(test::dataPath("t_junction3.yaml"));
  game.couplings.clear();
  PotentialIlqr reference(game, ilqgamesTolerances());
  const Trajectory expected = reference.solve().trajectory;
  for (Equilibrium e : {Equilibrium::kOpenLoop, Equilibrium::kFeedback}) {
    // Without the dynamics-curvature term iLQGames converges linearly: a
    // moderate tolerance, and more iterations than iLQR needs.
    SolverOptions options;
    options.tolerance = 1e-9;
    options.max_iterations = 500;
    IlqGamesSolver solver(game, e, options);
    const SolveResult& result = solver.solve();
    EXPECT_EQ(result.status, SolverStatus::kConverged) << equilibriumName(e);
    for (int k = 0; k < game.horizon; ++k)
      EXPECT_LT((result.trajectory.u[k] - expected.u[k]).cwiseAbs().maxCoeff(), 1e-3) << equilibriumName(e) << " " << k;
  }
}

// A potential minimizer is an open-loop Nash equilibrium: open-loop iLQGames
// started there stays there.
TEST(IlqGames, OpenLoopFixedPointAtThePotentialMinimizer) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  PotentialIlqr potential(game, ilqgamesTolerances());
  const Trajectory minimizer = potential.solve().trajectory;
  IlqGamesSolver solver(game, Equilibrium::kOpenLoop);
  const SolveResult& result = solver.solve(minimizer.u);
  EXPECT_EQ(result.status, SolverStatus::kConverged);
  EXPECT_LE(result.iterations, 2);
  double change = 0.0;
  for (int k = 0; k < game.horizon; ++k) change = std::max(change, (result.trajectory.u[k] - minimizer.u[k]).cwiseAbs().maxCoeff());
  EXPECT_LT(change, 1e-3);
}

class AsymmetricGame : public ::testing::TestWithParam<std::tuple<std::string, double>> {};

// The paper's future work: asymmetric couplings. Open-loop iLQGames, warm
// started from the symmetrized game's potential minimizer, converges; the
// potential minimizer itself is no equilibrium of the asymmetric game.
TEST_P(AsymmetricGame, OpenLoopIlqGamesCertifies) {
  const auto& [file, ratio] = GetParam();
  const Game game = asymmetric(loadScenarioFile(test::dataPath(file)), ratio);
  ASSERT_FALSE(checkPotential(game).is_potential);
  SolveRequest request;  // auto: iLQGames, open loop, warm start from the potential
  const GameSolution solution = solveGame(game, request);
  EXPECT_EQ(solution.solver, "ilqgames");
  EXPECT_EQ(solution.warm_start, WarmStart::kPotential);
  EXPECT_EQ(solution.result.status, SolverStatus::kConverged) << "after " << solution.result.iterations;
  // That the output is an open-loop equilibrium is checked independently of
  // pilqr's best-response routine (which open-loop iLQGames uses inside) by
  // tests/python/test_results_independent.py on these games (asymmetric_*).
  const GameSolution start = solveGame(game, {SolverChoice::kPotentialIlqr, Equilibrium::kOpenLoop, true, {}, {}});
  EXPECT_GT(certifyNash(game, start.result.trajectory, ilqgamesTolerances()).max_gap, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Variants, AsymmetricGame,
                         ::testing::Combine(::testing::Values("head_on2.yaml", "t_junction3.yaml"),
                                            ::testing::Values(0.5, 0.2)));

// Agent i's cost when every agent plays its affine feedback policy
// u_j = ū_j + K_j (x − x̄) from x0, except that agent i adds `deviation` to
// its control at step `step` (and follows its policy again afterwards).
double costWithOneStepDeviation(const Game& game, const SolveResult& r, int agent, int step,
                                const Vector& deviation) {
  const ObjectiveEvaluator J(game, Objective::agentCost(game, agent));
  JointDynamics dynamics(game);
  const int pi = game.controlOffset(agent);
  std::vector<Vector> x(game.horizon + 1), u(game.horizon);
  x[0] = game.jointInitialState();
  for (int k = 0; k < game.horizon; ++k) {
    u[k] = r.trajectory.u[k] + r.gains[k] * (x[k] - r.trajectory.x[k]);
    if (k == step) u[k].segment(pi, deviation.size()) += deviation;
    x[k + 1].resize(x[0].size());
    dynamics.step(x[k], u[k], x[k + 1]);
  }
  return J.total(x, u);
}

// Largest relative gain any agent gets from a one-step deviation of size h
// (each control entry, both signs) at a spread of steps; <= 0 up to
// O(h^2 curvature) at a feedback Nash equilibrium.
double bestOneStepDeviationGain(const Game& game, const SolveResult& r, double h) {
  double best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < game.agentCount(); ++i) {
    const int mi = game.agents[i].dynamics->controlDim();
    const double base = costWithOneStepDeviation(game, r, i, 0, Vector::Zero(mi));
    for (int k = 0; k < game.horizon; k += 5)
      for (int c = 0; c < mi; ++c)
        for (double sign : {1.0, -1.0}) {
          Vector d = Vector::Zero(mi);
          d(c) = sign * h;
          best = std::max(best, (base - costWithOneStepDeviation(game, r, i, k, d)) / std::max(1.0, std::abs(base)));
        }
  }
  return best;
}

TEST(IlqGames, FeedbackEquilibriumOfHeadOnSwap) {
  const Game game = loadScenarioFile(test::dataPath("head_on2.yaml"));
  IlqGamesSolver solver(game, Equilibrium::kFeedback);
  const SolveResult& result = solver.solve();
  ASSERT_EQ(result.status, SolverStatus::kConverged);
  for (const auto& x : result.trajectory.x) ASSERT_TRUE(x.allFinite());
  // Collision avoided, and the states are the rollout of the controls.
  EXPECT_GT(minPairDistance(game, result.trajectory.x), 1.5);
  const auto states = rollout(game, result.trajectory.u);
  for (int k = 0; k <= game.horizon; ++k) EXPECT_LT((states[k] - result.trajectory.x[k]).norm(), 1e-12);
  // The sum of the agents' costs that SolveResult::cost reports.
  const auto costs = agentCosts(game, result.trajectory);
  EXPECT_NEAR(result.cost, costs[0] + costs[1], 1e-9 * result.cost);
  // The feedback Nash condition: with the others' affine policies folded in,
  // no agent gains by deviating from its own policy at one step.
  // (measured: every deviation costs, best -8e-8; the off policy below gains 8e-5)
  EXPECT_LE(bestOneStepDeviationGain(game, result, 1e-2), 1e-7);
  // The same check sees a profitable deviation when one policy is off.
  SolveResult off = result;
  for (int k = 0; k < game.horizon; ++k) off.trajectory.u[k](0) += 0.05;
  off.trajectory.x = rollout(game, off.trajectory.u);
  EXPECT_GT(bestOneStepDeviationGain(game, off, 1e-2), 1e-5);
}

TEST(SolveGame, PotentialIlqrRefusesAsymmetricGamesNamingThePair) {
  const Game game = asymmetric(loadScenarioFile(test::dataPath("head_on2.yaml")), 0.5);
  SolveRequest request;
  request.solver = SolverChoice::kPotentialIlqr;
  try {
    solveGame(game, request);
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("(east, west)"), std::string::npos) << what;
    EXPECT_NE(what.find("--solver ilqgames"), std::string::npos) << what;
    EXPECT_NE(what.find("--symmetrize"), std::string::npos) << what;
  }
  request.symmetrize = true;
  const GameSolution s = solveGame(game, request);
  EXPECT_TRUE(s.symmetrized);
  EXPECT_TRUE(checkPotential(s.game).is_potential);
  EXPECT_DOUBLE_EQ(s.game.couplings[0].weight_first, 0.75 * game.couplings[0].weight_first);
}

TEST(SolveGame, AutoPicksPotentialIlqrForPotentialGames) {
  const Game game = loadScenarioFile(test::dataPath("head_on2.yaml"));
  const GameSolution s = solveGame(game, {});
  EXPECT_EQ(s.solver, "potential_ilqr");
  EXPECT_FALSE(s.equilibrium.has_value());
}

}  // namespace
}  // namespace pilqr
