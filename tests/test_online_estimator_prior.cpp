// SPDX-License-Identifier: BSD-3-Clause
// The online estimator's prior (OnlineEstimationPrior, docs/inverse.md
// "Online estimation"): while the window fills, the refits start at the prior
// instead of jumping where a few states' least squares lands; once the window
// is full the prior is gone and the estimate reaches the truth as without it.
// Also the options' checks and the `pilqr mpc` flags that set the prior.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/sensitivity/online_estimation_settings.hpp"
#include "pilqr/sensitivity/online_estimator.hpp"
#include "pilqr/sensitivity/parameter_path.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

namespace fs = std::filesystem;

Game priorIntersection() { return loadScenarioFile(test::scenarioPath("intersection3.yaml")); }

// car2's and car3's true goals differ from the scenario's by up to 1 m (docs/inverse.md's example).
Game priorHiddenTruth() {
  Game truth = priorIntersection();
  setParameterValue(truth, resolveParameter(truth, "agents[car2].goal[0,1]"), Eigen::Vector2d(-7.0, 0.6));
  setParameterValue(truth, resolveParameter(truth, "agents[car3].goal[0,1]"), Eigen::Vector2d(6.0, 5.2));
  return truth;
}

// car1 plans and estimates where car2 and car3 are going; they act by the truth.
MpcRun runPriorEstimation(std::optional<OnlineEstimationPrior> prior) {
  MpcOptions o;
  o.plan_horizon = 10;
  o.record_plans = false;
  o.truth = priorHiddenTruth();
  o.ego = {0};
  OnlineEstimationOptions e;
  e.parameters = {"agents[car2].goal[0,1]", "agents[car3].goal[0,1]"};
  e.observed_agents = {1, 2};
  e.prior = std::move(prior);
  o.estimation = e;
  return runClosedLoop(priorIntersection(), o);
}

double largestEstimateError(const MpcRun& run, std::size_t replan) {
  return (run.estimates.at(replan) - run.estimate_truth).cwiseAbs().maxCoeff();
}

// The replans whose update refitted (the window long enough), in order.
std::vector<std::size_t> refittedReplans(const MpcRun& run) {
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < run.estimation_ran.size(); ++k)
    if (run.estimation_ran[k]) out.push_back(k);
  return out;
}

TEST(OnlineEstimatorPrior, TheFirstRefitsStartAtThePriorInsteadOfJumping) {
  const MpcRun plain = runPriorEstimation(std::nullopt);
  const MpcRun prior = runPriorEstimation(OnlineEstimationPrior{});
  const double start = largestEstimateError(plain, 0);  // the scenario's values: 1 m off (car2's goal x)
  ASSERT_NEAR(start, 1.0, 1e-12);
  const auto plain_refits = refittedReplans(plain), prior_refits = refittedReplans(prior);
  ASSERT_GE(plain_refits.size(), 5u);
  ASSERT_GE(prior_refits.size(), 5u);
  // Without the prior the first refit lands 2.6 m off, farther than the start (the measured jump).
  EXPECT_GT(largestEstimateError(plain, plain_refits[0]), 1.5 * start);
  // With it none of the first five goes farther from the truth than the start was.
  for (int r = 0; r < 5; ++r) EXPECT_LT(largestEstimateError(prior, prior_refits[r]), start) << "refit " << r;
}

TEST(OnlineEstimatorPrior, OnceTheWindowIsFullThePriorLeavesNoBias) {
  // Centred on the scenario's values or on the previous estimate: the final
  // estimate is the truth's, as without a prior (a prior kept at full weight
  // would hold car2's goal y 0.1 m short of it).
  for (const OnlinePriorMean mean : {OnlinePriorMean::kScenario, OnlinePriorMean::kPrevious}) {
    OnlineEstimationPrior prior;
    prior.mean = mean;
    const MpcRun run = runPriorEstimation(prior);
    ASSERT_FALSE(run.estimates.empty());
    const Vector last = run.estimates.back();
    EXPECT_LT((last - run.estimate_truth).cwiseAbs().maxCoeff(), 1e-4) << last.transpose();
    for (bool reached : run.reached_goal) EXPECT_TRUE(reached);
  }
}

TEST(OnlineEstimatorPrior, ATightPriorHoldsTheScenariosValuesWhileTheWindowFills) {
  // Widths of 1 mm on car2's goal: the refits before the window is full hold
  // it at the prior mean (within the fraction of a width the data can pull);
  // an infinite width is no prior on that entry (car3's goal).
  const double inf = std::numeric_limits<double>::infinity();
  OnlineEstimationPrior prior;
  prior.width = Eigen::Vector4d(1e-3, 1e-3, inf, inf);
  const MpcRun run = runPriorEstimation(prior);
  const Vector scenario = Eigen::Vector4d(-8.0, 0.0, 5.66, 5.66);
  const auto refits = refittedReplans(run);
  ASSERT_GE(refits.size(), 6u);
  double free_entries_moved = 0.0;
  for (int r = 0; r < 6; ++r) {
    const Vector e = run.estimates.at(refits[r]);
    EXPECT_LT((e.head<2>() - scenario.head<2>()).cwiseAbs().maxCoeff(), 1e-2) << "refit " << r << ": " << e.transpose();
    free_entries_moved = std::max(free_entries_moved, (e.tail<2>() - scenario.tail<2>()).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(free_entries_moved, 0.1);  // car3's goal, without a prior, is refitted from the first window
}

// The options every front end builds from its settings: the widths and noise
// it gives, the defaults it does not, and errors under the front end's names.
TEST(OnlineEstimatorPrior, SettingsBuildTheOptionsAndNameTheFrontEndsSettings) {
  const Game game = priorIntersection();
  OnlineEstimationSettings s;
  s.estimate = {"agents[car2].goal[0,1]", "agents[car3].goal[0]"};
  s.observed_agents = {1, 2};
  s.window = 2;
  s.prior = "previous";
  s.prior_widths = {"agents[car2].goal[0,1]=0.3,inf"};
  s.noise = 2.0;
  const OnlineEstimationOptions o = onlineEstimationOptions(game, s, SolverOptions{});
  EXPECT_EQ(o.parameters, s.estimate);
  EXPECT_EQ(o.observed_agents, s.observed_agents);
  EXPECT_EQ(o.window, 2);
  EXPECT_EQ(o.min_window, 2);  // at most the window
  ASSERT_TRUE(o.prior.has_value());
  EXPECT_EQ(o.prior->mean, OnlinePriorMean::kPrevious);
  EXPECT_DOUBLE_EQ(o.prior->noise, 2.0);
  ASSERT_EQ(o.prior->width.size(), 3);
  EXPECT_DOUBLE_EQ(o.prior->width(0), 0.3);
  EXPECT_TRUE(std::isinf(o.prior->width(1)));
  EXPECT_DOUBLE_EQ(o.prior->width(2), 0.5 * std::max(1.0, std::abs(game.agents[2].tracking.goal(0))));  // default
  const auto refusal = [&](OnlineEstimationSettings bad, const OnlineEstimationSettingNames& names) {
    try {
      onlineEstimationOptions(game, bad, SolverOptions{}, names);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const OnlineEstimationSettingNames ros{"estimate", "estimate_prior", "estimate_prior_width", "estimate_noise"};
  OnlineEstimationSettings none = s;
  none.prior = "none";
  EXPECT_EQ(refusal(none, {}), "--estimate-prior-width and --estimate-noise need a prior (not --estimate-prior none)");
  EXPECT_EQ(refusal(none, ros), "estimate_prior_width and estimate_noise need a prior (not estimate_prior none)");
  none.prior_widths.clear();
  none.noise.reset();
  EXPECT_FALSE(onlineEstimationOptions(game, none, SolverOptions{}).prior.has_value());
  OnlineEstimationSettings unknown = s;
  unknown.estimate = {"agents[car9].goal"};
  EXPECT_EQ(refusal(unknown, ros).rfind("estimate agents[car9].goal", 0), 0u) << refusal(unknown, ros);
  OnlineEstimationSettings mean = s;
  mean.prior = "last";
  EXPECT_EQ(refusal(mean, ros), "estimate_prior: the prior's mean is 'scenario' or 'previous', not 'last'");
}

TEST(OnlineEstimatorPrior, RefusesBadPriorOptions) {
  const Game game = priorIntersection();
  OnlineEstimationOptions e;
  e.parameters = {"agents[car2].goal[0,1]"};
  e.prior = OnlineEstimationPrior{};
  e.prior->width = Eigen::Vector3d(1.0, 1.0, 1.0);
  EXPECT_THROW(OnlineEstimator(game, e), std::invalid_argument);  // 3 widths for 2 entries
  e.prior->width = Eigen::Vector2d(1.0, 0.0);
  try {
    OnlineEstimator estimator(game, e);
    ADD_FAILURE() << "a zero width was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("agents[car2].goal[1]"), std::string::npos) << error.what();
  }
  e.prior->width = Vector();
  e.prior->noise = 0.0;
  EXPECT_THROW(OnlineEstimator(game, e), std::invalid_argument);
  EXPECT_EQ(onlinePriorMeanFromName("previous"), OnlinePriorMean::kPrevious);
  EXPECT_THROW(onlinePriorMeanFromName("posterior"), std::invalid_argument);
}

class OnlineEstimatorPriorCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pilqr_online_prior_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
  const std::string run_ = "mpc " + test::scenarioPath("intersection3.yaml") +
                           " --estimate agents[car2].goal[0,1] --estimate agents[car3].goal[0,1] --ego car1"
                           " --true-param agents[car2].goal[0,1]=-7,0.6 --true-param agents[car3].goal[0,1]=6,5.2"
                           " --no-plans -q";
};

TEST_F(OnlineEstimatorPriorCli, TheFlagsSetThePrior) {
  // A 1 mm prior on car2's goal (none on car3's) holds car2's estimate at the
  // scenario's while the window fills; without a prior it moves from the first refit.
  const auto tight = test::runCli(run_ + " --estimate-prior-width agents[car2].goal[0,1]=1e-3" +
                                  " --estimate-prior-width agents[car3].goal[0,1]=inf -o " + path("tight.json"));
  ASSERT_EQ(tight.exit_code, 0) << tight.output;
  const auto none = test::runCli(run_ + " --estimate-prior none -o " + path("none.json"));
  ASSERT_EQ(none.exit_code, 0) << none.output;
  const auto tight_estimates = test::readJson(path("tight.json")).at("estimation").at("estimates");
  const auto none_estimates = test::readJson(path("none.json")).at("estimation").at("estimates");
  for (int k = 2; k < 7; ++k) {
    EXPECT_NEAR(tight_estimates.at(k).at(0).get<double>(), -8.0, 1e-2) << k;
    EXPECT_GT(std::abs(none_estimates.at(k).at(0).get<double>() + 8.0), 0.5) << k;
  }
}

TEST_F(OnlineEstimatorPriorCli, BadPriorFlagsNameTheFlag) {
  const std::string mpc = "mpc " + test::scenarioPath("intersection3.yaml");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {run_ + " --estimate-prior posterior", "--estimate-prior"},
      {run_ + " --estimate-prior-width agents[car9].goal=1", "is not one of the --estimate paths"},
      {run_ + " --estimate-prior-width agents[car2].goal[0,1]=1,2,3", "give one width or 2"},
      {run_ + " --estimate-prior-width agents[car2].goal[0,1]=-1", "a width must be positive"},
      {run_ + " --estimate-noise 0", "--estimate-noise"},
      {run_ + " --estimate-prior none --estimate-noise 2", "need a prior"},
      {mpc + " --estimate-prior previous", "are for --estimate"},
  };
  for (const auto& [arguments, message] : cases) {
    const auto run = test::runCli(arguments + " -o " + path("bad.json"));
    EXPECT_EQ(run.exit_code, 2) << arguments << "\n" << run.output;
    EXPECT_NE(run.output.find(message), std::string::npos) << arguments << "\n" << run.output;
  }
}

}  // namespace
}  // namespace pilqr
