// The Nash certificate: best responses and own-cost gradients.
#include <gtest/gtest.h>

#include <random>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/objective.hpp"
#include "pilqr/solvers/best_response.hpp"
#include "pilqr/solvers/ilqr.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

SolverOptions tight() {
  SolverOptions o;
  o.tolerance = 1e-12;
  return o;
}

TEST(BestResponse, PotentialMinimizerCertifies) {
  const Game game = loadScenarioFile(test::dataPath("head_on2.yaml"));
  PotentialIlqr solver(game, tight());
  const SolveResult& result = solver.solve();
  ASSERT_TRUE(result.converged());
  const NashCertificate c = certifyNash(game, result.trajectory, tight());
  ASSERT_EQ(c.agents.size(), 2u);
  for (const auto& a : c.agents) {
    EXPECT_LE(a.gap, 1e-8);
    EXPECT_LT(a.gradient_norm, 1e-3);
  }
}

// Perturbing one agent's controls leaves it (and only it, when the pair is
// out of range) with a profitable deviation: the certificate must see it.
TEST(BestResponse, PerturbedControlsDoNotCertify) {
  const Game game = loadScenarioFile(test::dataPath("head_on2.yaml"));
  PotentialIlqr solver(game, tight());
  Trajectory perturbed = solver.solve().trajectory;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (auto& u : perturbed.u) u(0) += noise(rng);  // east's turn rate
  perturbed.x = rollout(game, perturbed.u);
  const NashCertificate c = certifyNash(game, perturbed, tight());
  EXPECT_GT(c.agents[0].gap, 1e-3);
  EXPECT_GT(c.agents[0].gradient_norm, 1e-1);
  EXPECT_LT(c.agents[0].best_response_cost, c.agents[0].cost);
  EXPECT_GT(c.max_gap, 1e-3);
}

// The certificate is of the controls: states that do not belong to them
// (here an equilibrium's states with zero controls) cannot fake a zero gap.
TEST(BestResponse, CertifiesTheRolloutNotTheHandedStates) {
  const Game game = loadScenarioFile(test::dataPath("head_on2.yaml"));
  PotentialIlqr solver(game, tight());
  Trajectory mismatched = solver.solve().trajectory;
  for (auto& u : mismatched.u) u.setZero();
  Trajectory honest = mismatched;
  honest.x = rollout(game, honest.u);
  const NashCertificate faked = certifyNash(game, mismatched, tight());
  const NashCertificate real = certifyNash(game, honest, tight());
  EXPECT_GT(faked.max_gap, 1e-3);
  for (int i = 0; i < game.agentCount(); ++i) {
    EXPECT_DOUBLE_EQ(faked.agents[i].cost, real.agents[i].cost);
    EXPECT_DOUBLE_EQ(faked.agents[i].gap, real.agents[i].gap);
  }
}

// A best response that cannot take a single step (no line search) stops
// line_search_failed with gap 0: that is no evidence of an equilibrium.
TEST(BestResponse, AbnormalBestResponseFailsTheVerdict) {
  const Game game = loadScenarioFile(test::dataPath("head_on2.yaml"));
  Trajectory zero;
  zero.u.assign(game.horizon, Vector::Zero(game.controlDim()));
  zero.x = rollout(game, zero.u);
  SolverOptions crippled = tight();
  crippled.max_line_search_steps = 0;
  crippled.regularization_max = 1e-4;
  const NashCertificate c = certifyNash(game, zero, crippled);
  for (const auto& a : c.agents) {
    EXPECT_EQ(a.best_response_status, SolverStatus::kLineSearchFailed);
    EXPECT_FALSE(a.best_response_ok);
    EXPECT_EQ(a.gap, 0.0);
  }
  // The same controls with a working best response: normal stops, real gaps.
  const NashCertificate working = certifyNash(game, zero, tight());
  for (const auto& a : working.agents) {
    EXPECT_TRUE(a.best_response_ok);
    EXPECT_GT(a.gap, 1e-3);
  }
}

// The adjoint gradient of J_i matches finite differences of J_i.
TEST(BestResponse, OwnCostGradientMatchesFiniteDifferences) {
  const Game game = loadScenarioFile(test::dataPath("t_junction3.yaml"));
  Trajectory t;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-0.3, 0.3);
  t.u.assign(game.horizon, Vector::Zero(game.controlDim()));
  for (auto& u : t.u)
    for (int a = 0; a < u.size(); ++a) u(a) = uniform(rng);
  t.x = rollout(game, t.u);
  for (int agent = 0; agent < game.agentCount(); ++agent) {
    const ObjectiveEvaluator J(game, Objective::agentCost(game, agent));
    const Vector gradient = ownCostGradient(game, t, agent);
    const int mi = game.agents[agent].dynamics->controlDim(), pi = game.controlOffset(agent);
    for (int k : {0, 17, game.horizon - 1})
      for (int a = 0; a < mi; ++a) {
        const double h = 1e-6;
        Trajectory plus = t, minus = t;
        plus.u[k](pi + a) += h;
        minus.u[k](pi + a) -= h;
        plus.x = rollout(game, plus.u);
        minus.x = rollout(game, minus.u);
        const double fd = (J.total(plus.x, plus.u) - J.total(minus.x, minus.u)) / (2 * h);
        EXPECT_NEAR(gradient(k * mi + a), fd, 1e-5 * std::max(1.0, std::abs(fd)))
            << "agent " << agent << " step " << k << " control " << a;
      }
  }
}

// With asymmetric weights the potential of the averaged game is not the
// game's potential: its minimizer leaves an agent a profitable deviation.
TEST(BestResponse, AsymmetricGamePotentialMinimizerIsNotAnEquilibrium) {
  Game game = loadScenarioFile(test::dataPath("head_on2.yaml"));
  game.couplings[0].weight_first = 400.0;
  game.couplings[0].weight_second = 10.0;
  IlqrSolver solver(game, Objective::potential(game), tight());
  const SolveResult& result = solver.solve();
  ASSERT_TRUE(result.converged());
  const NashCertificate c = certifyNash(game, result.trajectory, tight());
  EXPECT_GT(c.max_gap, 1e-4);
}

TEST(BestResponse, FrozenAgentsKeepTheirControls) {
  const Game game = loadScenarioFile(test::dataPath("t_junction3.yaml"));
  IlqrSolver solver(game, Objective::agentCost(game, 1), tight());
  solver.setControlledAgents({false, true, false});
  std::vector<Vector> start(game.horizon, Vector::Constant(game.controlDim(), 0.1));
  const SolveResult& result = solver.solve(start);
  for (int k = 0; k < game.horizon; ++k) {
    EXPECT_EQ(result.trajectory.u[k].segment(game.controlOffset(0), 2), start[k].segment(0, 2));
    EXPECT_EQ(result.trajectory.u[k].segment(game.controlOffset(2), 2), start[k].segment(4, 2));
  }
  EXPECT_GT((result.trajectory.u[10].segment(game.controlOffset(1), 2) - start[10].segment(2, 2)).norm(), 1e-3);
}

}  // namespace
}  // namespace pilqr
