// SPDX-License-Identifier: BSD-3-Clause
// Theorem 2, numerically: in a game whose pair weights are symmetric, every
// agent's cost differs from the potential by a term that does not depend on
// that agent's own state or control, so J_i - P is constant in (x_i, u_i).
// Plus the potential check on (a)symmetric games, and Potential iLQR's descent
// on a crossing scenario.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "pilqr/game/game.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/game/trajectory.hpp"
#include "test_support.hpp"

namespace {

using pilqr::Matrix;
using pilqr::Vector;

// Four agents with mixed dynamics, all within a few metres, every pair coupled
// with its own (symmetric) weight and a d_prox large enough to be active.
pilqr::Game mixedGame() {
  std::mt19937 rng(99);
  pilqr::Game game;
  game.name = "mixed";
  game.dt = 0.1;
  game.horizon = 20;
  game.integrator = pilqr::Integrator::kRk4;
  const std::vector<std::pair<std::string, std::string>> roster = {
      {"ada", "unicycle"}, {"bob", "bicycle"}, {"cy", "double_integrator"}, {"dee", "unicycle"}};
  const std::vector<Eigen::Vector2d> positions = {{0.0, 0.0}, {1.5, 0.3}, {-0.4, 1.4}, {0.8, -1.1}};
  for (size_t i = 0; i < roster.size(); ++i) {
    pilqr::Agent a;
    a.name = roster[i].first;
    a.dynamics_name = roster[i].second;
    a.dynamics = pilqr::makeDynamics(a.dynamics_name);
    const int nx = a.dynamics->stateDim(), nu = a.dynamics->controlDim();
    a.x0 = pilqr::test::randomVector(nx, rng, -0.5, 0.5);
    a.x0.head<2>() = positions[i];
    a.tracking.goal = pilqr::test::randomVector(nx, rng, -4.0, 4.0);
    a.tracking.u_ref = pilqr::test::randomVector(nu, rng, -0.3, 0.3);
    a.tracking.Q = pilqr::test::randomSpd(nx, rng, 0.3);
    a.tracking.R = pilqr::test::randomSpd(nu, rng, 0.3);
    a.tracking.Qf = pilqr::test::randomSpd(nx, rng, 0.3);
    game.agents.push_back(a);
  }
  int c = 0;
  for (int i = 0; i < game.agentCount(); ++i)
    for (int j = i + 1; j < game.agentCount(); ++j, ++c) {
      pilqr::Coupling pc;
      pc.first = i;
      pc.second = j;
      pc.term = std::make_shared<pilqr::ProximityTerm>(5.0);
      pc.dim = pilqr::proximityDim(*game.agents[i].dynamics, *game.agents[j].dynamics);
      pc.weight_first = pc.weight_second = 2.0 + 1.5 * c;
      game.couplings.push_back(pc);
    }
  return game;
}

bool allPairsActive(const pilqr::Game& game, const Vector& x) {
  for (const auto& c : game.couplings)
    if (!(pilqr::couplingDistance(game, c, x) < c.reach())) return false;
  return true;
}

// Joint point near the initial state with every pair inside d_prox.
std::pair<Vector, Vector> activePoint(const pilqr::Game& game, std::mt19937& rng) {
  for (;;) {
    Vector x = game.jointInitialState() + pilqr::test::randomVector(game.stateDim(), rng, -0.5, 0.5);
    if (allPairsActive(game, x)) return {x, pilqr::test::randomVector(game.controlDim(), rng, -1.0, 1.0)};
  }
}

// Adds a random offset to one agent's block of a joint vector.
void perturbAgent(Vector& joint, int offset, int size, std::mt19937& rng, double radius) {
  joint.segment(offset, size) += pilqr::test::randomVector(size, rng, -radius, radius);
}

double relTol(double a, double b) { return 1e-9 * (1.0 + std::abs(a) + std::abs(b)); }

class PotentialIdentity : public ::testing::Test {
 protected:
  void SetUp() override {
    game_ = mixedGame();
    ASSERT_TRUE(pilqr::checkPotential(game_).is_potential);
  }
  pilqr::ObjectiveEvaluator potential() const {
    return pilqr::ObjectiveEvaluator(game_, pilqr::Objective::potential(game_));
  }
  pilqr::ObjectiveEvaluator agentCost(int i) const {
    return pilqr::ObjectiveEvaluator(game_, pilqr::Objective::agentCost(game_, i));
  }
  pilqr::Game game_;
};

// Stage and terminal level: L_i - p is unchanged by agent i's own (x_i, u_i) ...
TEST_F(PotentialIdentity, StageDifferenceIndependentOfOwnStateAndControl) {
  const auto P = potential();
  std::mt19937 rng(1);
  for (int i = 0; i < game_.agentCount(); ++i) {
    SCOPED_TRACE("agent " + game_.agents[i].name);
    const auto Li = agentCost(i);
    const int ox = game_.stateOffset(i), nx = game_.agents[i].dynamics->stateDim();
    const int ou = game_.controlOffset(i), nu = game_.agents[i].dynamics->controlDim();
    for (int point = 0; point < 5; ++point) {
      const auto [x, u] = activePoint(game_, rng);
      const double stage_gap = Li.stage(0, x, u) - P.stage(0, x, u);
      const double terminal_gap = Li.terminal(x) - P.terminal(x);
      for (int trial = 0; trial < 5; ++trial) {
        Vector x2 = x, u2 = u;
        perturbAgent(x2, ox, nx, rng, 0.8);
        perturbAgent(u2, ou, nu, rng, 2.0);
        EXPECT_TRUE(allPairsActive(game_, x2));  // the pair terms stay in play
        // The perturbation really moves both objectives (otherwise the check is vacuous).
        EXPECT_GT(std::abs(P.stage(0, x2, u2) - P.stage(0, x, u)), 1e-6);
        const double stage_gap2 = Li.stage(0, x2, u2) - P.stage(0, x2, u2);
        EXPECT_NEAR(stage_gap2, stage_gap, relTol(Li.stage(0, x2, u2), P.stage(0, x2, u2)));
        const double terminal_gap2 = Li.terminal(x2) - P.terminal(x2);
        EXPECT_NEAR(terminal_gap2, terminal_gap, relTol(Li.terminal(x2), P.terminal(x2)));
      }
    }
  }
}

// ... but it does depend on the other agents (it is their tracking cost and
// the pairs not involving i), so the identity above is not trivially true.
TEST_F(PotentialIdentity, StageDifferenceDependsOnOtherAgents) {
  const auto P = potential();
  std::mt19937 rng(2);
  for (int i = 0; i < game_.agentCount(); ++i) {
    const auto Li = agentCost(i);
    for (int j = 0; j < game_.agentCount(); ++j) {
      if (j == i) continue;
      SCOPED_TRACE("agent " + game_.agents[i].name + ", moving " + game_.agents[j].name);
      const auto [x, u] = activePoint(game_, rng);
      Vector x2 = x;
      perturbAgent(x2, game_.stateOffset(j), game_.agents[j].dynamics->stateDim(), rng, 0.8);
      const double before = Li.stage(0, x, u) - P.stage(0, x, u), after = Li.stage(0, x2, u) - P.stage(0, x2, u);
      EXPECT_GT(std::abs(after - before), 1e-4);
      const double t_before = Li.terminal(x) - P.terminal(x), t_after = Li.terminal(x2) - P.terminal(x2);
      EXPECT_GT(std::abs(t_after - t_before), 1e-4);
    }
  }
}

// Asymmetric weights break the identity: the control experiment for the test above.
TEST_F(PotentialIdentity, AsymmetricWeightsBreakTheIdentity) {
  pilqr::Game game = game_;
  game.couplings[0].weight_second *= 3.0;  // pair (ada, bob)
  const pilqr::ObjectiveEvaluator P(game, pilqr::Objective::potential(game));
  const pilqr::ObjectiveEvaluator L0(game, pilqr::Objective::agentCost(game, 0));
  std::mt19937 rng(3);
  const auto [x, u] = activePoint(game, rng);
  Vector x2 = x;
  x2(game.stateOffset(0)) += 0.3;  // move ada along x: changes her distance to bob
  ASSERT_TRUE(allPairsActive(game, x2));
  const double before = L0.stage(0, x, u) - P.stage(0, x, u), after = L0.stage(0, x2, u) - P.stage(0, x2, u);
  EXPECT_GT(std::abs(after - before), 1e-6);
}

// Trajectory level: J_i(u_i', u_-i) - P(u_i', u_-i) is constant over u_i'.
TEST_F(PotentialIdentity, TrajectoryDifferenceIndependentOfOwnControls) {
  const auto P = potential();
  std::mt19937 rng(4);
  std::vector<Vector> base;
  for (int k = 0; k < game_.horizon; ++k) base.push_back(pilqr::test::randomVector(game_.controlDim(), rng, -0.5, 0.5));
  for (int i = 0; i < game_.agentCount(); ++i) {
    SCOPED_TRACE("agent " + game_.agents[i].name);
    const auto Ji = agentCost(i);
    const int ou = game_.controlOffset(i), nu = game_.agents[i].dynamics->controlDim();
    const auto x = pilqr::rollout(game_, base);
    int active_steps = 0;
    for (int k = 0; k < game_.horizon; ++k) active_steps += allPairsActive(game_, x[k]) ? 1 : 0;
    ASSERT_GT(active_steps, game_.horizon / 2);  // the pair terms are in play along the trajectory
    const double gap = Ji.total(x, base) - P.total(x, base);
    for (int trial = 0; trial < 5; ++trial) {
      auto u = base;
      for (auto& uk : u) perturbAgent(uk, ou, nu, rng, 1.0);
      const auto x2 = pilqr::rollout(game_, u);
      // Only agent i's trajectory moved (decoupled dynamics).
      for (int j = 0; j < game_.agentCount(); ++j) {
        if (j == i) continue;
        const int oj = game_.stateOffset(j), nj = game_.agents[j].dynamics->stateDim();
        EXPECT_EQ((x2.back().segment(oj, nj) - x.back().segment(oj, nj)).norm(), 0.0);
      }
      const double j2 = Ji.total(x2, u), p2 = P.total(x2, u);
      EXPECT_GT(std::abs(j2 - Ji.total(x, base)), 1e-6);
      EXPECT_NEAR(j2 - p2, gap, relTol(j2, p2));
    }
  }
}

// ---------------------------------------------------------------------------
// checkPotential

TEST(CheckPotential, SymmetricGameIsPotential) {
  const auto game = mixedGame();
  const auto check = pilqr::checkPotential(game);
  EXPECT_TRUE(check.is_potential);
  EXPECT_TRUE(check.violations.empty());
  EXPECT_NO_THROW(pilqr::PotentialIlqr{game});
}

TEST(CheckPotential, AsymmetricPairIsReportedByName) {
  auto game = mixedGame();
  // Find the (bob, dee) pair and make it asymmetric.
  const auto it = std::find_if(game.couplings.begin(), game.couplings.end(),
                               [](const pilqr::Coupling& c) { return c.first == 1 && c.second == 3; });
  ASSERT_NE(it, game.couplings.end());
  it->weight_second = it->weight_first + 1.0;
  const auto check = pilqr::checkPotential(game);
  EXPECT_FALSE(check.is_potential);
  ASSERT_EQ(check.violations.size(), 1u);
  const std::string& line = check.violations.front();
  EXPECT_NE(line.find("bob"), std::string::npos) << line;
  EXPECT_NE(line.find("dee"), std::string::npos) << line;
  // Only the offending pair is named.
  EXPECT_EQ(line.find("ada"), std::string::npos) << line;
  EXPECT_THROW(pilqr::PotentialIlqr{game}, std::invalid_argument);
}

// ---------------------------------------------------------------------------
// Descent on a crossing: two unicycles that would meet at the origin at
// t = 4 s under zero controls.

pilqr::Agent crossingAgent(const std::string& name, double px, double py, double heading, double gx,
                           double gy) {
  pilqr::Agent a;
  a.name = name;
  a.dynamics_name = "unicycle";
  a.dynamics = pilqr::makeDynamics("unicycle");
  a.x0 = Eigen::Vector4d(px, py, heading, 2.0);
  a.tracking.goal = Eigen::Vector4d(gx, gy, heading, 2.0);
  a.tracking.u_ref = Vector::Zero(2);
  a.tracking.Q = Eigen::Vector4d(1.0, 1.0, 0.0, 1.0).asDiagonal();
  a.tracking.R = Eigen::Vector2d(1.0, 1.0).asDiagonal();
  a.tracking.Qf = Eigen::Vector4d(10.0, 10.0, 0.0, 10.0).asDiagonal();
  return a;
}

constexpr double kCrossingProx = 2.4;

pilqr::Game crossingGame() {
  pilqr::Game game;
  game.name = "crossing";
  game.dt = 0.1;
  game.horizon = 50;
  game.integrator = pilqr::Integrator::kRk4;
  const double pi = std::numbers::pi;
  game.agents.push_back(crossingAgent("north", 0.0, -8.0, pi / 2.0, 0.0, 8.0));
  game.agents.push_back(crossingAgent("west", 8.0, 0.0, pi, -8.0, 0.0));
  pilqr::Coupling pc;
  pc.first = 0;
  pc.second = 1;
  pc.term = std::make_shared<pilqr::ProximityTerm>(kCrossingProx);
  pc.dim = 2;
  pc.weight_first = pc.weight_second = 100.0;
  game.couplings.push_back(pc);
  return game;
}

// Central-difference gradient of P(u) = total(rollout(u), u) over all K joint controls.
double potentialGradientNorm(const pilqr::Game& game, const std::vector<Vector>& u) {
  const pilqr::ObjectiveEvaluator P(game, pilqr::Objective::potential(game));
  auto cost = [&](const std::vector<Vector>& v) { return P.total(pilqr::rollout(game, v), v); };
  double sq = 0.0;
  for (size_t k = 0; k < u.size(); ++k)
    for (int j = 0; j < u[k].size(); ++j) {
      const double h = 1e-6;
      auto up = u, um = u;
      up[k](j) += h;
      um[k](j) -= h;
      const double g = (cost(up) - cost(um)) / (2.0 * h);
      sq += g * g;
    }
  return std::sqrt(sq);
}

// Minimum separation to demand at the solution. Measured: ~2.17 m (d_prox = 2.4;
// the penalty is soft, so a small intrusion is the price of staying on the
// tracks). Without the coupling the solution passes at ~0.25 m and with a
// tenfold smaller weight at ~1.40 m, so 2.0 m checks that the weight-100
// penalty really acts while leaving margin for platform rounding.
constexpr double kMinDistanceBound = 2.0;

TEST(PotentialIlqrDescent, CrossingScenarioIsCollisionFreeAndMonotone) {
  const auto game = crossingGame();
  // Precondition: under zero controls the agents do meet (distance ~0 at k = 40).
  const auto zero = pilqr::Trajectory::zeros(game);
  ASSERT_LT(pilqr::minPairDistance(game, zero.x), 1e-9);

  pilqr::PotentialIlqr solver(game);  // default options, as a scenario file would use
  const auto& result = solver.solve();
  EXPECT_EQ(result.status, pilqr::SolverStatus::kConverged) << pilqr::statusName(result.status);

  // The log starts at the zero-control rollout; accepted iterations never raise the cost.
  const pilqr::ObjectiveEvaluator P(game, pilqr::Objective::potential(game));
  ASSERT_FALSE(result.log.empty());
  EXPECT_NEAR(result.log.front().cost, P.total(zero.x, zero.u), 1e-9 * result.log.front().cost);
  double last = result.log.front().cost;
  int accepted = 0;
  for (size_t e = 1; e < result.log.size(); ++e) {
    if (result.log[e].step_size <= 0.0) continue;
    ++accepted;
    EXPECT_LE(result.log[e].cost, last) << "log entry " << e;
    last = result.log[e].cost;
  }
  EXPECT_GT(accepted, 1);
  EXPECT_LT(result.cost, 0.5 * result.log.front().cost);

  // Everything finite; the returned cost is the potential of the returned trajectory.
  ASSERT_EQ(result.trajectory.x.size(), static_cast<size_t>(game.horizon + 1));
  ASSERT_EQ(result.trajectory.u.size(), static_cast<size_t>(game.horizon));
  for (const auto& x : result.trajectory.x) EXPECT_TRUE(x.allFinite());
  for (const auto& u : result.trajectory.u) EXPECT_TRUE(u.allFinite());
  EXPECT_TRUE(std::isfinite(result.cost));
  EXPECT_NEAR(result.cost, P.total(result.trajectory.x, result.trajectory.u), 1e-9 * result.cost);

  // The returned states are the rollout of the returned controls.
  const auto x = pilqr::rollout(game, result.trajectory.u);
  double state_error = 0.0;
  for (size_t k = 0; k < x.size(); ++k)
    state_error = std::max(state_error, (x[k] - result.trajectory.x[k]).cwiseAbs().maxCoeff());
  EXPECT_LT(state_error, 1e-9);

  // "Converged" means (nearly) stationary, to the accuracy the tolerance
  // asks for: the gradient of P in the controls has shrunk by four orders of
  // magnitude from the zero-control start (observed: 5e2 -> ~1e-2), and
  // polishing with a much tighter tolerance gains less than 10 x tolerance x |P|.
  const double start_gradient = potentialGradientNorm(game, zero.u);
  EXPECT_LT(potentialGradientNorm(game, result.trajectory.u), 1e-4 * start_gradient);
  const double converged_cost = result.cost;
  const std::vector<Vector> converged_u = result.trajectory.u;
  pilqr::SolverOptions tight;
  tight.tolerance = 1e-12;
  pilqr::PotentialIlqr polisher(game, tight);
  const auto& polished = polisher.solve(converged_u);
  EXPECT_LE(polished.cost, converged_cost);
  EXPECT_LT(converged_cost - polished.cost, 10.0 * pilqr::SolverOptions{}.tolerance * converged_cost);

  // The agents are kept apart.
  const double min_distance = pilqr::minPairDistance(game, result.trajectory.x);
  EXPECT_GT(min_distance, kMinDistanceBound) << "min distance " << min_distance;
}

}  // namespace
