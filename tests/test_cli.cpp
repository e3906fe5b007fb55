// The pilqr executable: exit codes, messages, result JSON.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/objective.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

namespace fs = std::filesystem;

using test::CliRun;
using test::runCli;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pilqr_cli_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  fs::path dir_;
};

TEST_F(Cli, SolveWritesTheDocumentedResult) {
  const std::string out = (dir_ / "r.json").string();
  const CliRun run = runCli("solve " + test::scenarioPath("intersection3.yaml") + " -o " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("converged"), std::string::npos);
  EXPECT_NE(run.output.find("min distance"), std::string::npos);
  const auto doc = test::readJson(out);
  for (const char* key : {"scenario", "solver", "status", "iterations", "solve_time_ms", "dt", "horizon",
                          "integrator", "potential", "min_distance", "agents"})
    EXPECT_TRUE(doc.contains(key)) << key;
  EXPECT_EQ(doc["solver"], "potential_ilqr");
  EXPECT_EQ(doc["status"], "converged");
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  ASSERT_EQ(doc["agents"].size(), 3u);
  const Trajectory t = test::trajectoryFromJson(game, doc);
  EXPECT_EQ(doc["agents"][0]["states"].size(), 51u);
  EXPECT_EQ(doc["agents"][0]["controls"].size(), 50u);
  // The reported numbers are those of the reported trajectory.
  EXPECT_LT(test::relativeDifference(doc["potential"], potentialCost(game, t)), 1e-12);
  const auto costs = agentCosts(game, t);
  for (int i = 0; i < 3; ++i) EXPECT_LT(test::relativeDifference(doc["agents"][i]["cost"], costs[i]), 1e-12);
  EXPECT_DOUBLE_EQ(doc["min_distance"].get<double>(), minPairDistance(game, t.x));
}

TEST_F(Cli, NotConvergedExitsOneAndStillWrites) {
  const std::string out = (dir_ / "r.json").string();
  const CliRun run = runCli("solve " + test::scenarioPath("intersection3.yaml") + " --max-iterations 1 -o " + out);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("max_iterations"), std::string::npos);
  EXPECT_EQ(test::readJson(out)["status"], "max_iterations");
}

TEST_F(Cli, BadInputExitsTwoNamingTheFieldAndWritesNothing) {
  std::ifstream in(test::scenarioPath("intersection3.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find("dynamics: unicycle"), 18, "dynamics: hovercraft");
  const std::string path = write("bad.yaml", text);
  const std::string out = (dir_ / "r.json").string();
  const CliRun run = runCli("solve " + path + " -o " + out);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("agents[0].dynamics"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("hovercraft"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(runCli("check " + path).exit_code, 2);
  EXPECT_EQ(runCli("solve " + (dir_ / "missing.yaml").string()).exit_code, 2);
  EXPECT_EQ(runCli("solve").exit_code, 2);
  EXPECT_EQ(runCli("frobnicate").exit_code, 2);
}

TEST_F(Cli, CheckTellsPotentialFromNot) {
  const CliRun ok = runCli("check " + test::scenarioPath("intersection3.yaml"));
  EXPECT_EQ(ok.exit_code, 0);
  EXPECT_NE(ok.output.find("potential game: yes"), std::string::npos);
  std::ifstream in(test::scenarioPath("intersection3.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find("weight: 100.0"), 13, "weight: {car1: 100.0, car2: 20.0, car3: 100.0}");
  const std::string path = write("asym.yaml", text);
  const CliRun asym = runCli("check " + path);
  EXPECT_EQ(asym.exit_code, 1);
  EXPECT_NE(asym.output.find("potential game: no"), std::string::npos);
  EXPECT_NE(asym.output.find("(car1, car2)"), std::string::npos) << asym.output;
  EXPECT_EQ(asym.output.find("(car1, car3)"), std::string::npos) << asym.output;
  // Potential iLQR refuses, naming the pair and the two ways on ...
  const CliRun refused = runCli("solve " + path + " --solver potential_ilqr");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.output.find("car1, car2"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("--solver ilqgames"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("--symmetrize"), std::string::npos) << refused.output;
  // ... auto solves it as a game, and the result says which solver ran.
  const std::string out = (dir_ / "asym.json").string();
  const CliRun solved = runCli("solve " + path + " -o " + out);
  EXPECT_EQ(solved.exit_code, 0) << solved.output;
  const auto doc = test::readJson(out);
  EXPECT_EQ(doc["solver"], "ilqgames");
  EXPECT_EQ(doc["equilibrium"], "open_loop");
  EXPECT_TRUE(doc["potential"].is_null());
  const CliRun symmetrized = runCli("solve " + path + " --symmetrize -o " + out);
  EXPECT_EQ(symmetrized.exit_code, 0) << symmetrized.output;
  EXPECT_EQ(test::readJson(out)["solver"], "potential_ilqr");
  EXPECT_EQ(test::readJson(out)["symmetrized"], true);
}

TEST_F(Cli, HelpEverywhere) {
  for (const char* args : {"--help", "solve --help", "check --help"}) {
    const CliRun run = runCli(args);
    EXPECT_EQ(run.exit_code, 0) << args;
    EXPECT_NE(run.output.find("Usage"), std::string::npos) << args << run.output;
  }
}

}  // namespace
}  // namespace pilqr
