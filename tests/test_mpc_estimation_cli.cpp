// SPDX-License-Identifier: BSD-3-Clause
// `pilqr mpc --estimate`: a simulated plant whose other agents act by hidden
// true parameters (--truth SCENARIO or --true-param PATH=VALUES); the run
// JSON's estimation block; usage errors and their exit codes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace pilqr {
namespace {

namespace fs = std::filesystem;
using test::runCli;

class MpcEstimationCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pilqr_mpc_estimation_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
  const std::string scenario_ = test::scenarioPath("intersection3.yaml");
  const std::string estimate_ = " --estimate agents[car2].goal[0,1] --estimate agents[car3].goal[0,1] --ego car1";
};

TEST_F(MpcEstimationCli, RecoversTheHiddenGoalsWhileDriving) {
  const auto run = runCli("mpc " + scenario_ + estimate_ +
                          " --true-param agents[car2].goal[0,1]=-7,0.6 --true-param agents[car3].goal[0,1]=6,5.2"
                          " --no-plans -q -o " + path("run.json"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto doc = nlohmann::json::parse(std::ifstream(path("run.json")));
  const auto& e = doc.at("estimation");
  EXPECT_EQ(e.at("parameters").at(1), "agents[car2].goal[1]");
  const std::vector<double> truth = {-7.0, 0.6, 6.0, 5.2}, start = {-8.0, 0.0, 5.66, 5.66};
  EXPECT_EQ(e.at("truth").get<std::vector<double>>(), truth);
  EXPECT_EQ(e.at("estimates").at(0).get<std::vector<double>>(), start);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(e.at("final").at(j).get<double>(), truth[j], 0.05) << j;
  EXPECT_GT(e.at("refits").get<int>(), 10);
  EXPECT_TRUE(doc.at("reached_goal").at("car2").get<bool>());  // the truth's goal
}

TEST_F(MpcEstimationCli, ATruthScenarioFileStatesTheSameTruth) {
  std::ifstream in(scenario_);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "goal: [-8.0, 0.0, 3.1416, 0.0]";
  text.replace(text.find(from), from.size(), "goal: [-7.0, 0.6, 3.1416, 0.0]");
  std::ofstream(path("truth.yaml")) << text;
  const auto run = runCli("mpc " + scenario_ + " --estimate agents[car2].goal[0,1] --ego car1 --truth " +
                          path("truth.yaml") + " --no-plans -o " + path("run.json"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("(truth -7)"), std::string::npos) << run.output;
  const auto doc = nlohmann::json::parse(std::ifstream(path("run.json")));
  EXPECT_NEAR(doc.at("estimation").at("final").at(0).get<double>(), -7.0, 0.05);
  EXPECT_NEAR(doc.at("estimation").at("final").at(1).get<double>(), 0.6, 0.05);
}

// The run JSON records the settings that shaped the estimates: the window and the prior with the widths it used.
TEST_F(MpcEstimationCli, TheRunRecordsTheWindowAndThePrior) {
  const std::string run_json = path("run.json");
  const auto estimating = [&](const std::string& flags) {
    fs::remove(run_json);
    const auto run = runCli("mpc " + scenario_ + estimate_ + " --true-param agents[car2].goal[0,1]=-7,0.6" + flags +
                            " --duration 0.5 --no-plans -q -o " + run_json);
    // Half a second ends short of the goals: exit 1, with the run written.
    EXPECT_EQ(run.exit_code, 1) << run.output;
    return fs::exists(run_json) ? nlohmann::json::parse(std::ifstream(run_json)).at("estimation") : nlohmann::json();
  };
  const auto defaults = estimating("");
  EXPECT_EQ(defaults.at("window").get<int>(), 10);
  EXPECT_EQ(defaults.at("prior").at("mean"), "scenario");
  EXPECT_EQ(defaults.at("prior").at("noise").get<double>(), 1.0);
  ASSERT_EQ(defaults.at("prior").at("width").size(), 4u);
  EXPECT_GT(defaults.at("prior").at("width").at(0).get<double>(), 0.0);

  const auto chosen = estimating(" --window 6 --estimate-prior previous --estimate-noise 0.5"
                                 " --estimate-prior-width agents[car2].goal[0,1]=2,inf");
  EXPECT_EQ(chosen.at("window").get<int>(), 6);
  EXPECT_EQ(chosen.at("prior").at("mean"), "previous");
  EXPECT_EQ(chosen.at("prior").at("noise").get<double>(), 0.5);
  EXPECT_EQ(chosen.at("prior").at("width").at(0).get<double>(), 2.0);
  EXPECT_TRUE(chosen.at("prior").at("width").at(1).is_null());  // inf: no prior on that entry
  EXPECT_EQ(chosen.at("prior").at("width").at(2), defaults.at("prior").at("width").at(2));

  EXPECT_TRUE(estimating(" --estimate-prior none").at("prior").is_null());
}

TEST_F(MpcEstimationCli, BadUsageNamesTheFlag) {
  const std::string out = " -q -o " + path("run.json");
  const struct {
    std::string args, message;
  } cases[] = {
      {" --estimate agents[car9].goal", "--estimate"},
      {" --estimate agents[car2].goal --true-param agents[car2].goal[0]=1", "needs --ego"},
      {estimate_ + " --true-param agents[car2].goal[0,1]=-7", "2 entries, 1 values"},
      {estimate_ + " --true-param agents[car2].goal[0,1]=-7,x", "'x' is not a number"},
      {estimate_ + " --true-param agents[car2].speed=1", "--true-param"},
      {estimate_ + " --true-param agents[car2].goal", "PATH=VALUE"},
      {" --ego car1", "--ego is for --truth"},
      {" --estimate agents[car2].goal --ego car7 --true-param agents[car2].goal[0]=1", "--ego car7: no such agent"},
      {" --window 5", "are for --estimate"},
  };
  for (const auto& c : cases) {
    const auto run = runCli("mpc " + scenario_ + c.args + out);
    EXPECT_EQ(run.exit_code, 2) << c.args << "\n" << run.output;
    EXPECT_NE(run.output.find(c.message), std::string::npos) << c.args << "\n" << run.output;
  }
}

}  // namespace
}  // namespace pilqr
