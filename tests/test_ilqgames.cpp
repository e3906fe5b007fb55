// iLQGames: agrees with Potential iLQR where theory says it must, and finds
// open-loop Nash equilibria of asymmetric games.
#include <gtest/gtest.h>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/objective.hpp"
#include "pilqr/solvers/best_response.hpp"
#include "pilqr/solvers/ilqgames.hpp"
#include "pilqr/solvers/ilqr.hpp"
#include "pilqr/solvers/solve_game.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

SolverOptions tight() {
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
  PotentialIlqr reference(game, tight());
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
  PotentialIlqr potential(game, tight());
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
// started from the symmetrized game's potential minimizer, reaches a point
// the best-response certificate accepts, which the potential minimizer is not.
TEST_P(AsymmetricGame, OpenLoopIlqGamesCertifies) {
  const auto& [file, ratio] = GetParam();
  const Game game = asymmetric(loadScenarioFile(test::dataPath(file)), ratio);
  ASSERT_FALSE(checkPotential(game).is_potential);
  SolveRequest request;  // auto: iLQGames, open loop, warm start from the potential
  const GameSolution solution = solveGame(game, request);
  EXPECT_EQ(solution.solver, "ilqgames");
  EXPECT_EQ(solution.warm_start, WarmStart::kPotential);
  const NashCertificate certificate = certifyNash(game, solution.result.trajectory, tight());
  EXPECT_LE(certificate.max_gap, 1e-5) << statusName(solution.result.status) << " after "
                                        << solution.result.iterations << " iterations";
  const GameSolution start = solveGame(game, {SolverChoice::kPotentialIlqr, Equilibrium::kOpenLoop, true, {}, {}});
  EXPECT_GT(certifyNash(game, start.result.trajectory, tight()).max_gap, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Variants, AsymmetricGame,
                         ::testing::Combine(::testing::Values("head_on2.yaml", "t_junction3.yaml"),
                                            ::testing::Values(0.5, 0.2)));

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
