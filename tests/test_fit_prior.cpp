// SPDX-License-Identifier: BSD-3-Clause
// The regularized fit (FitOptions::prior, docs/inverse.md "A prior"): a
// Gaussian prior keeps what the observations cannot tell at its prior and
// splits what they see only in sum by the prior's widths, while an entry the
// observations determine (and that has no prior) is recovered exactly; the
// report's two parts of the objective; the default widths; bad priors.
#include <gtest/gtest.h>

#include <cmath>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/sensitivity/game_fit.hpp"
#include "polished_equilibrium.hpp"

namespace pilqr {
namespace {

// One car on a straight lane with two lane terms: their lateral pulls (equal
// weights) add up to one towards the mean of their offsets, so the
// observations see only the offsets' sum. The goal's heading is weighed by
// nothing (Q and Qf are 0): not seen at all.
Game twoLaneTerms(double nominal_speed, double offset1, double offset2) {
  const auto n = [](double v) { return std::to_string(v); };
  return loadScenarioString(R"(
dt: 0.1
horizon: 25
agents:
  - {name: a, dynamics: unicycle, x0: [0, 0, 0, 3], goal: [0, 0, 0, 0], Q: [0, 0, 0, 0], R: [1, 1], Qf: [0, 0, 0, 0],
     costs: [{type: lane, centre: [[-10, 0], [80, 0]], nominal_speed: )" + n(nominal_speed) +
                                ", offset: " + n(offset1) + R"(, weight_speed: 1, weight_lateral: 1},
             {type: lane, centre: [[-10, 0], [80, 0]], nominal_speed: 3, offset: )" + n(offset2) +
                                R"(, weight_speed: 0, weight_lateral: 1, weight_heading: 0}]}
)",
                            "two_lane_terms.yaml");
}

using test::polishedEquilibrium;

const std::vector<std::string> kPaths = {"agents[a].costs[0].nominal_speed", "agents[a].costs[0].offset",
                                         "agents[a].costs[1].offset", "agents[a].goal[2]"};

TEST(FitPrior, KeepsTheUnseenAtItsPriorSplitsTheConfoundedAndRecoversTheRest) {
  // Truth: speed 4 (not 3), offsets summing to -0.8 (the scenario's: 0).
  const Game scenario = twoLaneTerms(3.0, 0.0, 0.0), truth = twoLaneTerms(4.0, -0.3, -0.5);
  const ParameterSet params(scenario, kPaths);
  const ObservationSet obs = observe(truth, polishedEquilibrium(truth));
  FitOptions options;
  options.inverse_kkt_start = false;
  FitPrior prior;
  prior.noise = 1e-3;  // noise-free observations: the data outweigh the prior wherever they speak
  // No prior on the speed; offsets' widths 0.5 and 1; the goal's heading 0.2.
  prior.width = Eigen::Vector4d(INFINITY, 0.5, 1.0, 0.2);
  options.prior = prior;
  const FitResult fit = fitGame(scenario, obs, params, options);
  ASSERT_EQ(fit.status, FitStatus::kConverged) << fit.message;
  ASSERT_TRUE(fit.has_prior);
  // The speed, seen and without a prior: exactly.
  EXPECT_NEAR(fit.theta(0), 4.0, 1e-6);
  // The offsets: their sum as observed; the split that the prior finds most
  // likely, each moving in proportion to its variance (0.25 : 1): -0.16, -0.64.
  EXPECT_NEAR(fit.theta(1) + fit.theta(2), -0.8, 1e-5);
  EXPECT_NEAR(fit.theta(1), -0.8 * 0.25 / 1.25, 1e-4);
  EXPECT_NEAR(fit.theta(2), -0.8 * 1.0 / 1.25, 1e-4);
  EXPECT_LT(fit.rms, 1e-5);
  // The goal's heading: unseen, at its prior, with the prior's width as its deviation.
  EXPECT_FALSE(fit.identifiable[3]);
  EXPECT_EQ(fit.theta(3), 0.0);
  EXPECT_NEAR(fit.standard_deviation(3), 0.2, 1e-9);
  // The confounded pair's posterior is tied by the prior, not undetermined: finite, strongly anti-correlated.
  EXPECT_TRUE(std::isfinite(fit.standard_deviation(1)) && std::isfinite(fit.standard_deviation(2)));
  EXPECT_LT(fit.covariance(1, 2) / (fit.standard_deviation(1) * fit.standard_deviation(2)), -0.99);
  // The objective's parts: the prior's is 1/2 sigma^2 sum z^2 of the entries with a prior.
  double z2 = 0.0;
  for (int j = 1; j < 4; ++j) z2 += std::pow((fit.theta(j) - fit.theta_initial(j)) / prior.width(j), 2);
  EXPECT_NEAR(fit.prior_cost, 0.5 * prior.noise * prior.noise * z2, 1e-12);
  EXPECT_NEAR(fit.observation_cost, 0.5 * fit.rms * fit.rms * fit.observations, 1e-12);
  EXPECT_EQ(fit.prior_mean, params.values(scenario));
}

TEST(FitPrior, WithoutThePriorTheSplitIsLeftToTheStart) {
  // The same observations without a prior: the sum is met too, but the
  // covariance says the split is not determined (J'J is singular up to
  // rounding, whose sign differs between machines).
  const Game scenario = twoLaneTerms(3.0, 0.0, 0.0), truth = twoLaneTerms(4.0, -0.3, -0.5);
  const ParameterSet params(scenario, {kPaths[0], kPaths[1], kPaths[2]});
  FitOptions options;
  options.inverse_kkt_start = false;
  options.noise = 1e-3;
  const FitResult fit = fitGame(scenario, observe(truth, polishedEquilibrium(truth)), params, options);
  EXPECT_FALSE(fit.has_prior);
  EXPECT_NEAR(fit.theta(0), 4.0, 1e-5);
  EXPECT_NEAR(fit.theta(1) + fit.theta(2), -0.8, 1e-4);
  EXPECT_GT(fit.standard_deviation(1), 100.0 * 0.5);  // far wider than the prior above
  EXPECT_GT(fit.standard_deviation(2), 100.0 * 1.0);
  EXPECT_TRUE(std::isfinite(fit.standard_deviation(0)));  // the speed is seen on its own
}

TEST(FitPrior, AShortNoisyObservationCannotDriveAnOffsetAway) {
  // The first 0.5 s of positions, with +-5 cm of noise: the plain fit follows
  // the noise with the offset; the prior (width 0.5 m) holds it nearer.
  const Game scenario = twoLaneTerms(3.0, 0.0, 0.0), truth = twoLaneTerms(3.5, -0.4, -0.4);
  const ParameterSet params(scenario, {kPaths[0], kPaths[1]});
  ObservationSet obs = observe(truth, polishedEquilibrium(truth), {}, {0, 1, 2, 3, 4, 5}, true);
  for (std::size_t i = 0; i < obs.items.size(); ++i) obs.items[i].value(1) += i % 2 ? 0.05 : -0.05;
  FitOptions options;
  options.inverse_kkt_start = false;
  const FitResult plain = fitGame(scenario, obs, params, options);
  FitPrior prior;
  prior.noise = 0.05;
  options.prior = prior;
  const FitResult fit = fitGame(scenario, obs, params, options);
  ASSERT_NE(fit.status, FitStatus::kFailed) << fit.message;
  ASSERT_NE(plain.status, FitStatus::kFailed) << plain.message;
  EXPECT_LT(std::abs(fit.theta(1) + 0.4), std::abs(plain.theta(1) + 0.4));
}

TEST(FitPrior, DefaultWidthsFollowEachEntrysScaleAndLowerBound) {
  const Game game = loadScenarioString(R"(
dt: 0.1
horizon: 5
agents:
  - {name: a, dynamics: unicycle, x0: [0, 0, 0, 3], goal: [0, 0, 0, 0], Q: [0, 0, 0, 0], R: [1, 1],
     costs: [{type: lane, centre: [[-10, 0], [80, 0]], nominal_speed: 10, offset: 0, weight_speed: 0.2,
              weight_lateral: 3},
             {type: lane, centre: [[-10, 0], [80, 0]], nominal_speed: 10, speed_trend: -8}]}
)",
                                       "widths.yaml");
  const ParameterSet params(game, {"agents[a].costs[0].nominal_speed", "agents[a].costs[0].offset",
                                   "agents[a].costs[0].weight_speed", "agents[a].costs[0].weight_lateral",
                                   "agents[a].costs[0].speed_trend", "agents[a].costs[1].speed_trend"});
  const Vector w = defaultPriorWidths(game, params);
  EXPECT_DOUBLE_EQ(w(0), 5.0);  // half of 10 m/s
  EXPECT_DOUBLE_EQ(w(1), 0.5);  // half of the unit scale
  EXPECT_DOUBLE_EQ(w(2), 0.2);  // no wider than the distance to the lower bound 0
  EXPECT_DOUBLE_EQ(w(3), 1.5);
  EXPECT_DOUBLE_EQ(w(4), 3.0);  // an acceleration's scale is 6 m/s^2, not 1
  EXPECT_DOUBLE_EQ(w(5), 4.0);  // half of |-8| m/s^2
}

TEST(FitPrior, RefusesABadPrior) {
  const Game game = twoLaneTerms(3.0, 0.0, 0.0);
  const ParameterSet params(game, {kPaths[0], kPaths[1]});
  const ObservationSet obs = observe(game, polishedEquilibrium(game));
  FitOptions options;
  FitPrior prior;
  prior.width = Eigen::Vector2d(1.0, 0.0);
  options.prior = prior;
  EXPECT_THROW(fitGame(game, obs, params, options), std::invalid_argument);
  options.prior->width = Eigen::Vector3d(1.0, 1.0, 1.0);
  EXPECT_THROW(fitGame(game, obs, params, options), std::invalid_argument);
  options.prior->width = Vector();
  options.prior->noise = 0.0;
  EXPECT_THROW(fitGame(game, obs, params, options), std::invalid_argument);
}

}  // namespace
}  // namespace pilqr
