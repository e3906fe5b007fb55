// SPDX-License-Identifier: BSD-3-Clause
// `pilqr fit`: an unseen game's equilibrium (its goals, goal speeds and
// coupling weight differ from the scenario's) observed as a result JSON or
// as a partial, noisy CSV, fitted from the unchanged scenario; the fitted
// scenario read back; the report; errors and their exit codes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "pilqr/io/result_reader.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::runCli;

using pilqr::test::contains;

class FitCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pilqr_fit_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    scenario_ = test::scenarioPath("intersection3.yaml");
    std::ifstream in(scenario_);
    std::ostringstream text;
    text << in.rdbuf();
    // The unseen game: other goals (positions and speeds) and coupling weight.
    std::string truth = test::replaced(text.str(), "goal: [0.0,  8.0, 1.5708, 0.0]", "goal: [0.8, 7.0, 1.5708, 0.5]");
    truth = test::replaced(truth, "goal: [-8.0, 0.0, 3.1416, 0.0]", "goal: [-7.0, 0.6, 3.1416, 0.8]");
    truth = test::replaced(truth, "goal: [5.66, 5.66, 0.7854, 0.0]", "goal: [6.0, 5.2, 0.7854, 0.3]");
    truth = test::replaced(truth, "weight: 100.0", "weight: 140.0");
    std::ofstream(path("truth.yaml")) << truth;
    const CliRun solve = runCli("solve " + path("truth.yaml") + " -q -o " + path("obs.json"));
    ASSERT_EQ(solve.exit_code, 0) << solve.output;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string params() {
    return "--param 'agents[car1].goal' --param 'agents[car2].goal' --param 'agents[car3].goal' "
           "--param 'couplings[0].weight'";
  }
  static void expectTruth(const Game& fitted, double meters, double relative) {
    const double goals[3][4] = {{0.8, 7.0, 1.5708, 0.5}, {-7.0, 0.6, 3.1416, 0.8}, {6.0, 5.2, 0.7854, 0.3}};
    for (int i = 0; i < 3; ++i)
      for (int e : {0, 1, 3}) EXPECT_NEAR(fitted.agents[i].tracking.goal(e), goals[i][e], meters) << i << " " << e;
    for (const auto& c : fitted.couplings) EXPECT_NEAR(c.weight_first, 140.0, 140.0 * relative);
  }
  fs::path dir_;
  std::string scenario_;
};

// Solves stopped after one iteration have no derivative (Newton's method cannot polish them): the one Jacobian of
// the fit is taken by differences, a column per entry, and the report counts them.
TEST_F(FitCli, TheReportCountsTheColumnsTakenByDifferences) {
  const CliRun run = runCli("fit " + scenario_ + " " + path("obs.json") + " " + params() +
                            " --max-iterations 1 --no-kkt-start --fit-iterations 0 -o " + path("fitted.yaml") +
                            " --report " + path("fit.json"));
  ASSERT_NE(run.exit_code, 2) << run.output;
  const auto report = test::readJson(path("fit.json"));
  EXPECT_EQ(report.at("differenced_columns").get<int>(), 13) << run.output;  // 3 goals of 4 entries, the weight
  int per_entry = 0;
  for (const auto& parameter : report.at("parameters"))
    for (const auto& count : parameter.at("differenced")) {
      EXPECT_EQ(count.get<int>(), 1) << parameter.at("path");
      per_entry += count.get<int>();
    }
  EXPECT_EQ(per_entry, 13);
  EXPECT_TRUE(contains(run.output, "13 derivative columns by re-solves")) << run.output;
}

TEST_F(FitCli, RecoversTheUnseenGameFromItsResultJson) {
  const CliRun run = runCli("fit " + scenario_ + " " + path("obs.json") + " " + params() + " -o " +
                            path("fitted.yaml") + " --report " + path("fit.json"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* part : {"fit converged", "start inverse_kkt", "agents[car2].goal[3]", "couplings[0].weight",
                           "not determined by the observations (kept)", "observation rms"})
    EXPECT_TRUE(contains(run.output, part)) << part << "\n" << run.output;
  const Game fitted = loadScenarioFile(path("fitted.yaml"));
  expectTruth(fitted, 1e-3, 1e-4);  // the targets are 0.05 m and 5 %
  // Everything else is the scenario's.
  const Game original = loadScenarioFile(scenario_);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(fitted.agents[i].x0, original.agents[i].x0);
    EXPECT_EQ(fitted.agents[i].tracking.Q, original.agents[i].tracking.Q);
    EXPECT_EQ(fitted.agents[i].tracking.goal(2), original.agents[i].tracking.goal(2));  // headings: not identifiable
  }
  EXPECT_EQ(fitted.name, original.name);
  EXPECT_EQ(fitted.solver_defaults.max_iterations, original.solver_defaults.max_iterations);
  const auto report = test::readJson(path("fit.json"));
  EXPECT_EQ(report["status"], "converged");
  EXPECT_EQ(report["start"], "inverse_kkt");
  EXPECT_EQ(report["differenced_columns"], 0);  // every Jacobian from the equilibrium's sensitivity
  for (const auto& parameter : report.at("parameters"))
    for (const auto& count : parameter.at("differenced")) EXPECT_EQ(count.get<int>(), 0) << parameter.at("path");
  EXPECT_EQ(report["parameters"].size(), 4u);
  EXPECT_EQ(report["parameters"][3]["path"], "couplings[0].weight");
  EXPECT_NEAR(report["parameters"][3]["value"][0].get<double>(), 140.0, 0.02);
  EXPECT_TRUE(report["parameters"][0]["std"][2].is_null());  // an undetermined entry
  EXPECT_FALSE(report["parameters"][0]["identifiable"][2].get<bool>());
  EXPECT_GT(report["solves"].get<int>(), 0);
  EXPECT_LT(report["rms"].get<double>(), 1e-3);
  EXPECT_EQ(report["covariance"].size(), 13u);
  // The fitted scenario solves to the observed trajectory.
  const CliRun again = runCli("solve " + path("fitted.yaml") + " -q -o " + path("again.json"));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  const Trajectory seen = readResultFile(path("obs.json"), fitted), refit = readResultFile(path("again.json"), fitted);
  for (int k = 0; k <= fitted.horizon; ++k) EXPECT_LT((seen.x[k] - refit.x[k]).cwiseAbs().maxCoeff(), 1e-3);
}

TEST_F(FitCli, RecoversFromANoisyCsvOfHalfTheKnots) {
  const Game truth = loadScenarioFile(path("truth.yaml"));
  const Trajectory t = readResultFile(path("obs.json"), truth);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::ofstream csv(path("obs.csv"));
  csv << "agent,step,x,y\n";
  for (int k = 0; k <= truth.horizon; k += 2)
    for (int i = 0; i < truth.agentCount(); ++i) {
      const int o = truth.stateOffset(i);
      csv << truth.agents[i].name << "," << k << "," << t.x[k](o) + noise(rng) << "," << t.x[k](o + 1) + noise(rng)
          << "\n";
    }
  csv.close();
  const CliRun run = runCli("fit " + scenario_ + " " + path("obs.csv") + " --param 'agents[car1].goal[0,1]' "
                            "--param 'agents[car2].goal[0,1]' --param 'agents[car3].goal[0,1]' -o " + path("fitted.yaml"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const Game fitted = loadScenarioFile(path("fitted.yaml"));
  const double goals[3][2] = {{0.8, 7.0}, {-7.0, 0.6}, {6.0, 5.2}};
  for (int i = 0; i < 3; ++i)
    for (int e = 0; e < 2; ++e) EXPECT_NEAR(fitted.agents[i].tracking.goal(e), goals[i][e], 0.3) << i << " " << e;
}

TEST_F(FitCli, PriorReportsItsShareAndKeepsTheUnseenAtItsMean) {
  // Complete observations at a small noise: the data decide what they see (car1's goal without a prior, the
  // others' within the default widths), the unseen headings stay at the prior's mean.
  const CliRun run = runCli("fit " + scenario_ + " " + path("obs.json") + " " + params() +
                            " --prior-width 'agents[car1].goal=inf' --noise 0.001 -o " + path("fitted.yaml") +
                            " --report " + path("fit.json"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(contains(run.output, "prior (noise 0.001): ")) << run.output;
  EXPECT_TRUE(contains(run.output, "not seen by the observations")) << run.output;
  expectTruth(loadScenarioFile(path("fitted.yaml")), 1e-3, 1e-3);
  const auto report = test::readJson(path("fit.json"));
  ASSERT_TRUE(report.contains("prior"));
  const double share = report["prior"]["prior_fraction"].get<double>();
  EXPECT_GE(share, 0.0);
  EXPECT_LT(share, 1.0);
  EXPECT_NEAR(report["prior"]["observation_cost"].get<double>(),
              0.5 * std::pow(report["rms"].get<double>(), 2) * report["observations"].get<int>(), 1e-9);
  EXPECT_TRUE(report["parameters"][0]["prior_width"][0].is_null());  // car1's goal: no prior ('inf')
  EXPECT_DOUBLE_EQ(report["parameters"][1]["prior_width"][0].get<double>(), 4.0);  // car2's goal x, -8: half of 8
  EXPECT_DOUBLE_EQ(report["parameters"][1]["prior_z"][2].get<double>(), 0.0);  // its heading: unseen, at the mean
  EXPECT_DOUBLE_EQ(report["parameters"][3]["prior_width"][0].get<double>(), 50.0);  // the weight, 100
  EXPECT_FALSE(report["parameters"][1]["std"][2].is_null());  // the prior determines the unseen entry
}

TEST_F(FitCli, BadPriorWidthsExitTwoNamingTheFlag) {
  const std::string base = "fit " + scenario_ + " " + path("obs.json") + " --param 'couplings[0].weight' ";
  for (const auto& [flag, message] : std::vector<std::pair<std::string, std::string>>{
           {"'agents[car1].goal=1'", "'agents[car1].goal' is not one of the --param paths"},
           {"'couplings[0].weight=0'", "a width must be positive"},
           {"'couplings[0].weight=wide'", "not a number: 'wide'"},
           {"'couplings[0].weight=1,2'", "give one width or 1"},
           {"'couplings[0].weight'", "expected PATH=WIDTH"}}) {
    const CliRun run = runCli(base + "--prior-width " + flag);
    EXPECT_EQ(run.exit_code, 2) << flag << "\n" << run.output;
    EXPECT_TRUE(contains(run.output, "--prior-width")) << run.output;
    EXPECT_TRUE(contains(run.output, message)) << message << "\n" << run.output;
  }
}

TEST_F(FitCli, WritesTheFittedScenarioToStandardOutput) {
  const CliRun run = runCli("fit " + scenario_ + " " + path("obs.json") + " --param 'couplings[0].weight' -q -o -");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  const Game fitted = loadScenarioString(run.output, "stdout");  // nothing but the scenario (-q)
  EXPECT_EQ(fitted.name, "intersection3");
  EXPECT_NE(fitted.couplings[0].weight_first, 100.0);  // the weight that best explains the observations
}

TEST_F(FitCli, BadInputExitsTwoNamingIt) {
  CliRun run = runCli("fit " + scenario_ + " " + path("obs.json") + " --param 'agents[car9].goal' -o " + path("f.yaml"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_TRUE(contains(run.output, "error: --param agents[car9].goal: no agent named 'car9'")) << run.output;
  run = runCli("fit " + scenario_ + " " + path("obs.json") + " --param 'agents[car1].speed'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_TRUE(contains(run.output, "--param agents[car1].speed: 'speed' is not a fitted field")) << run.output;
  run = runCli("fit " + scenario_ + " " + path("obs.json"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_TRUE(contains(run.output, "--param is required")) << run.output;
  std::ofstream(path("bad.csv")) << "agent,step,x,y\ncar1,0,0,-8\ntruck,1,0,-7.8\n";
  run = runCli("fit " + scenario_ + " " + path("bad.csv") + " --param 'couplings[0].weight'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_TRUE(contains(run.output, "bad.csv:3: agent: no agent 'truck'")) << run.output;
  run = runCli("fit " + scenario_ + " " + path("missing.csv") + " --param 'couplings[0].weight'");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_TRUE(contains(run.output, "missing.csv")) << run.output;
  run = runCli("fit " + scenario_ + " " + path("obs.json") + " --param 'couplings[0].weight' -o " + path("obs.json"));
  EXPECT_EQ(run.exit_code, 2) << run.output;  // an output that is an input
  run = runCli("fit " + scenario_ + " " + path("obs.json") + " --param 'couplings[0].weight' --noise -1");
  EXPECT_EQ(run.exit_code, 2) << run.output;
}

TEST_F(FitCli, AnUnwritableOutputExitsThreeBeforeAnyWork) {
  const CliRun run = runCli("fit " + scenario_ + " " + path("obs.json") + " --param 'couplings[0].weight' -o " +
                            path("no/such/folder/f.yaml"));
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_TRUE(contains(run.output, "--output")) << run.output;
}

TEST_F(FitCli, HelpNamesThePathSyntax) {
  const CliRun run = runCli("fit --help");
  EXPECT_EQ(run.exit_code, 0);
  for (const char* part : {"--param", "agents[car2].goal", "couplings[0].weight", "--report", "agent,step,x,y"})
    EXPECT_TRUE(contains(run.output, part)) << part << "\n" << run.output;
}

}  // namespace
}  // namespace pilqr
