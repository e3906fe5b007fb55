// SPDX-License-Identifier: BSD-3-Clause
// Cost terms and the objective evaluator.
//
// Values are compared with formulas written here from the documented cost
// semantics; derivatives with finite differences of those values.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "pilqr/costs/proximity_term.hpp"
#include "pilqr/costs/tracking_cost.hpp"
#include "pilqr/game/game.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/game/trajectory.hpp"
#include "test_support.hpp"

namespace {

using pilqr::Matrix;
using pilqr::Vector;

using pilqr::kInf;
using pilqr::test::nearMatrix;
using pilqr::test::randomSpd;
using pilqr::test::randomVector;

// A full (non-diagonal) symmetric positive definite matrix.
double quadratic(const Matrix& M, const Vector& z) { return z.dot(M * z); }

// Central-difference gradient of a scalar function.
Vector gradientFd(const std::function<double(const Vector&)>& g, const Vector& z, double h = 1e-6) {
  Vector out(z.size());
  for (int c = 0; c < z.size(); ++c) {
    Vector zp = z, zm = z;
    zp(c) += h;
    zm(c) -= h;
    out(c) = (g(zp) - g(zm)) / (2.0 * h);
  }
  return out;
}

// Central-difference Jacobian of a vector function (column c = d/dz_c).
Matrix jacobianFd(const std::function<Vector(const Vector&)>& g, const Vector& z, double h = 1e-6) {
  const int rows = static_cast<int>(g(z).size());
  Matrix J(rows, z.size());
  for (int c = 0; c < z.size(); ++c) {
    Vector zp = z, zm = z;
    zp(c) += h;
    zm(c) -= h;
    J.col(c) = (g(zp) - g(zm)) / (2.0 * h);
  }
  return J;
}

// Second differences of a scalar function: H_ab ~ [g(++) - g(+-) - g(-+) + g(--)] / 4h^2.
Matrix hessianFd(const std::function<double(const Vector&)>& g, const Vector& z, double h = 1e-4) {
  const int n = static_cast<int>(z.size());
  Matrix H(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      auto at = [&](double sa, double sb) {
        Vector w = z;
        w(a) += sa * h;
        w(b) += sb * h;
        return g(w);
      };
      H(a, b) = (at(1, 1) - at(1, -1) - at(-1, 1) + at(-1, -1)) / (4.0 * h * h);
    }
  return H;
}

// ---------------------------------------------------------------------------
// TrackingCost

class TrackingCostTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(7);
    cost_.goal = randomVector(4, rng, -3, 3);
    cost_.u_ref = randomVector(2, rng);
    cost_.Q = randomSpd(4, rng, 0.5);
    cost_.R = randomSpd(2, rng, 0.5);
    cost_.Qf = randomSpd(4, rng, 0.5);
    for (int s = 0; s < 5; ++s) points_.push_back({randomVector(4, rng, -4, 4), randomVector(2, rng, -2, 2)});
    // One point sharing some coordinates with the references (zero residual entries).
    Vector x = randomVector(4, rng);
    x(1) = cost_.goal(1);
    Vector u = randomVector(2, rng);
    u(0) = cost_.u_ref(0);
    points_.push_back({x, u});
  }

  pilqr::TrackingCost cost_;
  std::vector<std::pair<Vector, Vector>> points_;
};

TEST_F(TrackingCostTest, ValuesMatchQuadraticForms) {
  ASSERT_FALSE(cost_.Q.isDiagonal());  // the off-diagonal terms must count
  for (const auto& [x, u] : points_) {
    const double stage = quadratic(cost_.Q, x - cost_.goal) + quadratic(cost_.R, u - cost_.u_ref);
    EXPECT_NEAR(cost_.stage(x, u), stage, 1e-12 * (1.0 + stage));
    const double terminal = quadratic(cost_.Qf, x - cost_.goal);
    EXPECT_NEAR(cost_.terminal(x), terminal, 1e-12 * (1.0 + terminal));
  }
  // Zero exactly at the references.
  EXPECT_EQ(cost_.stage(cost_.goal, cost_.u_ref), 0.0);
  EXPECT_EQ(cost_.terminal(cost_.goal), 0.0);
}

TEST_F(TrackingCostTest, GradientsMatchFiniteDifferencesAndAccumulate) {
  const double scale = 0.37;
  for (const auto& [x, u] : points_) {
    // Start from nonzero contents: the gradient is *added*, times scale.
    const Vector gx0 = Vector::LinSpaced(4, 1.0, 4.0), gu0 = Vector::LinSpaced(2, -1.0, 1.0);
    Vector gx = gx0, gu = gu0;
    cost_.addStageGradient(x, u, scale, gx, gu);
    const Vector gx_fd = gradientFd([&](const Vector& z) { return cost_.stage(z, u); }, x);
    const Vector gu_fd = gradientFd([&](const Vector& z) { return cost_.stage(x, z); }, u);
    EXPECT_TRUE(nearMatrix(gx - gx0, scale * gx_fd, 1e-7));
    EXPECT_TRUE(nearMatrix(gu - gu0, scale * gu_fd, 1e-7));

    Vector gt = gx0;
    cost_.addTerminalGradient(x, gt);
    const Vector gt_fd = gradientFd([&](const Vector& z) { return cost_.terminal(z); }, x);
    EXPECT_TRUE(nearMatrix(gt - gx0, gt_fd, 1e-7));
  }
}

// ---------------------------------------------------------------------------
// ProximityTerm

// Value as a function of the position difference: C(|delta|) on the first dim entries.
double proximityValue(const pilqr::ProximityTerm& cost, const Vector& delta, int dim) {
  return cost.differenceValue(delta.head(dim).norm());
}

Vector deltaWithNorm(int dim, double d, std::mt19937& rng) {
  Vector v = randomVector(dim, rng);
  return d * v / v.norm();
}

class ProximityDim : public ::testing::TestWithParam<int> {};

// With the exact Hessian (floor -inf), gradient and Hessian are the derivatives
// of C(|delta|) for every distance inside the penalty region.
TEST_P(ProximityDim, ExactDerivativesMatchFiniteDifferences) {
  const int dim = GetParam();
  const pilqr::ProximityTerm cost(2.0);
  const int cost_dim = dim;
  std::mt19937 rng(11 + dim);
  for (const double d : {0.3, 0.7, 1.0, 1.5, 1.95}) {
    for (int rep = 0; rep < 3; ++rep) {
      SCOPED_TRACE("d = " + std::to_string(d));
      const Vector delta = deltaWithNorm(dim, d, rng);
      const auto out = cost.derivatives(delta, cost_dim, -kInf);
      ASSERT_TRUE(out.active);
      EXPECT_NEAR(out.value, (d - 2.0) * (d - 2.0), 1e-12);
      auto value = [&](const Vector& z) { return proximityValue(cost, z, dim); };
      EXPECT_TRUE(nearMatrix(out.gradient.head(dim), gradientFd(value, delta), 1e-7));
      EXPECT_TRUE(nearMatrix(out.hessian.topLeftCorner(dim, dim), hessianFd(value, delta), 1e-5));
      // Entries beyond dim are unused and must stay zero.
      EXPECT_EQ(out.gradient.tail(3 - dim).norm(), 0.0);
      EXPECT_EQ(out.hessian.bottomRows(3 - dim).norm() + out.hessian.rightCols(3 - dim).norm(), 0.0);
    }
  }
}

TEST_P(ProximityDim, ZeroAtAndBeyondTheProximityDistance) {
  const int dim = GetParam();
  const pilqr::ProximityTerm cost(1.5);
  const int cost_dim = dim;
  std::mt19937 rng(3);
  for (const double d : {1.5, 1.5000001, 2.0, 10.0}) {
    const auto out = cost.derivatives(deltaWithNorm(dim, d, rng), cost_dim, -kInf);
    EXPECT_FALSE(out.active) << d;
    EXPECT_EQ(out.value, 0.0);
    EXPECT_EQ(out.gradient.norm(), 0.0);
    EXPECT_EQ(out.hessian.norm(), 0.0);
    EXPECT_EQ(cost.differenceValue(d), 0.0);
  }
  EXPECT_GT(cost.differenceValue(1.4999), 0.0);
}

// Coincident agents (crossing paths under zero controls) must not produce NaN,
// whatever the floor. The gradient magnitude is still |C'(0)| = 2 d_prox.
TEST_P(ProximityDim, FiniteAtCoincidentPositions) {
  const int dim = GetParam();
  const pilqr::ProximityTerm cost(2.0);
  const int cost_dim = dim;
  for (const double floor : {-kInf, pilqr::ProximityTerm::kDefaultCurvatureFloor}) {
    for (const double tiny : {0.0, 1e-14}) {
      Eigen::Vector3d delta = Eigen::Vector3d::Zero();
      delta(0) = tiny;
      if (dim == 3) delta(2) = -tiny;
      const auto out = cost.derivatives(delta, cost_dim, floor);
      EXPECT_TRUE(out.active);
      EXPECT_TRUE(std::isfinite(out.value));
      EXPECT_TRUE(out.gradient.allFinite()) << out.gradient.transpose();
      EXPECT_TRUE(out.hessian.allFinite()) << out.hessian;
      EXPECT_NEAR(out.gradient.norm(), 4.0, 1e-9);
      EXPECT_NEAR(out.value, 4.0, 1e-9);
    }
  }
}

// Default floor: the Hessian is 2 (n n' + max((d - dp)/d, -1) (I - n n')), so
// its smallest eigenvalue is >= -2; exact for d >= dp / 2.
TEST_P(ProximityDim, DefaultFloorClampsAcrossCurvature) {
  const int dim = GetParam();
  const double dp = 2.0;
  const pilqr::ProximityTerm cost(dp);
  const int cost_dim = dim;
  std::mt19937 rng(5);
  for (const double d : {1e-6, 0.01, 0.2, 0.6, 0.999, 1.0, 1.3, 1.9}) {
    SCOPED_TRACE("d = " + std::to_string(d));
    const Vector delta = deltaWithNorm(dim, d, rng);
    const auto clamped = cost.derivatives(delta, cost_dim);
    const Matrix H = clamped.hessian.topLeftCorner(dim, dim);
    const Vector n = delta / d;
    const double across = std::max((d - dp) / d, -1.0);
    const Matrix expected = 2.0 * (n * n.transpose() +
                                   across * (Matrix::Identity(dim, dim) - n * n.transpose()));
    EXPECT_TRUE(nearMatrix(H, expected, 1e-10));
    const double min_eig = Eigen::SelfAdjointEigenSolver<Matrix>(H).eigenvalues().minCoeff();
    EXPECT_GE(min_eig, -2.0 - 1e-12);
    if (d >= dp / 2.0) {
      EXPECT_TRUE(nearMatrix(H, cost.derivatives(delta, cost_dim, -kInf).hessian.topLeftCorner(dim, dim), 1e-12));
    }
    // The floor changes only the Hessian.
    const auto exact = cost.derivatives(delta, cost_dim, -kInf);
    EXPECT_EQ(clamped.value, exact.value);
    EXPECT_TRUE(nearMatrix(clamped.gradient, exact.gradient, 0.0));
  }
}

INSTANTIATE_TEST_SUITE_P(Dims, ProximityDim, ::testing::Values(2, 3),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return std::to_string(info.param) + "d";
                         });

// In 2D a third entry of delta (e.g. a height difference) is ignored.
TEST(ProximityTerm, TwoDimensionalIgnoresTheThirdEntry) {
  const pilqr::ProximityTerm cost(3.0);
  const int cost_dim = 2;
  const Eigen::Vector3d flat(0.6, -0.8, 0.0), lifted(0.6, -0.8, 5.0);
  const auto a = cost.derivatives(flat, cost_dim, -kInf), b = cost.derivatives(lifted, cost_dim, -kInf);
  EXPECT_TRUE(b.active);
  EXPECT_EQ(a.value, b.value);
  EXPECT_TRUE(nearMatrix(a.gradient, b.gradient, 0.0));
  EXPECT_TRUE(nearMatrix(a.hessian, b.hessian, 0.0));
}

// ---------------------------------------------------------------------------
// ObjectiveEvaluator on hand-built games.

pilqr::Agent makeAgent(const std::string& name, const std::string& dynamics, std::mt19937& rng,
                       const Vector& position) {
  pilqr::Agent a;
  a.name = name;
  a.dynamics_name = dynamics;
  a.dynamics = pilqr::makeDynamics(dynamics);
  const int nx = a.dynamics->stateDim(), nu = a.dynamics->controlDim();
  a.x0 = randomVector(nx, rng, -0.5, 0.5);
  a.x0.head(position.size()) = position;
  a.tracking.goal = randomVector(nx, rng, -3, 3);
  a.tracking.u_ref = randomVector(nu, rng, -0.5, 0.5);
  a.tracking.Q = randomSpd(nx, rng, 0.5);
  a.tracking.R = randomSpd(nu, rng, 0.5);
  a.tracking.Qf = randomSpd(nx, rng, 0.5);
  return a;
}

// Couples every pair with distinct, possibly asymmetric weights (w_first, w_second).
void coupleAllPairs(pilqr::Game& game, double d_prox, bool symmetric) {
  int c = 0;
  for (int i = 0; i < game.agentCount(); ++i)
    for (int j = i + 1; j < game.agentCount(); ++j, ++c) {
      pilqr::Coupling pc;
      pc.first = i;
      pc.second = j;
      pc.term = std::make_shared<pilqr::ProximityTerm>(d_prox);
      pc.dim = pilqr::proximityDim(*game.agents[i].dynamics, *game.agents[j].dynamics);
      pc.weight_first = 3.0 + 2.0 * c;
      pc.weight_second = symmetric ? pc.weight_first : 1.0 + 0.5 * c;
      game.couplings.push_back(pc);
    }
}

// Planar: unicycle, bicycle, double integrator, within a few metres of each other.
pilqr::Game planarGame(bool symmetric) {
  std::mt19937 rng(21);
  pilqr::Game game;
  game.name = "planar";
  game.dt = 0.1;
  game.horizon = 12;
  game.agents.push_back(makeAgent("uni", "unicycle", rng, Eigen::Vector2d(0.0, 0.0)));
  game.agents.push_back(makeAgent("bike", "bicycle", rng, Eigen::Vector2d(1.5, 0.5)));
  game.agents.push_back(makeAgent("dbl", "double_integrator", rng, Eigen::Vector2d(-0.5, 1.2)));
  coupleAllPairs(game, 6.0, symmetric);
  return game;
}

// Spatial: two quadrotors (a 3D pair) and a double integrator (2D pairs with them).
pilqr::Game spatialGame(bool symmetric) {
  std::mt19937 rng(22);
  pilqr::Game game;
  game.name = "spatial";
  game.dt = 0.05;
  game.horizon = 12;
  game.agents.push_back(makeAgent("q1", "quadrotor6d", rng, Eigen::Vector3d(0.0, 0.0, 1.0)));
  game.agents.push_back(makeAgent("q2", "quadrotor6d", rng, Eigen::Vector3d(1.0, -0.5, 2.0)));
  game.agents.push_back(makeAgent("dbl", "double_integrator", rng, Eigen::Vector2d(0.5, 1.0)));
  coupleAllPairs(game, 6.0, symmetric);
  return game;
}

// Independent formulas for the objective semantics (objective.hpp):
//   stage    dt (sum_i s_i tracking_i + sum_c w_c C_c)
//   terminal sum_i s_i terminal_i
double distance(const pilqr::Game& game, const pilqr::Coupling& c, const Vector& x) {
  const int dim = c.dim;
  return (x.segment(game.stateOffset(c.first), dim) - x.segment(game.stateOffset(c.second), dim)).norm();
}

double stageFormula(const pilqr::Game& game, const std::vector<double>& s, const std::vector<double>& w,
                    const Vector& x, const Vector& u) {
  double value = 0.0;
  for (int i = 0; i < game.agentCount(); ++i) {
    const auto& a = game.agents[i];
    const Vector ex = x.segment(game.stateOffset(i), a.dynamics->stateDim()) - a.tracking.goal;
    const Vector eu = u.segment(game.controlOffset(i), a.dynamics->controlDim()) - a.tracking.u_ref;
    value += s[i] * (quadratic(a.tracking.Q, ex) + quadratic(a.tracking.R, eu));
  }
  for (size_t c = 0; c < game.couplings.size(); ++c) {
    const double d = distance(game, game.couplings[c], x), dp = game.couplings[c].reach();
    if (d < dp) value += w[c] * (d - dp) * (d - dp);
  }
  return game.dt * value;
}

double terminalFormula(const pilqr::Game& game, const std::vector<double>& s, const Vector& x) {
  double value = 0.0;
  for (int i = 0; i < game.agentCount(); ++i) {
    const auto& a = game.agents[i];
    value += s[i] * quadratic(a.tracking.Qf, x.segment(game.stateOffset(i), a.dynamics->stateDim()) -
                                                 a.tracking.goal);
  }
  return value;
}

// Random joint points near the initial state, with every pair inside d_prox.
std::vector<std::pair<Vector, Vector>> activePoints(const pilqr::Game& game, unsigned seed, int count) {
  std::mt19937 rng(seed);
  std::vector<std::pair<Vector, Vector>> points;
  while (static_cast<int>(points.size()) < count) {
    Vector x = game.jointInitialState() + randomVector(game.stateDim(), rng, -0.4, 0.4);
    Vector u = randomVector(game.controlDim(), rng);
    bool all_active = true;
    for (const auto& c : game.couplings) {
      const double d = distance(game, c, x);
      all_active = all_active && d < c.reach() && d > 0.2;
    }
    if (all_active) points.push_back({x, u});
  }
  return points;
}

struct NamedGame {
  std::string name;
  pilqr::Game (*make)(bool symmetric);
};

class ObjectiveOnGame : public ::testing::TestWithParam<NamedGame> {
 protected:
  void SetUp() override {
    game_ = GetParam().make(/*symmetric=*/false);
    // Arbitrary objective: distinct tracking scales and pair weights.
    objective_.agent_scale = {1.3, 0.7, 2.0};
    objective_.coupling_weight = {3.0, 5.0, 0.5};
  }

  pilqr::StageDerivatives derivatives(const pilqr::ObjectiveEvaluator& e, const Vector& x,
                                      const Vector& u) const {
    pilqr::StageDerivatives d;
    d.resize(game_);
    e.stageDerivatives(0, x, u, d, -kInf);
    return d;
  }

  pilqr::Game game_;
  pilqr::Objective objective_;
};

TEST_P(ObjectiveOnGame, GameLayoutIsConsistent) {
  ASSERT_EQ(game_.couplings.size(), 3u);
  int n = 0, m = 0;
  for (int i = 0; i < game_.agentCount(); ++i) {
    EXPECT_EQ(game_.stateOffset(i), n);
    EXPECT_EQ(game_.controlOffset(i), m);
    n += game_.agents[i].dynamics->stateDim();
    m += game_.agents[i].dynamics->controlDim();
  }
  EXPECT_EQ(game_.stateDim(), n);
  EXPECT_EQ(game_.controlDim(), m);
  for (const auto& c : game_.couplings) {
    const int expected_dim = game_.agents[c.first].dynamics->positionDim() == 3 &&
                                     game_.agents[c.second].dynamics->positionDim() == 3
                                 ? 3
                                 : 2;
    EXPECT_EQ(c.dim, expected_dim);
  }
}

TEST_P(ObjectiveOnGame, StageAndTerminalMatchFormula) {
  const pilqr::ObjectiveEvaluator e(game_, objective_);
  for (const auto& [x, u] : activePoints(game_, 1, 5)) {
    const double stage = stageFormula(game_, objective_.agent_scale, objective_.coupling_weight, x, u);
    EXPECT_NEAR(e.stage(0, x, u), stage, 1e-12 * (1.0 + std::abs(stage)));
    const double terminal = terminalFormula(game_, objective_.agent_scale, x);
    EXPECT_NEAR(e.terminal(x), terminal, 1e-12 * (1.0 + std::abs(terminal)));
    for (const auto& c : game_.couplings)
      EXPECT_NEAR(pilqr::couplingDistance(game_, c, x), distance(game_, c, x), 1e-14);
  }
}

TEST_P(ObjectiveOnGame, StageGradientMatchesFiniteDifferences) {
  const pilqr::ObjectiveEvaluator e(game_, objective_);
  for (const auto& [x, u] : activePoints(game_, 2, 4)) {
    const auto d = derivatives(e, x, u);
    const Vector lx_fd = gradientFd([&](const Vector& z) { return e.stage(0, z, u); }, x);
    const Vector lu_fd = gradientFd([&](const Vector& z) { return e.stage(0, x, z); }, u);
    EXPECT_TRUE(nearMatrix(d.lx, lx_fd, 1e-7));
    EXPECT_TRUE(nearMatrix(d.lu, lu_fd, 1e-7));
    // Stored pair terms are scaled by dt * w_c (objective.hpp).
    for (size_t c = 0; c < game_.couplings.size(); ++c) {
      const auto& pc = game_.couplings[c];
      const double dist = distance(game_, pc, x);
      EXPECT_TRUE(d.couplings[c].active);
      EXPECT_NEAR(d.couplings[c].value,
                  game_.dt * objective_.coupling_weight[c] * (dist - pc.reach()) * (dist - pc.reach()),
                  1e-12);
    }
  }
}

// H_xx = tracking blocks + pair blocks (exact curvature) is the Jacobian of
// l_x; H_uu the Jacobian of l_u; and l_u does not depend on x (no cross term).
TEST_P(ObjectiveOnGame, AssembledStageHessianMatchesFiniteDifferencesOfGradient) {
  const pilqr::ObjectiveEvaluator e(game_, objective_);
  const int n = game_.stateDim(), m = game_.controlDim();
  for (const auto& [x, u] : activePoints(game_, 3, 4)) {
    Matrix hxx = Matrix::Zero(n, n), huu = Matrix::Zero(m, m);
    e.addConstantStageHessians(hxx, huu);
    e.addCouplingHessians(derivatives(e, x, u), hxx);
    const Matrix hxx_fd = jacobianFd([&](const Vector& z) { return derivatives(e, z, u).lx; }, x);
    const Matrix huu_fd = jacobianFd([&](const Vector& z) { return derivatives(e, x, z).lu; }, u);
    const Matrix hux_fd = jacobianFd([&](const Vector& z) { return derivatives(e, z, u).lu; }, x);
    EXPECT_TRUE(nearMatrix(hxx, hxx_fd, 1e-6));
    EXPECT_TRUE(nearMatrix(huu, huu_fd, 1e-6));
    EXPECT_TRUE(nearMatrix(hux_fd, Matrix::Zero(m, n), 1e-9));
    EXPECT_TRUE(nearMatrix(hxx, hxx.transpose(), 1e-14));
  }
}

// Pairs outside d_prox contribute nothing: same result as dropping their weight.
TEST_P(ObjectiveOnGame, InactivePairsContributeNothing) {
  pilqr::Game far = game_;
  for (int i = 0; i < far.agentCount(); ++i) far.agents[i].x0(0) += 50.0 * i;  // spread along x
  const pilqr::ObjectiveEvaluator e(far, objective_);
  pilqr::Objective no_pairs = objective_;
  no_pairs.coupling_weight.assign(far.couplings.size(), 0.0);
  const pilqr::ObjectiveEvaluator e0(far, no_pairs);
  const Vector x = far.jointInitialState(), u = Vector::Constant(far.controlDim(), 0.1);
  EXPECT_EQ(e.stage(0, x, u), e0.stage(0, x, u));
  pilqr::StageDerivatives d;
  d.resize(far);
  e.stageDerivatives(0, x, u, d, -kInf);
  for (const auto& c : d.couplings) EXPECT_FALSE(c.active);
  pilqr::StageDerivatives d0;
  d0.resize(far);
  e0.stageDerivatives(0, x, u, d0, -kInf);
  EXPECT_TRUE(nearMatrix(d.lx, d0.lx, 0.0));
}

TEST_P(ObjectiveOnGame, TerminalGradientAndHessianMatchFiniteDifferences) {
  const pilqr::ObjectiveEvaluator e(game_, objective_);
  const int n = game_.stateDim();
  auto gradient = [&](const Vector& z) {
    Vector g = Vector::Zero(n);
    e.terminalGradient(z, g);
    return g;
  };
  for (const auto& [x, u] : activePoints(game_, 4, 4)) {
    const Vector lx_fd = gradientFd([&](const Vector& z) { return e.terminal(z); }, x);
    EXPECT_TRUE(nearMatrix(gradient(x), lx_fd, 1e-7));
    Matrix hxx = Matrix::Zero(n, n);
    e.addTerminalHessians(x, hxx);
    EXPECT_TRUE(nearMatrix(hxx, jacobianFd(gradient, x), 1e-6));
  }
}

// J_i: agent i's own tracking cost and its own weight on each of its pairs,
// with weights deliberately asymmetric so that using the partner's weight would show.
TEST_P(ObjectiveOnGame, AgentCostUsesTheAgentsOwnWeights) {
  for (int i = 0; i < game_.agentCount(); ++i) {
    SCOPED_TRACE("agent " + std::to_string(i));
    const auto objective = pilqr::Objective::agentCost(game_, i);
    std::vector<double> s(game_.agentCount(), 0.0), w;
    s[i] = 1.0;
    for (const auto& c : game_.couplings) {
      ASSERT_FALSE(c.symmetric());
      w.push_back(c.first == i ? c.weight_first : c.second == i ? c.weight_second : 0.0);
    }
    EXPECT_EQ(objective.agent_scale, s);
    EXPECT_EQ(objective.coupling_weight, w);
    const pilqr::ObjectiveEvaluator e(game_, objective);
    for (const auto& [x, u] : activePoints(game_, 5, 3)) {
      const double stage = stageFormula(game_, s, w, x, u);
      EXPECT_NEAR(e.stage(0, x, u), stage, 1e-12 * (1.0 + stage));
      EXPECT_NEAR(e.terminal(x), terminalFormula(game_, s, x), 1e-12 * (1.0 + stage));
    }
  }
}

// P over a whole trajectory: every tracking cost once plus each pair's common weight once.
TEST_P(ObjectiveOnGame, PotentialTotalMatchesSumFormula) {
  const pilqr::Game game = GetParam().make(/*symmetric=*/true);
  const auto potential = pilqr::Objective::potential(game);
  std::vector<double> s(game.agentCount(), 1.0), w;
  for (const auto& c : game.couplings) w.push_back(c.weight_first);
  EXPECT_EQ(potential.agent_scale, s);
  EXPECT_EQ(potential.coupling_weight, w);

  std::mt19937 rng(9);
  std::vector<Vector> u;
  for (int k = 0; k < game.horizon; ++k) u.push_back(randomVector(game.controlDim(), rng, -0.5, 0.5));
  const auto x = pilqr::rollout(game, u);
  ASSERT_EQ(x.size(), u.size() + 1);
  double expected = terminalFormula(game, s, x.back());
  bool any_active = false;
  for (int k = 0; k < game.horizon; ++k) {
    expected += stageFormula(game, s, w, x[k], u[k]);
    for (const auto& c : game.couplings) any_active = any_active || distance(game, c, x[k]) < c.reach();
  }
  ASSERT_TRUE(any_active);  // the coupling terms must be exercised
  const pilqr::ObjectiveEvaluator e(game, potential);
  EXPECT_NEAR(e.total(x, u), expected, 1e-11 * (1.0 + expected));
}

INSTANTIATE_TEST_SUITE_P(Games, ObjectiveOnGame,
                         ::testing::Values(NamedGame{"planar", planarGame}, NamedGame{"spatial", spatialGame}),
                         [](const ::testing::TestParamInfo<NamedGame>& info) { return info.param.name; });

}  // namespace
