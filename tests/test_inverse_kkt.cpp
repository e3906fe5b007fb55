// SPDX-License-Identifier: BSD-3-Clause
// The inverse-KKT start (pilqr/sensitivity/inverse_kkt.hpp) on the cases the
// fit audit (tests/python/fit_audit.py) found it wrong on: a bicycle whose
// steering the recovered controls put on another branch of tan (delta + pi),
// and a game with control bounds, where it did not apply; and on games with
// binding state bounds and hard constraints, whose multipliers it solves for.
#include <gtest/gtest.h>

#include <cmath>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/sensitivity/game_fit.hpp"
#include "test_support.hpp"
#include "polished_equilibrium.hpp"

namespace pilqr {
namespace {

// The equilibrium polished to rounding.
using test::polishedEquilibrium;

// Every entry of `theta` within `relative` of the truth (relative to max(1, |truth|)).
void expectValuesNear(const Vector& theta, const Vector& truth_values, const ParameterSet& params, double relative) {
  for (int j = 0; j < params.size(); ++j)
    EXPECT_NEAR(theta(j), truth_values(j), relative * std::max(1.0, std::abs(truth_values(j)))) << params.label(j);
}

// A bicycle that steers hard at speed 1.8 m/s while it accelerates at 9.8 m/s^2: from zero controls the
// first Gauss-Newton step on its motion goes to delta = 2.29 (past the pole of tan at pi/2), and undamped
// steps then converged to 1.06 + pi, the same motion with another control cost.
TEST(InverseKkt, RecoversABicyclesSteeringOnTheBranchItDroveOn) {
  const Game game = loadScenarioString(R"(
name: hard_steer
dt: 0.1
horizon: 3
integrator: rk4
agents:
  - name: car
    dynamics: bicycle
    x0: [-7.44, 0.472, 6.2888, 1.8019]
    goal: [6.0, 0.0, 6.2888, 0.0]
    Q: [1.0, 1.0, 0.0, 1.0]
    R: [4.0, 1.0]
    Qf: [10.0, 10.0, 0.0, 10.0]
couplings: []
)");
  const std::vector<Vector> u = {Eigen::Vector2d(1.0624551, 9.8497723), Eigen::Vector2d(0.1679830, 5.3117117),
                                 Eigen::Vector2d(0.1437069, 2.3417736)};
  const Trajectory driven{rollout(game, u), u};
  const ParameterSet params(game, {"agents[car].goal[0,1]"});
  const InverseKktResult start = inverseKktStart(game, observe(game, driven), params);
  ASSERT_TRUE(start.applicable) << start.why_not;
  ASSERT_EQ(start.trajectory.u.size(), u.size());
  for (std::size_t k = 0; k < u.size(); ++k)
    for (int c = 0; c < 2; ++c) EXPECT_NEAR(start.trajectory.u[k](c), u[k](c), 1e-8) << "step " << k << " control " << c;
}

// intersection3 with acceleration limits that the braking to the goals meets: the start applies, leaves the
// clamped controls' conditions out, and is exact from complete observations.
Game bounded(Game game) {
  for (Agent& a : game.agents) {
    a.u_min = Eigen::Vector2d(-1.0, -0.6);
    a.u_max = Eigen::Vector2d(1.0, 0.6);
  }
  return game;
}

TEST(InverseKkt, ExactForAGameWithControlBounds) {
  const Game scenario = bounded(loadScenarioFile(test::scenarioPath("intersection3.yaml")));
  const ParameterSet params(scenario, {"agents[car2].goal[0,1,3]", "agents[car3].goal[0,1]", "couplings[0].weight"});
  Vector truth_values = params.values(scenario);
  truth_values << -7.2, 0.5, 0.4, 6.1, 5.0, 130.0;
  const Game truth = params.applied(scenario, truth_values);
  const Trajectory observed = polishedEquilibrium(truth);
  const EquilibriumSensitivity at_truth(truth, observed);
  ASSERT_GT(at_truth.report().clamped_controls, 0) << "the bounds do not bind: the test tests nothing";

  const InverseKktResult start = inverseKktStart(scenario, observe(truth, observed), params);
  ASSERT_TRUE(start.applicable) << start.why_not;
  EXPECT_LT(start.residual, 1e-8 * start.residual_initial);
  expectValuesNear(start.theta, truth_values, params, 1e-6);

  const FitResult fit = fitGame(scenario, observe(truth, observed), params);
  EXPECT_EQ(fit.start, "inverse_kkt");
  EXPECT_EQ(fit.status, FitStatus::kConverged) << fit.message;
  expectValuesNear(fit.theta, truth_values, params, 1e-5);
}

// The start is exact from complete observations of `truth` (whose constraints must bind: the multipliers are
// part of the start), and the fit from it ends there.
void expectExactStart(const Game& scenario, const ParameterSet& params, const Vector& truth_values) {
  const Game truth = params.applied(scenario, truth_values);
  const Trajectory observed = polishedEquilibrium(truth);
  const EquilibriumSensitivity at_truth(truth, observed);
  ASSERT_GT(at_truth.report().active_rows, 0) << "no constraint binds: the test tests nothing";

  const InverseKktResult start = inverseKktStart(scenario, observe(truth, observed), params);
  ASSERT_TRUE(start.applicable) << start.why_not;
  EXPECT_GE(start.active_rows, at_truth.report().active_rows);
  EXPECT_LT(start.residual, 1e-7 * start.residual_initial);
  expectValuesNear(start.theta, truth_values, params, 1e-5);

  const FitResult fit = fitGame(scenario, observe(truth, observed), params);
  EXPECT_EQ(fit.start, "inverse_kkt");
  EXPECT_EQ(fit.status, FitStatus::kConverged) << fit.message;
  expectValuesNear(fit.theta, truth_values, params, 1e-5);
}

// intersection3 with a speed limit that every car reaches before it brakes for its goal: the bound's rows enter with
// their multipliers. (Not the goal speeds: with the speed at its limit over most of the horizon, car2's goal speed
// moves only the limit's multipliers, and 0.82 meets the observations as well as the true 0.9.)
TEST(InverseKkt, ExactWithABindingStateBound) {
  Game scenario = bounded(loadScenarioFile(test::scenarioPath("intersection3.yaml")));
  for (Agent& a : scenario.agents) a.x_max = Eigen::Vector4d(kInf, kInf, kInf, 2.6);
  const ParameterSet params(scenario, {"agents[car1].goal[0,1]", "agents[car2].goal[0,1]", "couplings[0].weight"});
  Vector truth_values = params.values(scenario);
  truth_values << 0.6, 7.4, -7.3, 0.4, 125.0;
  expectExactStart(scenario, params, truth_values);
}

// Two cars, one of which must drive around a round obstacle on its straight path to its goal.
TEST(InverseKkt, ExactWithABindingObstacle) {
  const Game scenario = loadScenarioString(R"(
name: obstacle_pass
dt: 0.1
horizon: 40
integrator: rk4
agents:
  - name: car1
    dynamics: unicycle
    x0: [-6.0, 0.0, 0.0, 2.0]
    goal: [6.0, 0.2, 0.0, 0.0]
    Q: [1.0, 1.0, 0.0, 1.0]
    R: [1.0, 1.0]
    Qf: [10.0, 10.0, 0.0, 10.0]
  - name: car2
    dynamics: unicycle
    x0: [0.0, -6.0, 1.5708, 2.0]
    goal: [0.5, 6.0, 1.5708, 0.0]
    Q: [1.0, 1.0, 0.0, 1.0]
    R: [1.0, 1.0]
    Qf: [10.0, 10.0, 0.0, 10.0]
couplings:
  - type: proximity
    agents: all
    d_prox: 2.0
    weight: 50.0
constraints:
  - type: obstacle
    center: [-2.5, 0.1]
    radius: 1.0
    agents: [car1]
)");
  const ParameterSet params(scenario, {"agents[car1].goal[0,1,3]", "agents[car2].goal[0,1]", "couplings[0].weight"});
  Vector truth_values = params.values(scenario);
  truth_values << 5.5, -0.3, 0.5, 0.9, 6.5, 70.0;
  expectExactStart(scenario, params, truth_values);
}

}  // namespace
}  // namespace pilqr
