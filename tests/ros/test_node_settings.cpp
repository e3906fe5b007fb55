// SPDX-License-Identifier: BSD-3-Clause
// pilqr_ros's estimation settings (ros/node_settings.hpp) without a master:
// the flags and `_name:=value` arguments reach the planner's estimation
// options as pilqr mpc's --estimate-prior* and --estimate-noise do, and a bad
// value ends the process with exit code 2 naming the setting. (The checks
// that need the parameter server's settings run in tests/ros/test_ros_node.py.)
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "node_settings.hpp"
#include "pilqr/io/scenario_loader.hpp"

namespace pilqr::ros_adapter {
namespace {

const char* const kGoal = "agents[car2].goal[0,1]";

CommandLine nodeSettingsLine(std::vector<std::string> args) {
  args.insert(args.begin(), "pilqr_ros");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return parseCommandLine(static_cast<int>(argv.size()), argv.data());
}

Settings nodeSettingsOf(const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"--observe", "car2", "--estimate", kGoal};
  args.insert(args.end(), extra.begin(), extra.end());
  return settingsFromCommandLine(nodeSettingsLine(args));
}

const Game& nodeSettingsGame() {
  static const Game game = loadScenarioFile(std::string(PILQR_SCENARIO_DIR) + "/intersection3.yaml");
  return game;
}

TEST(NodeSettings, EstimationPriorDefaultsAsPilqrMpc) {
  const Settings s = nodeSettingsOf({});
  EXPECT_EQ(s.estimate_prior, "scenario");
  const OnlineEstimationOptions e = estimationOptions(nodeSettingsGame(), s, SolverOptions{});
  ASSERT_TRUE(e.prior);
  EXPECT_EQ(e.prior->mean, OnlinePriorMean::kScenario);
  EXPECT_EQ(e.prior->noise, OnlineEstimationPrior{}.noise);
  const Vector defaults = defaultPriorWidths(nodeSettingsGame(), ParameterSet(nodeSettingsGame(), {kGoal}));
  EXPECT_TRUE(e.prior->width.isApprox(defaults));
  EXPECT_EQ(e.observed_agents, std::vector<int>{1});
}

TEST(NodeSettings, EstimationPriorFlagsReachThePlannerOptions) {
  const Settings s = nodeSettingsOf({"--estimate-prior", "previous", "--estimate-prior-width",
                                     std::string(kGoal) + "=0.5,inf", "--estimate-noise", "0.3"});
  const OnlineEstimationOptions e = estimationOptions(nodeSettingsGame(), s, SolverOptions{});
  ASSERT_TRUE(e.prior);
  EXPECT_EQ(e.prior->mean, OnlinePriorMean::kPrevious);
  EXPECT_EQ(e.prior->noise, 0.3);
  ASSERT_EQ(e.prior->width.size(), 2);
  EXPECT_EQ(e.prior->width(0), 0.5);
  EXPECT_TRUE(std::isinf(e.prior->width(1)));
}

TEST(NodeSettings, PrivateParametersGiveTheListAndFlagsWin) {
  // A parameter holds the whole list, ';'-separated (a width list has commas).
  const Settings s = nodeSettingsOf({"_estimate_prior_width:=" + std::string(kGoal) + "=2,3", "_estimate_noise:=2",
                                     "_estimate_prior:=previous", "--estimate-prior", "scenario"});
  EXPECT_EQ(s.estimate_prior_width, std::vector<std::string>{std::string(kGoal) + "=2,3"});
  EXPECT_EQ(s.estimate_noise, 2.0);
  EXPECT_EQ(s.estimate_prior, "scenario");
  const Settings both = nodeSettingsOf({"_estimate_prior_width:=agents[car2].goal[0]=2;agents[car2].goal[1]=3"});
  EXPECT_EQ(both.estimate_prior_width.size(), 2u);
  const Settings flag = nodeSettingsOf({"_estimate_prior_width:=" + std::string(kGoal) + "=2",
                                        "--estimate-prior-width", std::string(kGoal) + "=4"});
  EXPECT_EQ(flag.estimate_prior_width, std::vector<std::string>{std::string(kGoal) + "=4"});
}

TEST(NodeSettings, NoPriorWhenAskedForNone) {
  const Settings s = nodeSettingsOf({"--estimate-prior", "none"});
  EXPECT_FALSE(estimationOptions(nodeSettingsGame(), s, SolverOptions{}).prior);
}

// A width the scenario refuses: the same message as pilqr mpc's, naming the node's settings.
TEST(NodeSettings, AWidthForAnotherPathIsRefusedNamingTheSetting) {
  const auto refusal = [](const std::string& width) {
    try {
      estimationOptions(nodeSettingsGame(), nodeSettingsOf({"--estimate-prior-width", width}), SolverOptions{});
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no refusal");
  };
  EXPECT_EQ(refusal("agents[car1].goal=1"),
            "estimate_prior_width 'agents[car1].goal=1': 'agents[car1].goal' is not one of the estimate paths");
  EXPECT_EQ(refusal(std::string(kGoal) + "=1,2,3"),
            "estimate_prior_width '" + std::string(kGoal) + "=1,2,3': give one width or 2 (one per entry of " +
                kGoal + ")");
  EXPECT_EQ(refusal(std::string(kGoal) + "=-1"), "estimate_prior_width '" + std::string(kGoal) +
                                                     "=-1': a width must be positive ('inf': no prior on the entry)");
}

TEST(NodeSettingsDeathTest, BadPriorValuesExit2NamingTheSetting) {
  EXPECT_EXIT(nodeSettingsOf({"--estimate-prior", "posterior"}), ::testing::ExitedWithCode(2),
              "estimate_prior: the prior's mean is 'scenario' or 'previous', not 'posterior'");
  EXPECT_EXIT(nodeSettingsOf({"_estimate_prior:=posterior"}), ::testing::ExitedWithCode(2), "estimate_prior");
  EXPECT_EXIT(nodeSettingsOf({"--estimate-noise", "0"}), ::testing::ExitedWithCode(2),
              "estimate_noise must be positive");
  EXPECT_EXIT(nodeSettingsOf({"_estimate_noise:=-1"}), ::testing::ExitedWithCode(2), "estimate_noise must be positive");
  EXPECT_EXIT(nodeSettingsOf({"--estimate-noise", "loud"}), ::testing::ExitedWithCode(2),
              "--estimate-noise needs a number, got 'loud'");
}

TEST(NodeSettingsDeathTest, UsageNamesTheEstimationPriorSettings) {
  EXPECT_EXIT(nodeSettingsLine({"--estimate-prior"}), ::testing::ExitedWithCode(2),
              "_estimate_prior:=scenario.previous.none.*_estimate_noise:=1.*"
              "--estimate-prior scenario.previous.none.*--estimate-prior-width PATH=W.*--estimate-noise S");
}

}  // namespace
}  // namespace pilqr::ros_adapter
