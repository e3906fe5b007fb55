// SPDX-License-Identifier: BSD-3-Clause
// The Nash certificate: best responses and own-cost gradients.
#include <gtest/gtest.h>

#include <random>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/games/local_certificate.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/io/result_json.hpp"

#include <nlohmann/json.hpp>
#include "pilqr/ilqr/ilqr.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

SolverOptions bestResponseTolerances() {
  SolverOptions o;
  o.tolerance = 1e-12;
  return o;
}

TEST(BestResponse, PotentialMinimizerCertifies) {
  const Game game = loadScenarioFile(test::dataPath("head_on2.yaml"));
  PotentialIlqr solver(game, bestResponseTolerances());
  const SolveResult& result = solver.solve();
  ASSERT_TRUE(result.converged());
  const NashCertificate c = certifyNash(game, result.trajectory, bestResponseTolerances());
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
  PotentialIlqr solver(game, bestResponseTolerances());
  Trajectory perturbed = solver.solve().trajectory;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (auto& u : perturbed.u) u(0) += noise(rng);  // east's turn rate
  perturbed.x = rollout(game, perturbed.u);
  const NashCertificate c = certifyNash(game, perturbed, bestResponseTolerances());
  EXPECT_GT(c.agents[0].gap, 1e-3);
  EXPECT_GT(c.agents[0].gradient_norm, 1e-1);
  EXPECT_LT(c.agents[0].best_response_cost, c.agents[0].cost);
  EXPECT_GT(c.max_gap, 1e-3);
}

// The certificate is of the controls: states that do not belong to them
// (here an equilibrium's states with zero controls) cannot fake a zero gap.
TEST(BestResponse, CertifiesTheRolloutNotTheHandedStates) {
  const Game game = loadScenarioFile(test::dataPath("head_on2.yaml"));
  PotentialIlqr solver(game, bestResponseTolerances());
  Trajectory mismatched = solver.solve().trajectory;
  for (auto& u : mismatched.u) u.setZero();
  Trajectory honest = mismatched;
  honest.x = rollout(game, honest.u);
  const NashCertificate faked = certifyNash(game, mismatched, bestResponseTolerances());
  const NashCertificate real = certifyNash(game, honest, bestResponseTolerances());
  EXPECT_GT(faked.max_gap, 1e-3);
  for (int i = 0; i < game.agentCount(); ++i) {
    EXPECT_DOUBLE_EQ(faked.agents[i].cost, real.agents[i].cost);
    EXPECT_DOUBLE_EQ(faked.agents[i].gap, real.agents[i].gap);
  }
}

// A best response that cannot take a single step (no line search) stops
// line_search_failed: that is no evidence of an equilibrium, so its gap is
// +infinity (unknown) for every reader, never 0.
TEST(BestResponse, AbnormalBestResponseFailsTheVerdict) {
  const Game game = loadScenarioFile(test::dataPath("head_on2.yaml"));
  Trajectory zero;
  zero.u.assign(game.horizon, Vector::Zero(game.controlDim()));
  zero.x = rollout(game, zero.u);
  SolverOptions crippled = bestResponseTolerances();
  crippled.max_line_search_steps = 1;
  crippled.armijo = 1e9;  // no step can decrease the cost this much more than predicted
  crippled.regularization_max = 1e-4;
  const NashCertificate c = certifyNash(game, zero, crippled);
  for (const auto& a : c.agents) {
    EXPECT_EQ(a.best_response_status, SolverStatus::kLineSearchFailed);
    EXPECT_FALSE(a.best_response_ok);
    EXPECT_EQ(a.gap, kInf);
    EXPECT_FALSE(a.passes(1e300));
  }
  // Every reader: the certificate's max gap, the verdict, the result JSON,
  // the local certificate (the decomposition's Gauss-Seidel statistic and
  // the scaling benchmark read its max_gap).
  EXPECT_EQ(c.max_gap, kInf);
  EXPECT_FALSE(c.holds(1e300));
  const NashVerdict verdict = nashVerdict(game, c, 1e300);
  EXPECT_FALSE(verdict.holds);
  EXPECT_EQ(verdict.abnormal.size(), game.agents.size());
  EXPECT_NE(verdict.text.find("not a Nash equilibrium"), std::string::npos) << verdict.text;
  EXPECT_NE(verdict.text.find("stopped abnormally (gap unknown)"), std::string::npos) << verdict.text;
  SolveResult as_solved;
  as_solved.trajectory = zero;
  ResultJsonOptions json_options;
  json_options.nash = &c;
  const auto doc = nlohmann::json::parse(resultToJson(game, as_solved, json_options));
  EXPECT_TRUE(doc["nash"]["max_gap"].is_null());
  EXPECT_TRUE(doc["nash"]["gap"][0].is_null());
  EXPECT_FALSE(doc["nash"]["holds"].get<bool>());
  EXPECT_FALSE(doc["nash"]["best_response_ok"][0].get<bool>());
  EXPECT_EQ(certifyNashLocally(game, zero, crippled).max_gap, kInf);
  // The same controls with a working best response: normal stops, real gaps.
  const NashCertificate working = certifyNash(game, zero, bestResponseTolerances());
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
  IlqrSolver solver(game, Objective::potential(game), bestResponseTolerances());
  const SolveResult& result = solver.solve();
  ASSERT_TRUE(result.converged());
  const NashCertificate c = certifyNash(game, result.trajectory, bestResponseTolerances());
  EXPECT_GT(c.max_gap, 1e-4);
}

TEST(BestResponse, FrozenAgentsKeepTheirControls) {
  const Game game = loadScenarioFile(test::dataPath("t_junction3.yaml"));
  IlqrSolver solver(game, Objective::agentCost(game, 1), bestResponseTolerances());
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

#include "pilqr/bench/scaling.hpp"
#include "pilqr/games/feedback_certificate.hpp"
#include "pilqr/games/ilqgames.hpp"

namespace pilqr {
namespace {

// The feedback best response's model before it was restricted to J_i's own
// pairs: every coupling's derivatives and the full-game stage cost.
class AllPairsModel : public FeedbackGameModel {
 public:
  explicit AllPairsModel(const Game& game) : game_(game), dynamics_(game), evaluator_(game, Objective::agentCost(game, 0)) {
    for (int i = 0; i < game.agentCount(); ++i) {
      A_.emplace_back(dynamics_.stateDim(i), dynamics_.stateDim(i));
      B_.emplace_back(dynamics_.stateDim(i), dynamics_.controlDim(i));
    }
    d_.resize(game);
  }
  int stateDim() const override { return game_.stateDim(); }
  int controlDim() const override { return game_.controlDim(); }
  int horizon() const override { return game_.horizon; }
  int agentCount() const override { return game_.agentCount(); }
  int agentControlOffset(int agent) const override { return game_.controlOffset(agent); }
  int agentControlDim(int agent) const override { return dynamics_.controlDim(agent); }
  Vector initialState() const override { return game_.jointInitialState(); }
  void step(int, const Vector& x, const Vector& u, Vector& x_next) override { dynamics_.step(x, u, x_next); }
  void linearize(int, const Vector& x, const Vector& u, Matrix& A, Matrix& B) override {
    dynamics_.linearize(x, u, A_, B_);
    A.setZero(stateDim(), stateDim());
    B.setZero(stateDim(), controlDim());
    for (int i = 0; i < agentCount(); ++i) {
      A.block(dynamics_.stateOffset(i), dynamics_.stateOffset(i), A_[i].rows(), A_[i].cols()) = A_[i];
      B.block(dynamics_.stateOffset(i), dynamics_.controlOffset(i), B_[i].rows(), B_[i].cols()) = B_[i];
    }
  }
  double stageCost(int agent, int, const Vector& x, const Vector& u) override {
    use(agent);
    return evaluator_.stage(0, x, u);
  }
  double terminalCost(int agent, const Vector& x) override {
    use(agent);
    return evaluator_.terminal(x);
  }
  void stageDerivatives(int agent, int, const Vector& x, const Vector& u, bool gauss_newton, Vector& lx,
                        Vector& lu, Matrix& hxx, Matrix& hux, Matrix& huu) override {
    use(agent);
    evaluator_.stageDerivatives(0, x, u, d_, SolverOptions{}.curvature_floor);
    lx = d_.lx;
    lu = d_.lu;
    hxx.setZero(stateDim(), stateDim());
    hux.setZero(controlDim(), stateDim());
    huu.setZero(controlDim(), controlDim());
    evaluator_.addConstantStageHessians(hxx, huu);
    evaluator_.addCouplingHessians(d_, hxx, gauss_newton);
  }
  void terminalDerivatives(int agent, const Vector& x, Vector& lx, Matrix& hxx) override {
    use(agent);
    lx.setZero(stateDim());
    evaluator_.terminalGradient(x, lx);
    hxx.setZero(stateDim(), stateDim());
    evaluator_.addTerminalHessians(x, hxx);
  }
  void addDynamicsCurvature(int, const Vector& x, const Vector& u, const Vector& lambda, Matrix& hxx,
                            Matrix& hux, Matrix& huu) override {
    for (int i = 0; i < agentCount(); ++i) {
      const int o = dynamics_.stateOffset(i), ni = dynamics_.stateDim(i);
      const int p = dynamics_.controlOffset(i), mi = dynamics_.controlDim(i);
      dynamics_.agent(i).addCurvature(x.segment(o, ni), u.segment(p, mi), lambda.segment(o, ni),
                                      hxx.block(o, o, ni, ni), hux.block(p, o, mi, ni), huu.block(p, p, mi, mi));
    }
  }

 private:
  void use(int agent) { evaluator_.setObjective(Objective::agentCost(game_, agent)); }
  const Game& game_;
  JointDynamics dynamics_;
  ObjectiveEvaluator evaluator_;
  std::vector<Matrix> A_, B_;
  StageDerivatives d_;
};

// Restricting agent i's best response to J_i's own pairs changes nothing:
// the same costs, best responses and gaps, bit for bit, on a game whose
// pairs mostly belong to other agents (a perturbed feedback iLQGames
// solution, so every best response has work to do).
TEST(BestResponse, FeedbackCertificateOverOwnPairsEqualsAllPairs) {
  const Game game = scalingGame(5, 30, ScalingVariant::kCircle);
  SolverOptions options;
  options.max_iterations = 15;
  IlqGamesSolver solver(game, Equilibrium::kFeedback, options);
  Trajectory nominal = solver.solve().trajectory;
  const std::vector<Matrix> gains = solver.solve().gains;
  for (auto& u : nominal.u) u.array() += 0.05;
  nominal.x = rollout(game, nominal.u);
  SolverOptions certify;
  certify.tolerance = 1e-10;
  certify.max_iterations = 60;
  const NashCertificate own = certifyFeedbackNash(game, nominal, gains, certify);
  AllPairsModel reference(game);
  const NashCertificate all = certifyFeedbackNash(reference, nominal, gains, certify);
  ASSERT_EQ(own.agents.size(), all.agents.size());
  bool some_gap = false;
  for (std::size_t i = 0; i < own.agents.size(); ++i) {
    EXPECT_EQ(own.agents[i].cost, all.agents[i].cost) << i;
    EXPECT_EQ(own.agents[i].best_response_cost, all.agents[i].best_response_cost) << i;
    EXPECT_EQ(own.agents[i].gap, all.agents[i].gap) << i;
    some_gap = some_gap || own.agents[i].gap > 1e-6;
  }
  EXPECT_TRUE(some_gap);
}

// The open-loop certificate's own-cost gradient over J_i's pairs equals the
// adjoint over every coupling (the others' are zeros in J_i), bit for bit.
TEST(BestResponse, OwnCostGradientOverOwnPairsEqualsAllPairs) {
  const Game game = scalingGame(5, 30, ScalingVariant::kCircle);
  SolverOptions options;
  options.max_iterations = 10;
  IlqGamesSolver solver(game, Equilibrium::kOpenLoop, options);
  const Trajectory t = solver.solve().trajectory;
  for (int agent = 0; agent < game.agentCount(); ++agent) {
    const ObjectiveEvaluator evaluator(game, Objective::agentCost(game, agent));
    JointDynamics dynamics(game);
    const int K = game.horizon, mi = dynamics.controlDim(agent), pi = dynamics.controlOffset(agent);
    std::vector<Matrix> A, B;
    for (int i = 0; i < game.agentCount(); ++i) {
      A.emplace_back(dynamics.stateDim(i), dynamics.stateDim(i));
      B.emplace_back(dynamics.stateDim(i), dynamics.controlDim(i));
    }
    StageDerivatives d;
    d.resize(game);
    Vector lambda(game.stateDim()), next(game.stateDim()), expected(K * mi);
    evaluator.terminalGradient(t.x[K], lambda);
    for (int k = K - 1; k >= 0; --k) {
      dynamics.linearize(t.x[k], t.u[k], A, B);
      evaluator.stageDerivatives(k, t.x[k], t.u[k], d);
      const int oa = dynamics.stateOffset(agent);
      expected.segment(k * mi, mi) = d.lu.segment(pi, mi) + B[agent].transpose() * lambda.segment(oa, dynamics.stateDim(agent));
      next = d.lx;
      for (int i = 0; i < game.agentCount(); ++i)
        next.segment(dynamics.stateOffset(i), dynamics.stateDim(i)) +=
            A[i].transpose() * lambda.segment(dynamics.stateOffset(i), dynamics.stateDim(i));
      lambda.swap(next);
    }
    const Vector gradient = ownCostGradient(game, t, agent);
    EXPECT_TRUE(gradient == expected) << "agent " << agent;
    EXPECT_GT(gradient.norm(), 0.0);
  }
}

}  // namespace
}  // namespace pilqr
