// The LQ game solvers against references computed differently, on coupled
// (dense joint Q), mixed-size (nx 2, 3, 2) and time-varying (A_k, B_k) games, in dense
// joint matrices: open-loop Nash from the stacked first-order conditions of
// the whole horizon solved as one linear system; feedback Nash from the
// textbook per-step coupled equations, plus its defining property (no player
// gains by changing its strategy at one step while the others keep theirs).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "pilqr/lq/lq_game.hpp"

namespace pilqr {
namespace {

struct DenseLqGame : LqGameCosts {
  std::vector<int> nx{2, 3, 2}, nu{1, 2, 2};
  int N = 3, n = 7, m = 5, K = 6;
  std::vector<std::vector<Matrix>> A, B;  // per-agent blocks
  std::vector<Matrix> A_joint;                // [k]: time-varying
  std::vector<std::vector<Matrix>> B_joint;  // [k][i]: n x m_i, agent i's columns
  std::vector<Matrix> Q, QK, R;           // per player
  std::vector<Vector> q, qK, r;

  int xo(int i) const { int o = 0; for (int a = 0; a < i; ++a) o += nx[a]; return o; }
  int uo(int i) const { int o = 0; for (int a = 0; a < i; ++a) o += nu[a]; return o; }

  explicit DenseLqGame(unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> N01(0.0, 1.0);
    auto random = [&](int r, int c, double s) {
      Matrix M(r, c);
      for (int e = 0; e < r * c; ++e) M(e) = s * N01(rng);
      return M;
    };
    A.resize(K);
    B.resize(K);
    for (int k = 0; k < K; ++k)
      for (int i = 0; i < N; ++i) {
        Matrix Ai = Matrix::Identity(nx[i], nx[i]) + random(nx[i], nx[i], 0.2);
        A[k].push_back(Ai);
        B[k].push_back(random(nx[i], nu[i], 0.5));
      }
    // Time-varying (A_k, B_k), written out as dense joint matrices per step
    // for the references.
    A_joint.assign(K, Matrix::Zero(n, n));
    B_joint.resize(K);
    for (int k = 0; k < K; ++k)
      for (int i = 0; i < N; ++i) {
        A_joint[k].block(xo(i), xo(i), nx[i], nx[i]) = A[k][i];
        Matrix Bi = Matrix::Zero(n, nu[i]);
        Bi.block(xo(i), 0, nx[i], nu[i]) = B[k][i];
        B_joint[k].push_back(Bi);
      }
    for (int i = 0; i < N; ++i) {
      const Matrix G = random(n, n, 1.0), GK = random(n, n, 1.0), H = random(nu[i], nu[i], 1.0);
      Q.push_back(0.1 * G * G.transpose());
      QK.push_back(0.2 * GK * GK.transpose());
      R.push_back(H * H.transpose() + Matrix::Identity(nu[i], nu[i]));
      q.push_back(random(n, 1, 1.0));
      qK.push_back(random(n, 1, 1.0));
      r.push_back(random(nu[i], 1, 1.0));
    }
  }

  void addStateHessian(int i, int k, MatrixRef H) const override { H += k == K ? QK[i] : Q[i]; }
  void addStateGradient(int i, int k, VectorRef g) const override { g += k == K ? qK[i] : q[i]; }
  void addControlHessian(int i, int, MatrixRef H) const override { H += R[i]; }
  void addControlGradient(int i, int, VectorRef g) const override { g += r[i]; }

  // Player i's cost of a trajectory (absolute coordinates, nominal 0).
  double cost(int i, const std::vector<Vector>& x, const std::vector<Vector>& u) const {
    double J = 0.0;
    for (int k = 0; k < K; ++k) {
      const Vector ui = u[k].segment(uo(i), nu[i]);
      J += 0.5 * x[k].dot(Q[i] * x[k]) + q[i].dot(x[k]) + 0.5 * ui.dot(R[i] * ui) + r[i].dot(ui);
    }
    return J + 0.5 * x[K].dot(QK[i] * x[K]) + qK[i].dot(x[K]);
  }

  Vector step(int k, const Vector& x, const Vector& u) const {
    Vector next = A_joint[k] * x;
    for (int j = 0; j < N; ++j) next += B_joint[k][j] * u.segment(uo(j), nu[j]);
    return next;
  }
};

// Rolls the policy u = K x + k out from x0 (deviation = absolute here).
void rolloutPolicy(const DenseLqGame& g, const LqGamePolicy& p, const Vector& x0, std::vector<Vector>& x,
                   std::vector<Vector>& u) {
  x.assign(g.K + 1, Vector::Zero(g.n));
  u.assign(g.K, Vector::Zero(g.m));
  x[0] = x0;
  for (int k = 0; k < g.K; ++k) {
    u[k] = p.K[k] * x[k] + p.k[k];
    x[k + 1] = g.step(k, x[k], u[k]);
  }
}

// Open-loop Nash: x_{k+1} = A x_k + sum_j B_j u_jk; lambda_ik = Q_i x_k + q_i +
// A' lambda_i,k+1 (lambda_iK = QK_i x_K + qK_i); R_i u_ik + r_i + B_i' lambda_i,k+1 = 0.
// Unknowns [u_0..u_{K-1} | x_1..x_K | lambda_i,1..K for each i], one dense solve.
Vector stackedOpenLoopControls(const DenseLqGame& g, const Vector& x0) {
  const int nu_all = g.K * g.m, nx_all = g.K * g.n, nl_all = g.N * g.K * g.n;
  const int size = nu_all + nx_all + nl_all;
  Matrix M = Matrix::Zero(size, size);
  Vector rhs = Vector::Zero(size);
  auto U = [&](int k, int j) { return k * g.m + g.uo(j); };
  auto X = [&](int k) { return nu_all + (k - 1) * g.n; };  // k = 1..K
  auto L = [&](int i, int k) { return nu_all + nx_all + (i * g.K + (k - 1)) * g.n; };
  int row = 0;
  for (int k = 0; k < g.K; ++k, row += g.n) {  // dynamics
    M.block(row, X(k + 1), g.n, g.n) = Matrix::Identity(g.n, g.n);
    if (k > 0) M.block(row, X(k), g.n, g.n) = -g.A_joint[k];
    else rhs.segment(row, g.n) = g.A_joint[0] * x0;
    for (int j = 0; j < g.N; ++j) M.block(row, U(k, j), g.n, g.nu[j]) = -g.B_joint[k][j];
  }
  for (int i = 0; i < g.N; ++i)
    for (int k = 1; k <= g.K; ++k, row += g.n) {  // costates
      M.block(row, L(i, k), g.n, g.n) = Matrix::Identity(g.n, g.n);
      if (k < g.K) {
        M.block(row, X(k), g.n, g.n) = -g.Q[i];
        M.block(row, L(i, k + 1), g.n, g.n) = -g.A_joint[k].transpose();
        rhs.segment(row, g.n) = g.q[i];
      } else {
        M.block(row, X(k), g.n, g.n) = -g.QK[i];
        rhs.segment(row, g.n) = g.qK[i];
      }
    }
  for (int k = 0; k < g.K; ++k)
    for (int i = 0; i < g.N; row += g.nu[i], ++i) {  // stationarity
      M.block(row, U(k, i), g.nu[i], g.nu[i]) = g.R[i];
      M.block(row, L(i, k + 1), g.nu[i], g.n) = g.B_joint[k][i].transpose();
      rhs.segment(row, g.nu[i]) = -g.r[i];
    }
  EXPECT_EQ(row, size);
  const Vector z = M.fullPivLu().solve(rhs);
  return z.head(nu_all);
}

TEST(LqGame, OpenLoopNashMatchesStackedFirstOrderConditions) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const DenseLqGame g(seed);
    LqGameSolver solver(g.nx, g.nu, g.K);
    LqGamePolicy policy = solver.makePolicy();
    ASSERT_TRUE(solver.solveOpenLoopNash(g.A, g.B, g, 0.0, policy));
    Vector x0(g.n);
    for (int a = 0; a < g.n; ++a) x0(a) = std::sin(1.0 + a);
    std::vector<Vector> x, u;
    rolloutPolicy(g, policy, x0, x, u);
    const Vector reference = stackedOpenLoopControls(g, x0);
    for (int k = 0; k < g.K; ++k)
      EXPECT_LT((u[k] - reference.segment(k * g.m, g.m)).cwiseAbs().maxCoeff(),
                1e-8 * std::max(1.0, reference.cwiseAbs().maxCoeff()))
          << "seed " << seed << " step " << k;
  }
}

// Textbook feedback Nash (Basar & Olsder Cor. 6.1) in dense joint matrices,
// solving each player's stage condition as one Kronecker-free block system
// built from the dense B_i (n x m_i), then the value recursion.
std::vector<Matrix> textbookFeedbackGains(const DenseLqGame& g, std::vector<Vector>& feedforward) {
  std::vector<Matrix> Z = g.QK, P(g.K);
  std::vector<Vector> z = g.qK;
  feedforward.assign(g.K, Vector());
  for (int k = g.K - 1; k >= 0; --k) {
    Matrix S = Matrix::Zero(g.m, g.m), Y = Matrix::Zero(g.m, g.n);
    Vector y = Vector::Zero(g.m);
    for (int i = 0; i < g.N; ++i) {
      for (int j = 0; j < g.N; ++j)
        S.block(g.uo(i), g.uo(j), g.nu[i], g.nu[j]) = g.B_joint[k][i].transpose() * Z[i] * g.B_joint[k][j];
      S.block(g.uo(i), g.uo(i), g.nu[i], g.nu[i]) += g.R[i];
      Y.middleRows(g.uo(i), g.nu[i]) = g.B_joint[k][i].transpose() * Z[i] * g.A_joint[k];
      y.segment(g.uo(i), g.nu[i]) = g.B_joint[k][i].transpose() * z[i] + g.r[i];
    }
    const Matrix Pk = S.fullPivLu().solve(Y);
    const Vector ak = S.fullPivLu().solve(y);
    Matrix F = g.A_joint[k];
    Vector beta = Vector::Zero(g.n);
    for (int j = 0; j < g.N; ++j) {
      F -= g.B_joint[k][j] * Pk.middleRows(g.uo(j), g.nu[j]);
      beta -= g.B_joint[k][j] * ak.segment(g.uo(j), g.nu[j]);
    }
    for (int i = 0; i < g.N; ++i) {
      const Matrix Pi = Pk.middleRows(g.uo(i), g.nu[i]);
      const Vector ai = ak.segment(g.uo(i), g.nu[i]);
      const Matrix Zi = g.Q[i] + Pi.transpose() * g.R[i] * Pi + F.transpose() * Z[i] * F;
      const Vector zi = g.q[i] + Pi.transpose() * (g.R[i] * ai - g.r[i]) + F.transpose() * (z[i] + Z[i] * beta);
      Z[i] = Zi;
      z[i] = zi;
    }
    P[k] = -Pk;
    feedforward[k] = -ak;
  }
  return P;
}

TEST(LqGame, FeedbackNashMatchesTextbookRecursion) {
  for (unsigned seed : {4u, 5u, 6u}) {
    const DenseLqGame g(seed);
    LqGameSolver solver(g.nx, g.nu, g.K);
    LqGamePolicy policy = solver.makePolicy();
    ASSERT_TRUE(solver.solveFeedbackNash(g.A, g.B, g, 0.0, policy));
    std::vector<Vector> ff;
    const std::vector<Matrix> gains = textbookFeedbackGains(g, ff);
    for (int k = 0; k < g.K; ++k) {
      EXPECT_LT((policy.K[k] - gains[k]).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, gains[k].cwiseAbs().maxCoeff()));
      EXPECT_LT((policy.k[k] - ff[k]).cwiseAbs().maxCoeff(), 1e-8 * std::max(1.0, ff[k].cwiseAbs().maxCoeff()));
    }
  }
}

// The defining property, checked by simulation only: changing one player's
// feedback law at one step (the others keep theirs, all later laws apply)
// never lowers that player's cost, from any initial state.
TEST(LqGame, FeedbackNashNoProfitableOneStepDeviation) {
  const DenseLqGame g(7);
  LqGameSolver solver(g.nx, g.nu, g.K);
  LqGamePolicy policy = solver.makePolicy();
  ASSERT_TRUE(solver.solveFeedbackNash(g.A, g.B, g, 0.0, policy));
  std::mt19937 rng(9);
  std::normal_distribution<double> N01(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Vector x0(g.n);
    for (int a = 0; a < g.n; ++a) x0(a) = N01(rng);
    const int i = trial % g.N, k = trial % g.K;
    std::vector<Vector> x, u;
    rolloutPolicy(g, policy, x0, x, u);
    const double base = g.cost(i, x, u);
    LqGamePolicy deviated = policy;
    for (int r = 0; r < g.nu[i]; ++r) {
      deviated.k[k](g.uo(i) + r) += 0.1 * N01(rng);
      for (int c = 0; c < g.n; ++c) deviated.K[k](g.uo(i) + r, c) += 0.1 * N01(rng);
    }
    rolloutPolicy(g, deviated, x0, x, u);
    EXPECT_GT(g.cost(i, x, u), base - 1e-9) << "player " << i << " step " << k;
  }
}

}  // namespace
}  // namespace pilqr
