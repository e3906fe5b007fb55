// SPDX-License-Identifier: BSD-3-Clause
// Fitting game parameters to observed equilibria (pilqr/sensitivity/game_fit.hpp):
// unseen games whose goals, goal speeds, weights differ from the scenario's,
// their equilibria observed completely, partially, with noise; the
// inverse-KKT start; a non-potential and a constrained game; the reported
// uncertainty against the actual error.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/sensitivity/game_fit.hpp"
#include "test_support.hpp"
#include "polished_equilibrium.hpp"

namespace pilqr {
namespace {

using test::intersection;

// The scenario with other goals (position and speed) and coupling weight.
Game unseenIntersection() {
  Game truth = intersection();
  setParameterValue(truth, resolveParameter(truth, "agents[car1].goal"), Eigen::Vector4d(0.8, 7.0, 1.5708, 0.5));
  setParameterValue(truth, resolveParameter(truth, "agents[car2].goal"), Eigen::Vector4d(-7.0, 0.6, 3.1416, 0.8));
  setParameterValue(truth, resolveParameter(truth, "agents[car3].goal"), Eigen::Vector4d(6.0, 5.2, 0.7854, 0.3));
  setParameterValue(truth, resolveParameter(truth, "couplings[0].weight"), Vector::Constant(1, 140.0));
  return truth;
}

// The equilibrium polished to rounding (a solver's answer is ~1e-5 off).
using test::polishedEquilibrium;

const std::vector<std::string> kGoalsAndWeight = {"agents[car1].goal", "agents[car2].goal", "agents[car3].goal",
                                                  "couplings[0].weight"};

TEST(GameFit, RecoversGoalsSpeedsAndWeightFromCompleteObservations) {
  const Game scenario = intersection(), truth = unseenIntersection();
  const ParameterSet params(scenario, kGoalsAndWeight);
  const ObservationSet obs = observe(truth, polishedEquilibrium(truth));
  ASSERT_TRUE(obs.complete(scenario));
  const FitResult fit = fitGame(scenario, obs, params);
  ASSERT_EQ(fit.status, FitStatus::kConverged) << fit.message;
  EXPECT_EQ(fit.start, "inverse_kkt");
  EXPECT_LT(fit.rms, 1e-6);
  EXPECT_GT(fit.rms_initial, 0.5);
  const Vector expected = params.values(truth);
  for (int j = 0; j < params.size(); ++j) {
    if (!fit.identifiable[j]) continue;
    EXPECT_NEAR(fit.theta(j), expected(j), 1e-5 * std::max(1.0, std::abs(expected(j)))) << fit.labels[j];
    EXPECT_LT(fit.standard_deviation(j), 1e-4 * std::max(1.0, std::abs(expected(j)))) << fit.labels[j];
  }
  // The headings' goals carry no weight (Q and Qf are 0 there): not determined, kept.
  for (int j : {2, 6, 10}) {
    EXPECT_FALSE(fit.identifiable[j]) << fit.labels[j];
    EXPECT_EQ(fit.theta(j), fit.theta_initial(j));
    EXPECT_TRUE(std::isinf(fit.standard_deviation(j)));
  }
  EXPECT_EQ(fit.game.couplings[0].weight_first, fit.theta(12));
  EXPECT_LE(fit.solves, 3);
}

// Two cars on parallel lanes; a lane term's weight starting at its lower
// bound (0) and the lateral offset a driver keeps are fitted: the fit and its
// derivatives must stay inside the term's range (TermParameter::lower).
TEST(GameFit, LaneTermWeightFromItsLowerBoundAndOffset) {
  auto scenario = [](double weight_speed, double offset) {
    const std::string lane = "weight_speed: " + std::to_string(weight_speed) + ", offset: " + std::to_string(offset);
    return loadScenarioString(R"(
dt: 0.1
horizon: 20
agents:
  - {name: a, dynamics: unicycle, x0: [0, 0.3, 0, 2], goal: [0, 0, 0, 0], Q: [0, 0, 0, 0], R: [1, 1], Qf: [0, 0, 0, 0],
     costs: [{type: lane, centre: [[-10, 0], [40, 0]], nominal_speed: 3, )" + lane + R"(}]}
  - {name: b, dynamics: unicycle, x0: [3, 3.2, 0, 2.5], goal: [0, 0, 0, 0], Q: [0, 0, 0, 0], R: [1, 1], Qf: [0, 0, 0, 0],
     costs: [{type: lane, centre: [[-10, 3], [40, 3]], nominal_speed: 2.5}]}
couplings:
  - {type: proximity, agents: [a, b], d_prox: 4.0, weight: 20}
)",
                              "lanes.yaml");
  };
  const Game start = scenario(0.0, 0.0), truth = scenario(2.0, -0.4);
  const ParameterSet params(start, {"agents[a].costs[0].weight_speed", "agents[a].costs[0].offset"});
  const FitResult fit = fitGame(start, observe(truth, polishedEquilibrium(truth)), params);
  ASSERT_EQ(fit.status, FitStatus::kConverged) << fit.message;
  EXPECT_NEAR(fit.theta(0), 2.0, 1e-4);
  EXPECT_NEAR(fit.theta(1), -0.4, 1e-5);
}

// A driver braking over the whole horizon (a platoon slowing down): the lane
// term's speed and its trend are both seen in the positions alone.
TEST(GameFit, RecoversALaneTermsSpeedTrendFromPositions) {
  auto scenario = [](double nominal_speed, double trend) {
    return loadScenarioString(R"(
dt: 0.1
horizon: 30
agents:
  - {name: a, dynamics: bicycle, x0: [0, 0.2, 0, 12], goal: [0, 0, 0, 0], Q: [0, 0, 0, 0], R: [1, 1], Qf: [0, 0, 0, 0],
     costs: [{type: lane, centre: [[-10, 0], [80, 0]], weight_speed: 4, nominal_speed: )" +
                                  std::to_string(nominal_speed) + ", speed_trend: " + std::to_string(trend) + R"(}]}
)",
                              "braking.yaml");
  };
  const Game start = scenario(12.0, 0.0), truth = scenario(11.0, -3.0);
  const ParameterSet params(start, {"agents[a].costs[0].nominal_speed", "agents[a].costs[0].speed_trend"});
  const ObservationSet positions = observe(truth, polishedEquilibrium(truth), {}, {}, true);
  const FitResult fit = fitGame(start, positions, params);
  ASSERT_EQ(fit.status, FitStatus::kConverged) << fit.message;
  EXPECT_NEAR(fit.theta(0), 11.0, 1e-4);
  EXPECT_NEAR(fit.theta(1), -3.0, 1e-4);
}

TEST(GameFit, InverseKktStartIsExactForCompleteObservations) {
  const Game scenario = intersection(), truth = unseenIntersection();
  const ParameterSet params(scenario, kGoalsAndWeight);
  const InverseKktResult start = inverseKktStart(scenario, observe(truth, polishedEquilibrium(truth)), params);
  ASSERT_TRUE(start.applicable);
  EXPECT_EQ(start.rank, 10);  // 13 entries, 3 heading goals without weight
  EXPECT_LT(start.residual, 1e-8 * start.residual_initial);
  const Vector expected = params.values(truth);
  for (int j = 0; j < params.size(); ++j) EXPECT_NEAR(start.theta(j), expected(j), 1e-6 * std::max(1.0, std::abs(expected(j))));
}

// Fitting every weight of the potential leaves its scale free: the start's
// minimum-norm solution is the truth's direction scaled to the scenario's values.
TEST(GameFit, InverseKktNormalizesAScaleFreeFit) {
  const Game scenario = intersection();
  Game truth = scenario;
  std::vector<std::string> paths = {"couplings[0].weight"};
  for (const std::string agent : {"car1", "car2", "car3"})
    for (const std::string field : {".Q[0,1,3]", ".R", ".Qf[0,1,3]"}) paths.push_back("agents[" + agent + "]" + field);
  const ParameterSet params(scenario, paths);
  Vector theta = params.values(scenario);
  for (int j = 0; j < theta.size(); ++j) theta(j) *= 1.0 + 0.3 * std::sin(1.7 * j);
  params.apply(truth, theta);
  const InverseKktResult start = inverseKktStart(scenario, observe(truth, polishedEquilibrium(truth)), params);
  ASSERT_TRUE(start.applicable);
  EXPECT_EQ(start.rank, params.size() - 1);  // every direction but the scale
  const double cosine = start.theta.dot(theta) / (start.theta.norm() * theta.norm());
  EXPECT_GT(cosine, 1.0 - 1e-10);
  EXPECT_LT(start.residual, 1e-8 * start.residual_initial);
}

TEST(GameFit, RecoversFromThePositionsAtHalfTheKnots) {
  const Game scenario = intersection(), truth = unseenIntersection();
  const ParameterSet params(scenario, {"agents[car1].goal[0,1,3]", "agents[car2].goal[0,1,3]",
                                       "agents[car3].goal[0,1,3]", "couplings[0].weight"});
  std::vector<int> knots;
  for (int k = 0; k <= scenario.horizon; k += 2) knots.push_back(k);
  const ObservationSet obs = observe(truth, polishedEquilibrium(truth), {}, knots, true);
  EXPECT_FALSE(obs.complete(scenario));
  const FitResult fit = fitGame(scenario, obs, params);
  ASSERT_EQ(fit.status, FitStatus::kConverged) << fit.message;
  EXPECT_TRUE(fit.inverse_kkt.reconstructed);
  EXPECT_LT(fit.rms, 1e-6);
  const Vector expected = params.values(truth);
  for (int j = 0; j < params.size(); ++j)
    EXPECT_NEAR(fit.theta(j), expected(j), 1e-4 * std::max(1.0, std::abs(expected(j)))) << fit.labels[j];
}

// Two of three agents observed: the third's goal is not fitted; its
// behaviour follows from the game.
TEST(GameFit, RecoversTheObservedAgentsGoals) {
  const Game scenario = intersection();
  const ParameterSet params(scenario, {"agents[car1].goal[0,1]", "agents[car2].goal[0,1]"});
  Game truth = scenario;
  params.apply(truth, Eigen::Vector4d(0.4, 7.5, -7.5, 0.3));
  const ObservationSet obs = observe(truth, polishedEquilibrium(truth), {0, 1}, {}, true);
  const FitResult fit = fitGame(scenario, obs, params);
  ASSERT_EQ(fit.status, FitStatus::kConverged) << fit.message;
  EXPECT_LT(fit.rms, 1e-6);
  const Vector expected = params.values(truth);
  for (int j = 0; j < params.size(); ++j) EXPECT_NEAR(fit.theta(j), expected(j), 1e-4) << fit.labels[j];
}

// With 0.1 m noise on half the knots' positions, the error of every entry is
// within three of its reported standard deviations, and the goals' positions within 0.3 m.
TEST(GameFit, NoisyPartialObservationsWithinTheirUncertainty) {
  const Game scenario = intersection(), truth = unseenIntersection();
  const ParameterSet params(scenario, {"agents[car1].goal[0,1,3]", "agents[car2].goal[0,1,3]",
                                       "agents[car3].goal[0,1,3]", "couplings[0].weight"});
  std::vector<int> knots;
  for (int k = 0; k <= scenario.horizon; k += 2) knots.push_back(k);
  ObservationSet obs = observe(truth, polishedEquilibrium(truth), {}, knots, true);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (auto& o : obs.items)
    for (int e = 0; e < o.value.size(); ++e) o.value(e) += noise(rng);
  const FitResult fit = fitGame(scenario, obs, params);
  ASSERT_EQ(fit.status, FitStatus::kConverged) << fit.message;
  EXPECT_NEAR(fit.sigma, 0.1, 0.02);  // the residual's estimate of the noise
  EXPECT_NEAR(fit.rms, 0.1, 0.02);
  const Vector expected = params.values(truth);
  for (int j = 0; j < params.size(); ++j) {
    ASSERT_TRUE(fit.identifiable[j]) << fit.labels[j];
    EXPECT_LE(std::abs(fit.theta(j) - expected(j)), 3.0 * fit.standard_deviation(j)) << fit.labels[j];
  }
  for (int j : {0, 1, 3, 4, 6, 7}) EXPECT_NEAR(fit.theta(j), expected(j), 0.3) << fit.labels[j];
  EXPECT_FALSE(fit.far_from_observations) << fit.message;  // the fit is at the noise
  EXPECT_EQ(fit.starts, 1);
}

// A model that cannot follow the observations: the goals differ from the truth's, and only the coupling weight
// may change. Every start ends far from the observations (more than twice the rms of the reconstruction, which
// passes at the noise), and the fit says so instead of reporting a weight with a small deviation as the answer.
TEST(GameFit, SaysWhenItEndsFarFromTheObservations) {
  const Game scenario = intersection(), truth = unseenIntersection();
  const ParameterSet params(scenario, {"couplings[0].weight"});
  std::vector<int> knots;
  for (int k = 0; k <= scenario.horizon; k += 2) knots.push_back(k);
  ObservationSet obs = observe(truth, polishedEquilibrium(truth), {}, knots, true);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (auto& o : obs.items)
    for (int e = 0; e < o.value.size(); ++e) o.value(e) += noise(rng);
  const FitResult fit = fitGame(scenario, obs, params);
  ASSERT_NE(fit.status, FitStatus::kFailed) << fit.message;
  EXPECT_LT(fit.inverse_kkt.reconstruction_rms, 0.1);
  EXPECT_GT(fit.rms, 2.0 * fit.inverse_kkt.reconstruction_rms);
  EXPECT_TRUE(fit.far_from_observations);
  EXPECT_GE(fit.starts, 2);  // tried from the other start (and the observed branch) first
  EXPECT_NE(fit.message.find("farther from the observations"), std::string::npos) << fit.message;
}

TEST(GameFit, OneAgentsWeightOfANonPotentialGame) {
  const Game scenario = loadScenarioFile(test::dataPath("asymmetric_merge3.yaml"));
  const ParameterSet params(scenario, {"couplings[0].weight.car", "agents[truck].goal[1]"});
  Game truth = scenario;
  params.apply(truth, Eigen::Vector2d(70.0, 0.6));
  const FitResult fit = fitGame(scenario, observe(truth, polishedEquilibrium(truth)), params);
  ASSERT_EQ(fit.status, FitStatus::kConverged) << fit.message;
  EXPECT_EQ(fit.sensitivity.kind, EquilibriumKind::kOpenLoopGame);
  EXPECT_NEAR(fit.theta(0), 70.0, 0.01);
  EXPECT_NEAR(fit.theta(1), 0.6, 1e-4);
}

// intersection3_limits (speed limits, a hard separation) observed by its positions: the inverse-KKT start
// reconstructs the trajectory and takes the constraints active along it with unknown multipliers.
TEST(GameFit, ConstrainedGameFromPositions) {
  const Game scenario = loadScenarioFile(test::scenarioPath("intersection3_limits.yaml"));
  const ParameterSet params(scenario, {"agents[car2].goal[0,1]", "agents[car3].Q[3]"});
  Game truth = scenario;
  params.apply(truth, Eigen::Vector3d(-7.5, 0.3, 1.3));
  const FitResult fit = fitGame(scenario, observe(truth, polishedEquilibrium(truth), {}, {}, true), params);
  ASSERT_EQ(fit.status, FitStatus::kConverged) << fit.message;
  EXPECT_EQ(fit.sensitivity.kind, EquilibriumKind::kConstrainedPotential);
  EXPECT_GT(fit.sensitivity.active_rows, 0);  // derivatives through the active constraints
  EXPECT_TRUE(fit.inverse_kkt.applicable) << fit.inverse_kkt.why_not;
  EXPECT_TRUE(fit.inverse_kkt.reconstructed);
  EXPECT_GT(fit.inverse_kkt.active_rows, 0);
  EXPECT_LT(fit.rms, 1e-6);
  EXPECT_NEAR(fit.theta(0), -7.5, 1e-4);
  EXPECT_NEAR(fit.theta(1), 0.3, 1e-4);
  EXPECT_NEAR(fit.theta(2), 1.3, 1e-4);
}

TEST(GameFit, RefusesBadInput) {
  const Game scenario = intersection();
  const ObservationSet obs = observe(scenario, Trajectory::zeros(scenario));
  EXPECT_THROW(fitGame(scenario, obs, ParameterSet()), std::invalid_argument);
  ObservationSet outside = obs;
  outside.items.front().knot = scenario.horizon + 1;
  EXPECT_THROW(fitGame(scenario, outside, ParameterSet(scenario, {"couplings[0].weight"})), std::invalid_argument);
  EXPECT_THROW(fitGame(scenario, ObservationSet{}, ParameterSet(scenario, {"couplings[0].weight"})),
               std::invalid_argument);
}

}  // namespace
}  // namespace pilqr
