// SPDX-License-Identifier: BSD-3-Clause
// Derivatives of equilibria (pilqr/sensitivity/equilibrium_sensitivity.hpp)
// against central finite differences of re-solves: every shipped scenario
// (Potential iLQR, constrained Potential iLQR), a non-potential game
// (open-loop iLQGames), forward and adjoint mode; the two KKT assemblies
// against each other; and the cases with no derivative, reported as such.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/sensitivity/equilibrium_sensitivity.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

// A loss with a gradient on every state and control entry.
TrajectoryColumns testLoss(const Game& game) {
  TrajectoryColumns loss = TrajectoryColumns::zeros(game.horizon, game.stateDim(), game.controlDim(), 1);
  for (int k = 0; k <= game.horizon; ++k)
    for (int a = 0; a < game.stateDim(); ++a) loss.x[k](a, 0) = std::sin(0.3 * k + a);
  for (int k = 0; k < game.horizon; ++k)
    for (int a = 0; a < game.controlDim(); ++a) loss.u[k](a, 0) = std::cos(0.7 * k + a);
  return loss;
}

// The equilibrium of `game` near `start`: a re-solve warm-started from it,
// then polished to rounding on its first-order conditions.
Trajectory resolved(const Game& game, EquilibriumKind kind, const SensitivityOptions& options, const Trajectory& start) {
  const EquilibriumSolution s = solveEquilibrium(game, kind, SolverOptions{}, start.u);
  const EquilibriumSensitivity polished(game, s.result.trajectory, options, s.multipliers);
  EXPECT_TRUE(polished.report().usable()) << polished.report().message;
  return polished.trajectory();
}

// Checks dtau/dtheta and the adjoint gradient of testLoss against central
// differences of re-solves, entry by entry: the error is at most 1e-5 of the
// derivative's largest entry, plus 1e-9 (the differences' own noise: the
// polished solutions agree to ~1e-14, over 2h).
void checkAgainstFiniteDifferences(const Game& game, const std::vector<std::string>& paths,
                                   const SensitivityOptions& options = {}) {
  const EquilibriumKind kind = equilibriumKindOf(game, options.open_loop_game);
  const EquilibriumSolution solution = solveEquilibrium(game, kind, SolverOptions{});
  const EquilibriumSensitivity s(game, solution.result.trajectory, options, solution.multipliers);
  ASSERT_EQ(s.report().status, SensitivityStatus::kOk) << s.report().message;
  EXPECT_LT(s.report().residual, 1e-10);
  const ParameterSet params(game, paths);
  const TrajectoryColumns J = s.jacobian(params);
  const TrajectoryColumns loss = testLoss(game);
  const Vector gradient = s.lossGradient(loss, params);
  const Vector theta = params.values(game);
  const Vector lower = params.lowerBounds();
  int checked = 0;
  for (int j = 0; j < params.size(); ++j) {
    const double h = 1e-4 * (1.0 + std::abs(theta(j)));
    if (theta(j) - h < lower(j)) continue;  // a weight at zero: no central difference
    Vector plus = theta, minus = theta;
    plus(j) += h;
    minus(j) -= h;
    const Trajectory tp = resolved(params.applied(game, plus), kind, options, s.trajectory());
    const Trajectory tm = resolved(params.applied(game, minus), kind, options, s.trajectory());
    double error = 0.0, size = 0.0, fd_loss = 0.0;
    for (int k = 0; k <= game.horizon; ++k) {
      const Vector fd = (tp.x[k] - tm.x[k]) / (2.0 * h);
      error = std::max(error, (fd - J.x[k].col(j)).cwiseAbs().maxCoeff());
      size = std::max(size, fd.cwiseAbs().maxCoeff());
      fd_loss += loss.x[k].col(0).dot(fd);
    }
    for (int k = 0; k < game.horizon; ++k) {
      const Vector fd = (tp.u[k] - tm.u[k]) / (2.0 * h);
      error = std::max(error, (fd - J.u[k].col(j)).cwiseAbs().maxCoeff());
      size = std::max(size, fd.cwiseAbs().maxCoeff());
      fd_loss += loss.u[k].col(0).dot(fd);
    }
    EXPECT_LE(error, 1e-5 * size + 1e-9) << game.name << " " << params.label(j) << ": |dtau/dtheta| " << size;
    EXPECT_LE(std::abs(gradient(j) - fd_loss), 1e-5 * std::abs(fd_loss) + 1e-8)
        << game.name << " " << params.label(j) << " (adjoint)";
    ++checked;
  }
  EXPECT_GE(checked, params.size() - 4);
}

class ShippedScenarioSensitivity : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScenarioSensitivity, DerivativesMatchFiniteDifferencesOfResolves) {
  const Game game = loadScenarioFile(test::scenarioPath(GetParam()));
  const std::string last = "agents[" + std::to_string(game.agentCount() - 1) + "]";
  checkAgainstFiniteDifferences(game, {"agents[0].goal", last + ".Q", "couplings[0].weight", "couplings[0].d_prox",
                                       "agents[0].R", last + ".Qf[0]"});
}

const std::vector<std::string> kShipped = {"bottleneck4.yaml",          "intersection3.yaml",
                                           "intersection3_limits.yaml", "left_turn_pedestrian.yaml",
                                           "mixed_crossing.yaml",       "onramp_merge.yaml",
                                           "quad_diagonal.yaml",        "quad_swap.yaml",
                                           "quad_swap_obstacle.yaml",   "roundabout6.yaml",
                                           "roundabout_entry.yaml"};
INSTANTIATE_TEST_SUITE_P(Scenarios, ShippedScenarioSensitivity, ::testing::ValuesIn(kShipped));

TEST(Sensitivity, EveryShippedScenarioIsChecked) {
  std::set<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(PILQR_SCENARIO_DIR))
    if (entry.path().extension() == ".yaml") files.insert(entry.path().filename().string());
  EXPECT_EQ(files, std::set<std::string>(kShipped.begin(), kShipped.end()));
}

// Lane terms' parameters, a speed trend among them: two cars on parallel lanes.
TEST(Sensitivity, LaneTermParametersMatchFiniteDifferencesOfResolves) {
  const Game game = loadScenarioString(R"(
dt: 0.1
horizon: 20
agents:
  - {name: a, dynamics: unicycle, x0: [0, 0.3, 0, 2], goal: [0, 0, 0, 0], Q: [0, 0, 0, 0], R: [1, 1], Qf: [0, 0, 0, 0],
     costs: [{type: lane, centre: [[-10, 0], [40, 0]], nominal_speed: 3, speed_trend: -0.5, offset: 0.2}]}
  - {name: b, dynamics: bicycle, x0: [3, 3.2, 0, 2.5], goal: [0, 0, 0, 0], Q: [0, 0, 0, 0], R: [1, 1], Qf: [0, 0, 0, 0],
     costs: [{type: lane, centre: [[-10, 3], [40, 3]], nominal_speed: 2.5, speed_trend: 0.8, weight_speed: 2}]}
couplings:
  - {type: proximity, agents: [a, b], d_prox: 4.0, weight: 20}
)",
                                       "lanes.yaml");
  checkAgainstFiniteDifferences(game, {"agents[a].costs[0].nominal_speed", "agents[a].costs[0].speed_trend",
                                       "agents[a].costs[0].offset", "agents[b].costs[0].speed_trend",
                                       "agents[b].costs[0].weight_speed"});
}

TEST(Sensitivity, ConstrainedScenariosHoldActiveRowsAndClampedControls) {
  for (const std::string name : {"bottleneck4.yaml", "intersection3_limits.yaml", "quad_swap_obstacle.yaml"}) {
    const Game game = loadScenarioFile(test::scenarioPath(name));
    const EquilibriumSolution solution = solveEquilibrium(game, EquilibriumKind::kConstrainedPotential, SolverOptions{});
    const EquilibriumSensitivity s(game, solution.result.trajectory, {}, solution.multipliers);
    EXPECT_EQ(s.report().kind, EquilibriumKind::kConstrainedPotential);
    EXPECT_GT(s.report().active_rows, 0) << name;
    EXPECT_GT(s.report().clamped_controls, 0) << name;
    // The polished multipliers of the active rows are positive; the rows hold to rounding.
    const ConstraintSet set(game);
    const auto mu = s.multipliers();
    for (int k = 1; k <= game.horizon; ++k)
      for (int r = 0; r < set.rowCount(); ++r) {
        EXPECT_GE(mu[k - 1](r), 0.0);
        EXPECT_LE(set.value(r, k, s.trajectory().x[k]), 1e-10) << name << " knot " << k << " row " << r;
      }
  }
}

TEST(Sensitivity, NonPotentialGameByTheStackedConditions) {
  const Game game = loadScenarioFile(test::dataPath("asymmetric_merge3.yaml"));
  checkAgainstFiniteDifferences(game, {"agents[0].goal", "couplings[0].weight.car", "couplings[0].weight.truck",
                                       "couplings[0].d_prox", "agents[2].Q", "agents[1].u_ref"});
}

// The players' stacked conditions (sparse LU) and the potential's Riccati
// pass are two assemblies of one derivative on a potential game.
TEST(Sensitivity, StackedGameConditionsAgreeWithThePotentialsRiccatiPass) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  const EquilibriumSolution solution = solveEquilibrium(game, EquilibriumKind::kPotential, SolverOptions{});
  const EquilibriumSensitivity potential(game, solution.result.trajectory);
  SensitivityOptions as_game;
  as_game.open_loop_game = true;
  const EquilibriumSensitivity players(game, solution.result.trajectory, as_game);
  EXPECT_EQ(players.report().kind, EquilibriumKind::kOpenLoopGame);
  ASSERT_EQ(players.report().status, SensitivityStatus::kOk) << players.report().message;
  const ParameterSet params(game, {"agents[car1].goal", "couplings[0].weight", "couplings[0].d_prox", "agents[car3].R"});
  const TrajectoryColumns a = potential.jacobian(params), b = players.jacobian(params);
  for (int j = 0; j < params.size(); ++j) {
    const double size = a.maxAbs(j);
    for (int k = 0; k <= game.horizon; ++k) EXPECT_LE((a.x[k].col(j) - b.x[k].col(j)).cwiseAbs().maxCoeff(), 1e-8 * (1 + size));
    for (int k = 0; k < game.horizon; ++k) EXPECT_LE((a.u[k].col(j) - b.u[k].col(j)).cwiseAbs().maxCoeff(), 1e-8 * (1 + size));
  }
  const TrajectoryColumns loss = testLoss(game);
  EXPECT_LE((potential.lossGradient(loss, params) - players.lossGradient(loss, params)).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(Sensitivity, PolishingReachesTheRootFromASolversAnswer) {
  const Game game = loadScenarioFile(test::scenarioPath("roundabout6.yaml"));
  const EquilibriumSolution solution = solveEquilibrium(game, EquilibriumKind::kPotential, SolverOptions{});
  const EquilibriumSensitivity s(game, solution.result.trajectory);
  EXPECT_GT(s.report().residual_initial, 1e-9);  // a solver stops well before rounding
  EXPECT_LT(s.report().residual, 1e-10);
  EXPECT_GE(s.report().newton_iterations, 1);
  EXPECT_GT(s.report().condition, 1.0);
  EXPECT_TRUE(std::isfinite(s.report().condition));
  // The polished point is the solver's, moved by about the solver's error.
  for (int k = 0; k <= game.horizon; ++k)
    EXPECT_LT((s.trajectory().x[k] - solution.result.trajectory.x[k]).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Sensitivity, ATrajectoryThatIsNoEquilibriumIsReported) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  SensitivityOptions options;
  options.polish = false;
  const EquilibriumSensitivity s(game, Trajectory::zeros(game), options);
  EXPECT_EQ(s.report().status, SensitivityStatus::kNotStationary);
  EXPECT_NE(s.report().message.find("not an equilibrium"), std::string::npos);
  EXPECT_THROW(s.jacobian(ParameterSet(game, {"couplings[0].weight"})), std::logic_error);
}

// Two agents side by side inside d_prox, each held in x by a stiff weight
// and barely in y: the symmetric point is stationary, but moving apart
// sideways lowers the proximity cost faster than the weak y weight raises
// the tracking cost, so it is a saddle of the potential.
TEST(Sensitivity, ASaddlePointHasNoDerivative) {
  Game game;
  game.name = "saddle";
  game.dt = 0.1;
  game.horizon = 20;
  for (double side : {-0.5, 0.5}) {
    Agent a;
    a.name = side < 0 ? "left" : "right";
    a.dynamics_name = "double_integrator";
    a.dynamics = makeDynamics("double_integrator", {});
    a.x0 = Vector::Zero(4);
    a.x0(0) = side;
    a.tracking.goal = a.x0;
    a.tracking.u_ref = Vector::Zero(2);
    a.tracking.Q = Eigen::Vector4d(100.0, 1e-3, 1.0, 1.0).asDiagonal();
    a.tracking.R = Matrix::Identity(2, 2) * 0.01;
    a.tracking.Qf = a.tracking.Q;
    game.agents.push_back(a);
  }
  game.couplings.push_back(proximityCoupling(0, 1, 2.0, 400.0, 400.0));
  SolverOptions options;
  options.max_saddle_escapes = 0;  // stay on the symmetric stationary point
  const EquilibriumSolution solution = solveEquilibrium(game, EquilibriumKind::kPotential, options);
  for (const auto& x : solution.result.trajectory.x) ASSERT_EQ(x(1), 0.0);  // symmetric: no y motion
  const EquilibriumSensitivity s(game, solution.result.trajectory);
  EXPECT_EQ(s.report().status, SensitivityStatus::kDegenerate) << s.report().message;
  EXPECT_NE(s.report().message.find("not positive definite"), std::string::npos) << s.report().message;
  EXPECT_FALSE(s.report().usable());
}

// A half-plane placed exactly where the unconstrained solution touches it:
// active with a zero multiplier, where the derivative is one-sided.
TEST(Sensitivity, AConstraintActiveWithAZeroMultiplierIsWeaklyActive) {
  Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  const EquilibriumSolution free = solveEquilibrium(game, EquilibriumKind::kPotential, SolverOptions{});
  const EquilibriumSensitivity polished(game, free.result.trajectory);
  double reach = -kInf;
  for (const auto& x : polished.trajectory().x) reach = std::max(reach, x(0));  // car1's largest px
  // -px >= -reach
  game.constraints.push_back(
      makeConstraint(game, "halfplane", TermArguments().with("normal", Eigen::Vector2d(-1.0, 0.0)).with("offset", -reach),
                     {0}));
  const EquilibriumSensitivity s(game, polished.trajectory());
  EXPECT_EQ(s.report().kind, EquilibriumKind::kConstrainedPotential);
  EXPECT_EQ(s.report().status, SensitivityStatus::kWeaklyActive) << s.report().message;
  EXPECT_GE(s.report().weakly_active, 1);
  EXPECT_NE(s.report().message.find("halfplane"), std::string::npos) << s.report().message;
  EXPECT_TRUE(s.report().usable());
}

TEST(Sensitivity, RefusesATrajectoryOfAnotherHorizon) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  Trajectory t = Trajectory::zeros(game);
  t.u.pop_back();
  EXPECT_THROW(EquilibriumSensitivity(game, t), std::invalid_argument);
}

}  // namespace
}  // namespace pilqr
