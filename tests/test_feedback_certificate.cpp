// SPDX-License-Identifier: BSD-3-Clause
// The feedback Nash certificate: agent i's best response against the
// others' affine feedback policies. Checked on a linear-quadratic game whose
// feedback and open-loop equilibria come from the LQ game solver, against a
// brute-force minimization, and on the intersection with feedback iLQGames.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Cholesky>

#include "pilqr/bench/certified_time.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/lq/lq_game.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/games/feedback_certificate.hpp"
#include "pilqr/games/ilqgames.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "test_support.hpp"

namespace {

using namespace pilqr;

SolverOptions certificateTolerances() {
  SolverOptions o;
  o.tolerance = 1e-10;
  o.max_iterations = 200;
  return o;
}

// Two agents (2 states, 1 control each), linear dynamics, per player
// 1/2 x'Q_i x + q_i'x + 1/2 u_i'R_i u_i + r_i'u_i with a dense Q_i: each
// player's cost depends on the other's state, so feedback and open-loop
// equilibria differ.
struct LqGame : LqGameCosts, FeedbackGameModel {
  static constexpr int N = 2, nx = 2, nu = 1, n = 4, m = 2, K = 8;
  Matrix A = Matrix::Zero(n, n), B = Matrix::Zero(n, m);
  Matrix Q[N], QK[N], R[N], S[N];  // S: the u-x cross term, nu x n
  Vector q[N], qK[N], r[N], x0;

  explicit LqGame(unsigned seed, double cross = 0.0) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    auto random = [&](int rows, int cols, double s) {
      Matrix M(rows, cols);
      for (int e = 0; e < rows * cols; ++e) M(e) = s * g(rng);
      return M;
    };
    for (int i = 0; i < N; ++i) {
      A.block(nx * i, nx * i, nx, nx) = Matrix::Identity(nx, nx) + random(nx, nx, 0.15);
      B.block(nx * i, nu * i, nx, nu) = random(nx, nu, 0.5);
      const Matrix F = random(n, n, 0.6);
      Q[i] = F * F.transpose() + 0.1 * Matrix::Identity(n, n);
      const Matrix G = random(n, n, 0.6);
      QK[i] = G * G.transpose() + 0.5 * Matrix::Identity(n, n);
      R[i] = Matrix::Identity(nu, nu) * (0.5 + std::abs(g(rng)));
      q[i] = random(n, 1, 0.5);
      qK[i] = random(n, 1, 0.5);
      r[i] = random(nu, 1, 0.2);
    }
    x0 = random(n, 1, 2.0);
    // Drawn last, so that the games without it are those of the seed alone.
    for (int i = 0; i < N; ++i) S[i] = cross == 0.0 ? Matrix::Zero(nu, n) : random(nu, n, cross);
  }

  // LqGameCosts (deviations from the zero nominal are the variables themselves).
  void addStage(int i, int, LqStage& st) const override {
    st.Qxx += Q[i];
    st.Qx += q[i];
    st.Quu += R[i];
    st.Qu += r[i];
    st.Qux += S[i];
  }
  void addTerminal(int i, MatrixRef Vxx, VectorRef Vx) const override {
    Vxx += QK[i];
    Vx += qK[i];
  }

  // FeedbackGameModel.
  int stateDim() const override { return n; }
  int controlDim() const override { return m; }
  int horizon() const override { return K; }
  int agentCount() const override { return N; }
  int agentControlOffset(int i) const override { return nu * i; }
  int agentControlDim(int) const override { return nu; }
  Vector initialState() const override { return x0; }
  void step(int, const Vector& x, const Vector& u, Vector& next) override { next = A * x + B * u; }
  void linearize(int, const Vector&, const Vector&, Matrix& a, Matrix& b) override {
    a = A;
    b = B;
  }
  double stageCost(int i, int, const Vector& x, const Vector& u) override {
    const Vector ui = u.segment(nu * i, nu);
    return 0.5 * x.dot(Q[i] * x) + q[i].dot(x) + 0.5 * ui.dot(R[i] * ui) + r[i].dot(ui) + ui.dot(S[i] * x);
  }
  double terminalCost(int i, const Vector& x) override { return 0.5 * x.dot(QK[i] * x) + qK[i].dot(x); }
  void stageDerivatives(int i, int, const Vector& x, const Vector& u, bool, Vector& lx, Vector& lu,
                        Matrix& hxx, Matrix& hux, Matrix& huu) override {
    lx = Q[i] * x + q[i] + S[i].transpose() * u.segment(nu * i, nu);
    lu.setZero(m);
    lu.segment(nu * i, nu) = R[i] * u.segment(nu * i, nu) + r[i] + S[i] * x;
    hxx = Q[i];
    hux.setZero(m, n);
    hux.middleRows(nu * i, nu) = S[i];
    huu.setZero(m, m);
    huu.block(nu * i, nu * i, nu, nu) = R[i];
  }
  void terminalDerivatives(int i, const Vector& x, Vector& lx, Matrix& hxx) override {
    lx = QK[i] * x + qK[i];
    hxx = QK[i];
  }

  // A policy du = K x + k of the LQ game solver as a nominal and gains.
  void realize(const LqGamePolicy& p, Trajectory& nominal, std::vector<Matrix>& gains) const {
    nominal.x.assign(K + 1, x0);
    nominal.u.assign(K, Vector::Zero(m));
    gains = p.K;
    for (int k = 0; k < K; ++k) {
      nominal.u[k] = p.K[k] * nominal.x[k] + p.k[k];
      nominal.x[k + 1] = A * nominal.x[k] + B * nominal.u[k];
    }
  }

  LqGamePolicy solve(bool feedback) const {
    std::vector<std::vector<Matrix>> a(K), b(K);
    for (int k = 0; k < K; ++k)
      for (int i = 0; i < N; ++i) {
        a[k].push_back(A.block(nx * i, nx * i, nx, nx));
        b[k].push_back(B.block(nx * i, nu * i, nx, nu));
      }
    LqGameSolver solver({nx, nx}, {nu, nu}, K);
    LqGamePolicy p = solver.makePolicy();
    const bool ok = feedback ? solver.solveFeedbackNash(a, b, *this, 0.0, p)
                             : solver.solveOpenLoopNash(a, b, *this, 0.0, p);
    EXPECT_TRUE(ok);
    return p;
  }
};

std::vector<Matrix> zeroGains(int K, int m, int n) { return std::vector<Matrix>(K, Matrix::Zero(m, n)); }

TEST(FeedbackCertificate, LqFeedbackNashPassesAndOpenLoopNashPassesOnlyOpenLoop) {
  for (unsigned seed : {1u, 2u, 3u}) {
    LqGame game(seed);
    Trajectory fb, ol;
    std::vector<Matrix> fb_gains, ol_gains;
    game.realize(game.solve(true), fb, fb_gains);
    game.realize(game.solve(false), ol, ol_gains);
    const auto none = zeroGains(LqGame::K, LqGame::m, LqGame::n);
    // Feedback certificate (the others keep their gains) and, with zero
    // gains, the open-loop one (the others keep their controls).
    const NashCertificate fb_feedback = certifyFeedbackNash(game, fb, fb_gains, certificateTolerances());
    const NashCertificate fb_open_loop = certifyFeedbackNash(game, fb, none, certificateTolerances());
    const NashCertificate ol_open_loop = certifyFeedbackNash(game, ol, none, certificateTolerances());
    const NashCertificate ol_feedback = certifyFeedbackNash(game, ol, fb_gains, certificateTolerances());
    EXPECT_LT(fb_feedback.max_gap, 1e-9) << "seed " << seed;
    EXPECT_LT(ol_open_loop.max_gap, 1e-9) << "seed " << seed;
    EXPECT_GT(fb_open_loop.max_gap, 1e-4) << "seed " << seed;
    EXPECT_GT(ol_feedback.max_gap, 1e-4) << "seed " << seed;
    for (const auto& a : fb_feedback.agents) EXPECT_EQ(a.best_response_status, SolverStatus::kConverged);
  }
}

// With a u-x cross term in each player's cost the LQ game solver's
// equilibria still pass their certificates (whose best responses see the
// term through the model's derivatives), and the equilibria of the same game
// without the term do not.
TEST(FeedbackCertificate, CrossTermLqEquilibriaPassAndThoseWithoutTheTermFail) {
  for (unsigned seed : {6u, 7u}) {
    LqGame game(seed, 0.4);
    const LqGame plain(seed);
    Trajectory fb, ol, plain_fb, plain_ol;
    std::vector<Matrix> fb_gains, ol_gains, plain_fb_gains, plain_ol_gains;
    game.realize(game.solve(true), fb, fb_gains);
    game.realize(game.solve(false), ol, ol_gains);
    plain.realize(plain.solve(true), plain_fb, plain_fb_gains);
    plain.realize(plain.solve(false), plain_ol, plain_ol_gains);
    const auto none = zeroGains(LqGame::K, LqGame::m, LqGame::n);
    EXPECT_LT(certifyFeedbackNash(game, fb, fb_gains, certificateTolerances()).max_gap, 1e-9) << "seed " << seed;
    EXPECT_LT(certifyFeedbackNash(game, ol, none, certificateTolerances()).max_gap, 1e-9) << "seed " << seed;
    EXPECT_GT(certifyFeedbackNash(game, plain_fb, plain_fb_gains, certificateTolerances()).max_gap, 1e-4) << "seed " << seed;
    EXPECT_GT(certifyFeedbackNash(game, plain_ol, none, certificateTolerances()).max_gap, 1e-4) << "seed " << seed;
  }
}

// A policy whose closed loop blows up has no finite J_i: an infinite gap, never a pass.
TEST(FeedbackCertificate, DivergingPolicyFailsTheVerdict) {
  LqGame game(5);
  Trajectory fb;
  std::vector<Matrix> gains;
  game.realize(game.solve(true), fb, gains);
  for (auto& K : gains) K *= 1e4;
  fb.x[0](0) += 1.0;  // the closed loop is driven away from the nominal from the start
  const NashCertificate c = certifyFeedbackNash(game, fb, gains, certificateTolerances());
  EXPECT_TRUE(std::isinf(c.max_gap));
  EXPECT_EQ(c.agents[0].best_response_status, SolverStatus::kDiverged);
}

// Agent 0's cost, the other on its feedback policy, as a function of agent
// 0's open-loop controls: written out independently of the certificate.
double agentZeroCost(const LqGame& g, const Trajectory& bar, const std::vector<Matrix>& gains, const Vector& v) {
  Vector x = g.x0;
  double cost = 0.0;
  for (int k = 0; k < LqGame::K; ++k) {
    Vector u = bar.u[k] + gains[k] * (x - bar.x[k]);
    u(0) = v(k);
    cost += 0.5 * x.dot(g.Q[0] * x) + g.q[0].dot(x) + 0.5 * g.R[0](0, 0) * u(0) * u(0) + g.r[0](0) * u(0) +
            u(0) * g.S[0].row(0).dot(x);
    x = g.A * x + g.B * u;
  }
  return cost + 0.5 * x.dot(g.QK[0] * x) + g.qK[0].dot(x);
}

TEST(FeedbackCertificate, PerturbedPolicyGapMatchesBruteForceMinimum) {
  LqGame game(4);
  Trajectory fb;
  std::vector<Matrix> gains;
  game.realize(game.solve(true), fb, gains);
  Trajectory perturbed = fb;
  for (int k = 0; k < LqGame::K; k += 2) perturbed.u[k](0) += 0.5;  // agent 0's feedforward only
  const NashCertificate c = certifyFeedbackNash(game, perturbed, gains, certificateTolerances());
  EXPECT_GT(c.agents[0].gap, 1e-3);

  // The cost is quadratic in v: central differences (step 1) give its exact
  // gradient and Hessian, whose Newton step is the exact minimum.
  const int K = LqGame::K;
  const Vector zero = Vector::Zero(K);
  Vector grad(K);
  Matrix hess(K, K);
  const double f0 = agentZeroCost(game, perturbed, gains, zero);
  for (int a = 0; a < K; ++a) {
    const Vector ea = Vector::Unit(K, a);
    grad(a) = 0.5 * (agentZeroCost(game, perturbed, gains, ea) - agentZeroCost(game, perturbed, gains, -ea));
    for (int b = 0; b < K; ++b) {
      const Vector eb = Vector::Unit(K, b);
      auto f = [&](const Vector& v) { return agentZeroCost(game, perturbed, gains, v); };
      hess(a, b) = 0.25 * (f(ea + eb) - f(ea - eb) - f(eb - ea) + f(-ea - eb));
    }
  }
  const Vector best = -hess.llt().solve(grad);
  const double minimum = agentZeroCost(game, perturbed, gains, best);
  EXPECT_LT(minimum, f0);
  EXPECT_NEAR(c.agents[0].best_response_cost, minimum, 1e-9 * std::max(1.0, std::abs(minimum)));
  // The reported cost is the perturbed policy's own rollout.
  Vector reported(K);
  {
    Vector x = game.x0;
    for (int k = 0; k < K; ++k) {
      const Vector u = perturbed.u[k] + gains[k] * (x - perturbed.x[k]);
      reported(k) = u(0);
      x = game.A * x + game.B * u;
    }
  }
  EXPECT_NEAR(c.agents[0].cost, agentZeroCost(game, perturbed, gains, reported), 1e-9);
}

TEST(FeedbackCertificate, ConvergedFeedbackIlqGamesOnTheIntersection) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  SolverOptions options;
  options.max_iterations = 500;
  IlqGamesSolver solver(game, Equilibrium::kFeedback, options);
  const SolveResult& result = solver.solve();
  ASSERT_EQ(result.status, SolverStatus::kConverged);
  const NashCertificate c = certifyFeedbackNash(game, result.trajectory, result.gains, certificateTolerances());
  EXPECT_LT(c.max_gap, 1e-6);
  // The same solution is no open-loop equilibrium: the certificates differ.
  EXPECT_GT(certifyNash(game, result.trajectory, certificateTolerances()).max_gap, 100.0 * std::max(c.max_gap, 1e-10));
  for (const auto& a : c.agents) EXPECT_TRUE(std::isfinite(a.cost));
}

// The benchmark's gap of an iterate uses the gains feedback iLQGames would
// report had it stopped there: on an unfinished solve, exactly its gains.
TEST(FeedbackCertificate, BenchmarkGapUsesTheGainsTheSolverReports) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  SolverOptions options;
  options.max_iterations = 8;
  IlqGamesSolver solver(game, Equilibrium::kFeedback, options);
  const SolveResult& result = solver.solve();
  ASSERT_EQ(result.status, SolverStatus::kMaxIterations);
  const double reported = certifyFeedbackNash(game, result.trajectory, result.gains, certificateTolerances()).max_gap;
  EXPECT_GT(reported, 1e-6);
  EXPECT_NEAR(feedbackGap(game)(result.trajectory), reported, 1e-12 * std::max(1.0, reported));
}

// With zero gains the feedback certificate is the open-loop one: on the
// potential minimizer both find the same (tiny) gaps and best-response costs.
TEST(FeedbackCertificate, ZeroGainsReduceToTheOpenLoopCertificate) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  PotentialIlqr potential(game, certificateTolerances());
  Trajectory t = potential.solve().trajectory;
  for (int k = 0; k < game.horizon; k += 5) t.u[k](0) += 0.2;  // off the equilibrium
  t.x = rollout(game, t.u);
  const auto none = zeroGains(game.horizon, game.controlDim(), game.stateDim());
  const NashCertificate feedback = certifyFeedbackNash(game, t, none, certificateTolerances());
  const NashCertificate open_loop = certifyNash(game, t, certificateTolerances());
  EXPECT_GT(open_loop.max_gap, 1e-6);
  for (int i = 0; i < game.agentCount(); ++i) {
    EXPECT_NEAR(feedback.agents[i].cost, open_loop.agents[i].cost, 1e-9 * std::abs(open_loop.agents[i].cost));
    EXPECT_NEAR(feedback.agents[i].gap, open_loop.agents[i].gap, 1e-6);
  }
}

}  // namespace
