// SPDX-License-Identifier: BSD-3-Clause
// A scenario named without its extension (`pilqr solve intersection3`), from a folder outside the repository: a
// file of that exact path first, then NAME.yaml where NAME.yaml would be looked for (the working directory, then the
// data directory's scenarios, as tests/test_data_directory.cpp checks for full names).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "test_support.hpp"

namespace pilqr {
namespace {

namespace fs = std::filesystem;

class BareScenarioNames : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pilqr-bare-names-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    here_ = "cd " + dir_.string() + " && ";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string here_;
};

TEST_F(BareScenarioNames, ABareNameSolvesTheShippedScenario) {
  const test::CliRun bare = test::runCli("solve intersection3 -q -o bare.json", here_);
  ASSERT_EQ(bare.exit_code, 0) << bare.output;
  const test::CliRun full = test::runCli("solve intersection3.yaml -q -o full.json", here_);
  ASSERT_EQ(full.exit_code, 0) << full.output;
  const auto a = test::readJson((dir_ / "bare.json").string()), b = test::readJson((dir_ / "full.json").string());
  EXPECT_EQ(a["scenario"], "intersection3");
  EXPECT_EQ(a["scenario"], b["scenario"]);
  EXPECT_EQ(a["iterations"], b["iterations"]);
  EXPECT_NEAR(a["potential"].get<double>(), b["potential"].get<double>(), 1e-9 * b["potential"].get<double>());
  const test::CliRun check = test::runCli("check quad_swap", here_);
  EXPECT_EQ(check.exit_code, 0) << check.output;
}

TEST_F(BareScenarioNames, AFileOfThatExactNameComesFirst) {
  std::ofstream(dir_ / "intersection3") << "agents: [\n";  // not YAML: its own error shows it was the one read
  const test::CliRun run = test::runCli("check intersection3", here_);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_EQ(run.output.find("no such scenario file"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("intersection3"), std::string::npos) << run.output;
  // ... and NAME.yaml in the working directory before the shipped one.
  fs::remove(dir_ / "intersection3");
  std::ofstream(dir_ / "intersection3.yaml") << "agents: [\n";
  const test::CliRun local = test::runCli("check intersection3", here_);
  EXPECT_EQ(local.exit_code, 2) << local.output;
  EXPECT_NE(local.output.find("intersection3.yaml:"), std::string::npos) << local.output;
}

TEST_F(BareScenarioNames, AMissingBareNameNamesEveryPlaceTried) {
  const test::CliRun run = test::runCli("check no_such_scenario", here_);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("no such scenario file"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find((dir_ / "no_such_scenario").string() + ","), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("share/pilqr/scenarios/no_such_scenario.yaml"), std::string::npos) << run.output;
  // A name with another extension is not completed.
  const test::CliRun other = test::runCli("check no_such.json", here_);
  EXPECT_EQ(other.exit_code, 2) << other.output;
  EXPECT_EQ(other.output.find("no_such.json.yaml"), std::string::npos) << other.output;
}

}  // namespace
}  // namespace pilqr
