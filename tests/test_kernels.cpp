// SPDX-License-Identifier: BSD-3-Clause
// The hot-loop kernels against their plain references: the unicycle's RK4
// kernel and the diagonal tracking terms must give the generic code's bits;
// the fixed-size value propagation and the small Cholesky must agree with
// dense Eigen to rounding.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include <Eigen/Cholesky>

#include "pilqr/dynamics/discrete_dynamics.hpp"
#include "pilqr/dynamics/heading_trig.hpp"
#include "pilqr/dynamics/registry.hpp"
#include "pilqr/dynamics/unicycle.hpp"
#include "pilqr/game/game.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/kernels/block_propagation.hpp"
#include "pilqr/games/ilqgames.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/kernels/small_cholesky.hpp"
#include "pilqr/kernels/value_update.hpp"
#include "pilqr/kernels/avx2_chain_propagation.hpp"
#include "pilqr/kernels/avx2_gram.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

// A unicycle the dynamics cannot recognize as one: it takes the generic RK4.
class OpaqueUnicycle final : public DynamicsModel {
 public:
  std::string_view name() const override { return "opaque_unicycle"; }
  int stateDim() const override { return 4; }
  int controlDim() const override { return 2; }
  int positionDim() const override { return 2; }
  bool positionChainStructure() const override { return model_.positionChainStructure(); }
  void evaluate(const ConstVectorRef& x, const ConstVectorRef& u, VectorRef xdot) const override {
    model_.evaluate(x, u, xdot);
  }
  void jacobians(const ConstVectorRef& x, const ConstVectorRef& u, MatrixRef fx, MatrixRef fu) const override {
    model_.jacobians(x, u, fx, fu);
  }
  void evaluateWithJacobians(const ConstVectorRef& x, const ConstVectorRef& u, VectorRef xdot, MatrixRef fx,
                             MatrixRef fu) const override {
    model_.evaluateWithJacobians(x, u, xdot, fx, fu);
  }
  void addCurvature(const ConstVectorRef& x, const ConstVectorRef& u, const ConstVectorRef& lambda, double dt,
                    MatrixRef hxx, MatrixRef hux, MatrixRef huu) const override {
    model_.addCurvature(x, u, lambda, dt, hxx, hux, huu);
  }

 private:
  Unicycle model_;
};

TEST(UnicycleRk4Kernel, GivesTheGenericRk4sBits) {
  DiscreteDynamics fast(std::make_shared<Unicycle>(), 0.1, Integrator::kRk4);
  DiscreteDynamics generic(std::make_shared<OpaqueUnicycle>(), 0.1, Integrator::kRk4);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-4.0, 4.0);
  Vector x(4), u(2), next_fast(4), next_generic(4);
  Matrix A_fast(4, 4), B_fast(4, 2), A_generic(4, 4), B_generic(4, 2);
  for (int trial = 0; trial < 200; ++trial) {
    for (int a = 0; a < 4; ++a) x(a) = uniform(rng);
    for (int a = 0; a < 2; ++a) u(a) = uniform(rng);
    if (trial == 0) u.setZero();  // the solver's cold start
    fast.step(x, u, next_fast);
    generic.step(x, u, next_generic);
    fast.linearize(x, u, A_fast, B_fast);
    generic.linearize(x, u, A_generic, B_generic);
    for (int a = 0; a < 4; ++a) EXPECT_EQ(next_fast(a), next_generic(a)) << "trial " << trial;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) EXPECT_EQ(A_fast(r, c), A_generic(r, c)) << "A(" << r << "," << c << ")";
      for (int c = 0; c < 2; ++c) EXPECT_EQ(B_fast(r, c), B_generic(r, c)) << "B(" << r << "," << c << ")";
    }
  }
}

TEST(UnicycleRk4Kernel, StepsInPlace) {
  DiscreteDynamics fast(std::make_shared<Unicycle>(), 0.1, Integrator::kRk4);
  Vector x(4), next(4);
  x << 1.0, -2.0, 0.3, 1.5;
  const Vector u = (Vector(2) << 0.4, -0.2).finished();
  fast.step(x, u, next);
  fast.step(x, u, x);
  for (int a = 0; a < 4; ++a) EXPECT_EQ(x(a), next(a));
}

// stepAndLinearize (the forward passes' call where the dynamics share the
// work) gives step's and linearize's bits, also in place, for every model
// under both integrators; only the unicycle under RK4 claims to share work.
TEST(StepAndLinearize, GivesTheSeparateCallsBits) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uniform(-3.0, 3.0);
  int sharing = 0;
  for (const std::string& name : dynamicsNames()) {
    const auto model = makeDynamics(name, {});
    const int nx = model->stateDim(), nu = model->controlDim();
    for (const Integrator integrator : {Integrator::kEuler, Integrator::kRk4}) {
      DiscreteDynamics dynamics(model, 0.1, integrator);
      sharing += dynamics.sharesStepWork();
      EXPECT_EQ(dynamics.sharesStepWork(), name == "unicycle" && integrator == Integrator::kRk4) << name;
      for (int trial = 0; trial < 20; ++trial) {
        Vector x(nx), u(nu), next(nx), fused(nx);
        for (auto& e : x) e = uniform(rng);
        for (auto& e : u) e = uniform(rng);
        Matrix A(nx, nx), B(nx, nu), A_fused(nx, nx), B_fused(nx, nu);
        dynamics.step(x, u, next);
        dynamics.linearize(x, u, A, B);
        dynamics.stepAndLinearize(x, u, fused, A_fused, B_fused);
        EXPECT_EQ(fused, next) << name << " trial " << trial;
        EXPECT_EQ(A_fused, A) << name << " trial " << trial;
        EXPECT_EQ(B_fused, B) << name << " trial " << trial;
        dynamics.stepAndLinearize(x, u, x, A_fused, B_fused);  // in place
        EXPECT_EQ(x, next) << name << " trial " << trial;
        EXPECT_EQ(A_fused, A) << name << " trial " << trial;
      }
    }
  }
  EXPECT_EQ(sharing, 1);
}

// The solvers linearize in their forward passes where the dynamics share
// the work (the unicycle under RK4): the same iterates, bit for bit, as the
// separate linearization that the same model behind an opaque type takes.
TEST(StepAndLinearize, SolversGiveTheSameIteratesWithAndWithout) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  Game opaque = game;
  for (Agent& agent : opaque.agents) agent.dynamics = std::make_shared<OpaqueUnicycle>();
  ASSERT_TRUE(JointDynamics(game).sharesStepWork());
  ASSERT_FALSE(JointDynamics(opaque).sharesStepWork());
  const auto expectSame = [](const SolveResult& a, const SolveResult& b) {
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.forward_passes, b.forward_passes);
    EXPECT_EQ(a.cost, b.cost);
    EXPECT_EQ(a.trajectory.u, b.trajectory.u);
    EXPECT_EQ(a.trajectory.x, b.trajectory.x);
  };
  PotentialIlqr fused(game), separate(opaque);
  const SolveResult& a = fused.solve();
  EXPECT_EQ(a.status, SolverStatus::kConverged);
  expectSame(a, separate.solve());
  SolverOptions few;
  few.max_iterations = 12;
  IlqGamesSolver game_fused(game, Equilibrium::kOpenLoop, few), game_separate(opaque, Equilibrium::kOpenLoop, few);
  const SolveResult& g = game_fused.solve();
  EXPECT_GT(g.forward_passes, 0);
  expectSame(g, game_separate.solve());
}

Game twoUnicycles(bool diagonal) {
  Game game;
  game.dt = 0.1;
  game.horizon = 5;
  game.integrator = Integrator::kRk4;
  for (int i = 0; i < 2; ++i) {
    Agent a;
    a.name = "a" + std::to_string(i);
    a.dynamics = std::make_shared<Unicycle>();
    a.dynamics_name = "unicycle";
    a.x0 = Vector::Zero(4);
    a.tracking.goal = (Vector(4) << 1.0 + i, -2.0, 0.5, 0.25).finished();
    a.tracking.u_ref = (Vector(2) << 0.1, -0.3).finished();
    a.tracking.Q = Eigen::Vector4d(1.0, 2.0, 0.0, 0.5).asDiagonal();
    a.tracking.R = Eigen::Vector2d(1.5, 0.75).asDiagonal();
    a.tracking.Qf = Eigen::Vector4d(10.0, 10.0, 0.0, 3.0).asDiagonal();
    if (!diagonal && i == 1) a.tracking.Q(0, 1) = a.tracking.Q(1, 0) = 1e-300;  // dense, same values
    game.agents.push_back(a);
  }
  Coupling c;
  c.first = 0;
  c.second = 1;
  c.term = std::make_shared<pilqr::ProximityTerm>(2.0);
  c.weight_first = c.weight_second = 5.0;
  game.couplings.push_back(c);
  return game;
}

TEST(DiagonalTracking, GivesTheDenseTermsBits) {
  const Game diagonal = twoUnicycles(true), dense = twoUnicycles(false);
  const ObjectiveEvaluator fast(diagonal, Objective::potential(diagonal));
  const ObjectiveEvaluator slow(dense, Objective::potential(dense));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-3.0, 3.0);
  Vector x(8), u(4);
  StageDerivatives d_fast, d_slow;
  d_fast.resize(diagonal);
  d_slow.resize(dense);
  for (int trial = 0; trial < 50; ++trial) {
    for (int a = 0; a < 8; ++a) x(a) = uniform(rng);
    for (int a = 0; a < 4; ++a) u(a) = uniform(rng);
    if (trial == 0) x(6) = diagonal.agents[1].tracking.goal(2);  // a zero residual is skipped
    EXPECT_EQ(fast.stage(0, x, u), slow.stage(0, x, u));
    EXPECT_EQ(fast.terminal(x), slow.terminal(x));
    fast.stageDerivatives(0, x, u, d_fast);
    slow.stageDerivatives(0, x, u, d_slow);
    for (int a = 0; a < 8; ++a) EXPECT_EQ(d_fast.lx(a), d_slow.lx(a));
    for (int a = 0; a < 4; ++a) EXPECT_EQ(d_fast.lu(a), d_slow.lu(a));
    Vector g_fast(8), g_slow(8);
    fast.terminalGradient(x, g_fast);
    slow.terminalGradient(x, g_slow);
    for (int a = 0; a < 8; ++a) EXPECT_EQ(g_fast(a), g_slow(a));
  }
  Matrix hxx_fast = Matrix::Constant(8, 8, 0.5), huu_fast = Matrix::Constant(4, 4, 0.25);
  Matrix hxx_slow = hxx_fast, huu_slow = huu_fast;
  fast.addConstantStageHessians(hxx_fast, huu_fast);
  slow.addConstantStageHessians(hxx_slow, huu_slow);
  fast.addTerminalHessians(x, hxx_fast);
  slow.addTerminalHessians(x, hxx_slow);
  EXPECT_EQ(hxx_fast, hxx_slow);
  EXPECT_EQ(huu_fast, huu_slow);
  EXPECT_NE(hxx_fast(1, 1), 0.5);  // the terms were added
}

// Q_xx = A'VA, Q_ux = B'VA, Q_uu = B'VB, Q_x += A'v, Q_u += B'v with
// block-diagonal A, B formed densely.
// chain > 0: every A_i = [I E_i; 0 I] with a chain x (NI - chain) block E_i
// (the position-chain structure), which selects that kernel.
template <int NI, int MI>
void checkPropagation(int agents, int chain = 0) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  const auto random = [&](int r, int c) {
    Matrix M(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) M(i, j) = normal(rng);
    return M;
  };
  const int n = agents * NI, m = agents * MI;
  detail::BlockLayout layout;
  std::vector<Matrix> A, B;
  Matrix Ad = Matrix::Zero(n, n), Bd = Matrix::Zero(n, m);
  for (int i = 0; i < agents; ++i) {
    layout.x_offset.push_back(i * NI);
    layout.u_offset.push_back(i * MI);
    layout.nx.push_back(NI);
    layout.nu.push_back(MI);
    layout.chain_position_dim = chain;
    A.push_back(random(NI, NI));
    if (chain > 0) {
      const Matrix E = A.back().topRightCorner(chain, NI - chain);
      A.back().setIdentity();
      A.back().topRightCorner(chain, NI - chain) = E;
    }
    B.push_back(random(NI, MI));
    Ad.block(i * NI, i * NI, NI, NI) = A.back();
    Bd.block(i * NI, i * MI, NI, MI) = B.back();
  }
  const Matrix W = random(n, n);
  const Matrix V = W + W.transpose();
  const Vector v = random(n, 1), lx = random(n, 1), lu = random(m, 1);
  for (const auto propagate : {detail::selectPropagateValue(layout),
                               &detail::propagateValueColumns<Eigen::Dynamic, Eigen::Dynamic>}) {
    Vector Qx = lx, Qu = lu;
    Matrix VA(n, n), VB(n, m), Qxx(n, n), Qux(m, n), Quu(m, m);
    propagate(layout, A, B, v, V, Qx, Qu, VA, VB, Qxx, Qux, Quu);
    const double tol = 1e-12 * (1.0 + V.norm() * Ad.norm() * Ad.norm());
    EXPECT_LT((Qx - (lx + Ad.transpose() * v)).norm(), tol);
    EXPECT_LT((Qu - (lu + Bd.transpose() * v)).norm(), tol);
    EXPECT_LT((Qxx - Ad.transpose() * V * Ad).norm(), tol);
    EXPECT_LT((Qux - Bd.transpose() * V * Ad).norm(), tol);
    EXPECT_LT((Quu - Bd.transpose() * V * Bd).norm(), tol);
  }
  // The fixed-size path leaves the symmetric blocks exactly symmetric.
  Vector Qx = lx, Qu = lu;
  Matrix VA(n, n), VB(n, m), Qxx(n, n), Qux(m, n), Quu(m, m);
  detail::selectPropagateValue(layout)(layout, A, B, v, V, Qx, Qu, VA, VB, Qxx, Qux, Quu);
  EXPECT_EQ(Quu, Quu.transpose());
  for (int i = 0; i < agents; ++i)
    for (int j = 0; j < i; ++j)
      EXPECT_EQ(Matrix(Qxx.block(i * NI, j * NI, NI, NI)), Matrix(Qxx.block(j * NI, i * NI, NI, NI).transpose()));
}

TEST(BlockPropagation, UnicycleBlocksMatchDenseProducts) { checkPropagation<4, 2>(3); }
TEST(BlockPropagation, QuadrotorBlocksMatchDenseProducts) { checkPropagation<6, 6>(2); }
TEST(BlockPropagation, OneAgent) { checkPropagation<4, 2>(1); }
TEST(BlockPropagation, PositionChainBlocksMatchDenseProducts) {
  checkPropagation<4, 2>(3, 2);
  checkPropagation<4, 2>(1, 2);
  detail::BlockLayout layout{{0, 4}, {0, 2}, {4, 4}, {2, 2}, 2};
  EXPECT_EQ(detail::selectPropagateValue(layout), (&detail::propagateValueChainBlocks<4, 2, 2>));
  layout.chain_position_dim = 0;
  EXPECT_EQ(detail::selectPropagateValue(layout), (&detail::propagateValueBlocks<4, 2>));
}

// Every model that claims the position-chain structure has discrete
// Jacobians A = [I E; 0 I] exactly, under both integrators, at random points
// (the chain kernel never reads the identity and zero entries).
TEST(PositionChainStructure, HoldsForEveryModelThatClaimsIt) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-3.0, 3.0);
  int claimed = 0;
  for (const std::string& name : dynamicsNames()) {
    const auto model = makeDynamics(name, {});
    if (!model->positionChainStructure()) continue;
    ++claimed;
    const int nx = model->stateDim(), nu = model->controlDim(), P = model->positionDim();
    for (const Integrator integrator : {Integrator::kEuler, Integrator::kRk4}) {
      DiscreteDynamics dynamics(model, 0.1, integrator);
      for (int trial = 0; trial < 20; ++trial) {
        Vector x(nx), u(nu);
        for (auto& e : x) e = unit(rng);
        for (auto& e : u) e = unit(rng);
        Matrix A(nx, nx), B(nx, nu);
        dynamics.linearize(x, u, A, B);
        Matrix structural = A;
        structural.topRightCorner(P, nx - P).setZero();
        EXPECT_EQ(structural, Matrix::Identity(nx, nx)) << name << " at trial " << trial;
      }
    }
  }
  EXPECT_GE(claimed, 2);  // the unicycle and the double integrator
}

TEST(SmallCholesky, SolvesLikeEigensLltAtEverySize) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  for (int n = 1; n <= 16; ++n) {
    Matrix W(n, n), X(n, 7);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) W(i, j) = normal(rng);
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < n; ++i) X(i, j) = normal(rng);
    Matrix M = W * W.transpose();
    M.diagonal().array() += 1.0;
    Matrix M_upper_garbage = M;
    if (n > 1) M_upper_garbage(0, n - 1) = 1e6;  // only the lower triangle is read
    detail::SmallCholesky chol(n);
    ASSERT_TRUE(chol.compute(M_upper_garbage)) << n;
    const Eigen::LLT<Matrix> llt(M);
    const Matrix expected = llt.solve(X);
    // The row-wise solves on X' (the solver's layout): X' <- X' L^-T is
    // L^-1 X, X' <- X' L^-1 is L'^-1 X, and the two in turn M^-1 X.
    Matrix rows_lower = X.transpose();
    chol.solveLowerOnRows(rows_lower);
    EXPECT_LT((Matrix(llt.matrixL()) * rows_lower.transpose() - X).norm(), 1e-10 * (1.0 + X.norm())) << n;
    Matrix rows_upper = X.transpose();
    chol.solveUpperOnRows(rows_upper);
    EXPECT_LT((Matrix(llt.matrixU()) * rows_upper.transpose() - X).norm(), 1e-10 * (1.0 + X.norm())) << n;
    chol.solveUpperOnRows(rows_lower);
    EXPECT_LT((rows_lower.transpose() - expected).norm(), 1e-10 * (1.0 + expected.norm())) << n;
    // Indefinite and NaN matrices are refused.
    Matrix indefinite = M;
    indefinite(n - 1, n - 1) = -1.0 - M.norm();
    EXPECT_FALSE(chol.compute(indefinite)) << n;
    // NaN too, by the small factor's pivot test (above kSmallSize Eigen's
    // LLT lets NaN through; the solver's finiteness checks catch it there).
    Matrix nan = M;
    nan(n - 1, 0) = std::numeric_limits<double>::quiet_NaN();
    if (n <= detail::SmallCholesky::kSmallSize) EXPECT_FALSE(chol.compute(nan)) << n;
  }
}

// V_xx = sym(Q_xx) - G'G - mu K'K from G' and K', against the dense
// products: every control count (the per-m kernels up to kSmallControls,
// the AVX2 tiles or Eigen's rank updates above), state counts on and off the kernel's
// four-row blocks, mu zero and not; only Q_xx's lower triangle is read,
// and only the first n rows of G' and K'.
TEST(ValueUpdate, GramsMatchDenseProducts) {
  std::mt19937 rng(9);
  std::normal_distribution<double> normal;
  const auto random = [&](Eigen::Index rows, Eigen::Index cols) {
    Matrix M(rows, cols);
    for (auto& e : M.reshaped()) e = normal(rng);
    return M;
  };
  for (int m = 0; m <= detail::kSmallControls + 2; ++m) {
    for (int n : {1, 3, 4, 7, 12, 13}) {
      for (double mu : {0.0, 0.7}) {
        // A row past n (the solver keeps k' there) is not read.
        const int extra = (n + m) % 2;
        const Matrix Gt = random(n + extra, m), Kt = random(n + extra, m);
        const Matrix G = Gt.topRows(n).transpose(), K = Kt.topRows(n).transpose();
        Matrix Q = random(n, n);
        const Matrix lower = Q.triangularView<Eigen::Lower>();
        Matrix symmetric = lower + lower.transpose();
        symmetric.diagonal() = lower.diagonal();
        const Matrix expected = symmetric - G.transpose() * G - mu * K.transpose() * K;
        detail::subtractGrams(Q, Gt, mu, Kt);
        EXPECT_LT((Q - expected).norm(), 1e-12 * (1.0 + expected.norm())) << "m " << m << " n " << n;
        EXPECT_EQ(Q, Matrix(Q.transpose())) << "m " << m << " n " << n;  // exactly symmetric
      }
    }
  }
}

// The four-lane heading cosines and sines: within 4 ulp of std::cos and
// std::sin (libmvec's bound; exact on the scalar path), each lane on its own,
// a non-finite heading non-finite in its lane only.
TEST(HeadingTrig, FourLanesAgreeWithTheScalarFunctionsLaneByLane) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> near(-7.0, 7.0), far(-1e5, 1e5);
  for (int sample = 0; sample < 2000; ++sample) {
    double theta[4], c[4], s[4];
    for (double& t : theta) t = sample % 4 == 3 ? far(rng) : near(rng);
    if (sample == 0) theta[1] = 0.0;
    detail::headingCosSin4(theta, c, s);
    for (int lane = 0; lane < 4; ++lane) {
      // 4 ulp of the exact value, or 1e-16 absolute near a zero crossing.
      const auto tolerance = [](double exact) {
        return std::max(4.0 * std::abs(std::nextafter(exact, 2.0) - exact), 1e-16);
      };
      const double tolerance_c = tolerance(std::cos(theta[lane])), tolerance_s = tolerance(std::sin(theta[lane]));
      EXPECT_LE(std::abs(c[lane] - std::cos(theta[lane])), tolerance_c) << theta[lane];
      EXPECT_LE(std::abs(s[lane] - std::sin(theta[lane])), tolerance_s) << theta[lane];
      if (!detail::vectorTrigAvailable()) {
        EXPECT_EQ(c[lane], std::cos(theta[lane]));
        EXPECT_EQ(s[lane], std::sin(theta[lane]));
      }
      double one_c, one_s;  // the same heading in every lane
      detail::headingCosSin(theta[lane], one_c, one_s);
      EXPECT_EQ(one_c, c[lane]) << theta[lane];
      EXPECT_EQ(one_s, s[lane]) << theta[lane];
    }
  }
  const double theta[4] = {0.3, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), -0.4};
  double c[4], s[4];
  detail::headingCosSin4(theta, c, s);
  EXPECT_TRUE(std::isnan(c[1]) && std::isnan(s[1]) && std::isnan(c[2]) && std::isnan(s[2]));
  EXPECT_TRUE(std::isfinite(s[0]) && std::isfinite(c[3]));
  double c0, s0, c3, s3;
  detail::headingCosSin(0.3, c0, s0);
  detail::headingCosSin(-0.4, c3, s3);
  EXPECT_EQ(c[0], c0);
  EXPECT_EQ(s[3], s3);
}

// Which kernels run is decided once, at run time: the wide ones only on a CPU
// with AVX2 and FMA, and never when PILQR_PORTABLE_KERNELS asks for Eigen's path.
TEST(WideKernels, RunOnlyWhereTheCpuHasThemAndTheEnvironmentAllows) {
  __builtin_cpu_init();
  const bool cpu = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const char* portable = std::getenv("PILQR_PORTABLE_KERNELS");
  const bool asked_portable = portable && *portable && std::string(portable) != "0";
  if (!cpu || asked_portable) EXPECT_FALSE(detail::wideGramAvailable());
  if (cpu && !asked_portable) EXPECT_TRUE(detail::wideGramAvailable());
  EXPECT_EQ(detail::wideChainAvailable(), detail::wideGramAvailable());
}

// The value update above kSmallControls controls (subtractGrams): Eigen's rank
// updates' bits where the wide kernel does not run, within rounding of them where it does.
TEST(WideGram, TheValueUpdateIsEigensRankUpdateOnEveryCpu) {
  const bool wide = detail::wideGramAvailable();
  std::mt19937 rng(19);
  std::normal_distribution<double> normal;
  for (int n : {1, 5, 13, 30}) {
    for (int m : {static_cast<int>(detail::kSmallControls) + 1, 32}) {
      for (double mu : {0.0, 0.7}) {
        Matrix Gt(n + 1, m), Kt(n + 1, m), dst(n, n);
        for (Matrix* X : {&Gt, &Kt, &dst})
          for (auto& e : X->reshaped()) e = normal(rng);
        Matrix expected = dst;
        expected.selfadjointView<Eigen::Lower>().rankUpdate(Gt.topRows(n), -1.0);
        if (mu != 0.0) expected.selfadjointView<Eigen::Lower>().rankUpdate(Kt.topRows(n), -mu);
        for (Eigen::Index c = 0; c < n; ++c)
          for (Eigen::Index r = c + 1; r < n; ++r) expected(c, r) = expected(r, c);
        detail::subtractGrams(dst, Gt, mu, Kt);
        if (wide)
          EXPECT_LT((dst - expected).norm(), 1e-12 * (1.0 + expected.norm())) << "n " << n << " m " << m;
        else
          EXPECT_EQ(dst, expected) << "n " << n << " m " << m << " mu " << mu;
      }
    }
  }
}

TEST(WideGram, MatchesEigensRankUpdateOnTheLowerTriangle) {
  // The kernel itself, where this CPU runs it (elsewhere the test above covers the value update's path).
  if (!detail::wideGramAvailable()) {
    EXPECT_FALSE(detail::wideChainAvailable());
    return;
  }
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  for (int n : {1, 3, 4, 5, 8, 12, 13, 17, 30, 64, 67}) {
    for (int k : {0, 1, 13, 32, 33}) {
      for (int extra_rows : {0, 3}) {  // the leading dimensions past n
        // dst is the top-left n x n of a padded matrix: the padding must stay as it was.
        Matrix u(n + extra_rows, k), padded(n + extra_rows, n + 1);
        for (auto& e : u.reshaped()) e = normal(rng);
        for (auto& e : padded.reshaped()) e = normal(rng);
        const Matrix before = padded;
        const double alpha = k % 2 ? 0.3 : 1.0;
        Matrix expected = padded.topLeftCorner(n, n);
        if (k > 0) expected.selfadjointView<Eigen::Lower>().rankUpdate(u.topRows(n), -alpha);  // Eigen: not at k = 0
        detail::subtractGramWide(padded.data(), padded.outerStride(), u.data(), u.outerStride(), n, k, alpha);
        const Matrix error = (padded.topLeftCorner(n, n) - expected).triangularView<Eigen::Lower>();
        EXPECT_LT(error.norm(), 1e-12 * (1.0 + expected.norm())) << "n " << n << " k " << k;
        EXPECT_EQ(padded.bottomRows(extra_rows), before.bottomRows(extra_rows)) << "n " << n << " k " << k;
        EXPECT_EQ(padded.col(n), before.col(n)) << "n " << n << " k " << k;
      }
    }
  }
}

// The four-wide pair blocks give Eigen's portable products' bits, and leave
// the pairs across blocks untouched.
// On every CPU the chain game's propagation (propagateValueChainBlocks, which
// picks the wide pair blocks where it can) gives the portable products' bits.
TEST(WideChainPropagation, GivesThePortableProductsBits) {
  const bool wide = detail::wideChainAvailable();
  std::mt19937 rng(13);
  std::normal_distribution<double> normal;
  for (int agents : {1, 2, 3, 7}) {
    for (bool split : {false, true}) {
      const int n = 4 * agents, m = 2 * agents;
      detail::BlockLayout layout;
      std::vector<Matrix> A, B;
      for (int i = 0; i < agents; ++i) {
        layout.x_offset.push_back(4 * i);
        layout.u_offset.push_back(2 * i);
        layout.nx.push_back(4);
        layout.nu.push_back(2);
        if (split) layout.block.push_back(i % 2);
        A.push_back(Matrix::Identity(4, 4));
        for (int c = 2; c < 4; ++c)
          for (int r = 0; r < 2; ++r) A.back()(r, c) = normal(rng);
        B.push_back(Matrix(4, 2));
        for (auto& e : B.back().reshaped()) e = normal(rng);
      }
      layout.chain_position_dim = 2;
      Matrix W(n, n);
      for (auto& e : W.reshaped()) e = normal(rng);
      const Matrix V = W + W.transpose();
      Matrix VA(n, n), VB(n, m);
      // Both start from the same values, so the untouched blocks compare too.
      Matrix Qxx = Matrix::Constant(n, n, 0.25), Qux = Matrix::Constant(m, n, 0.5), Quu = Matrix::Constant(m, m, 2.0);
      Matrix wide_xx = Qxx, wide_ux = Qux, wide_uu = Quu;
      Matrix chosen_xx = Qxx, chosen_ux = Qux, chosen_uu = Quu;
      detail::propagateChainPairs<4, 2, 2>(layout, A, B, V, VA, VB, Qxx, Qux, Quu);
      Vector Vx = Vector::Zero(n), Qx = Vector::Zero(n), Qu = Vector::Zero(m);
      detail::propagateValueChainBlocks<4, 2, 2>(layout, A, B, Vx, V, Qx, Qu, VA, VB, chosen_xx, chosen_ux, chosen_uu);
      EXPECT_EQ(chosen_xx, Qxx) << agents << " agents, split " << split;
      EXPECT_EQ(chosen_ux, Qux) << agents << " agents, split " << split;
      EXPECT_EQ(chosen_uu, Quu) << agents << " agents, split " << split;
      if (split && agents > 1) EXPECT_EQ(chosen_xx(0, 4), 0.25);  // agents 0 and 1: across the blocks
      if (!wide) continue;
      // The wide kernel itself, where this CPU runs it.
      detail::propagateChainPairsWide(layout, A, B, V, wide_xx, wide_ux, wide_uu);
      EXPECT_EQ(wide_xx, Qxx) << agents << " agents, split " << split;
      EXPECT_EQ(wide_ux, Qux) << agents << " agents, split " << split;
      EXPECT_EQ(wide_uu, Quu) << agents << " agents, split " << split;
    }
  }
}

// The small value updates (subtractSmallGrams: the four-column tiles where
// the CPU has AVX2, its own loops elsewhere) give the four-row kernel's bits.
TEST(WideGram, SmallTilesGiveTheFourRowKernelsBits) {
  std::mt19937 rng(17);
  std::normal_distribution<double> normal;
  for (int n : {3, 4, 7, 12, 13}) {
    for (double mu : {0.0, 0.7}) {
      constexpr int M = 6;
      Matrix Gt(n + 1, M), Kt(n + 1, M), Q(n, n);
      for (Matrix* X : {&Gt, &Kt, &Q})
        for (auto& e : X->reshaped()) e = normal(rng);
      Matrix expected = Q;
      for (Eigen::Index c = 0; c < n; ++c) {  // the four-row kernel alone
        Eigen::Index r = c - c % 4;
        for (; r + 4 <= n; r += 4) detail::value_update::subtractGramRows<M, 4>(expected, Gt, mu, Kt, r, c);
        for (; r < n; ++r) detail::value_update::subtractGramRows<M, 1>(expected, Gt, mu, Kt, r, c);
      }
      detail::value_update::subtractSmallGrams<M>(Q, Gt, mu, Kt);
      const Matrix error = (Q - expected).triangularView<Eigen::Lower>();
      EXPECT_EQ(error.norm(), 0.0) << "n " << n << " mu " << mu;
    }
  }
}

}  // namespace
}  // namespace pilqr
