// SPDX-License-Identifier: BSD-3-Clause
// The pilqr executable: exit codes, messages, result JSON.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/game/objective.hpp"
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

// Runs the CLI with stdout and stderr apart.
struct SplitRun {
  int exit_code;
  std::string out, err;
};

SplitRun runSplit(const std::string& arguments, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string command = std::string(PILQR_CLI) + " " + arguments + " 2>" + err.string();
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe)) out += buffer.data();
  const int status = pclose(pipe);
  std::ifstream in(err);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out, std::string((std::istreambuf_iterator<char>(in)), {})};
}

int lineCount(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

TEST_F(Cli, FlagErrorsAreOneLineNamingTheFlagAndTheValue) {
  const std::string s = test::scenarioPath("intersection3.yaml");
  const std::string out = (dir_ / "r.json").string();
  struct Case {
    std::string args, expected;
  };
  for (const Case& c : {Case{"solve " + s + " --tolerance abc", "--tolerance: expected a positive number, got 'abc'"},
                        Case{"solve " + s + " --tolerance -1", "--tolerance: expected a positive number, got '-1'"},
                        Case{"solve " + s + " --tolerance nan", "--tolerance: expected a positive number, got 'nan'"},
                        Case{"solve " + s + " --max-iterations -1", "--max-iterations: expected a non-negative integer, got '-1'"},
                        Case{"solve " + s + " --max-iterations 2.5", "--max-iterations: expected a non-negative integer, got '2.5'"},
                        Case{"solve " + s + " --dynamics-curvature maybe", "--dynamics-curvature: expected true or false"},
                        Case{"mpc " + s + " --noise nan", "--noise: expected a non-negative number, got 'nan'"},
                        Case{"mpc " + s + " --noise inf", "--noise: expected a non-negative number, got 'inf'"},
                        Case{"mpc " + s + " --duration 1e999", "--duration: expected a positive number, got '1e999'"},
                        Case{"mpc " + s + " --seed x", "--seed: expected a non-negative integer, got 'x'"},
                        Case{"mpc " + s + " --noise-model wind", "--noise-model: wind not in {state,input}"},
                        Case{"mpc " + s + " --horizon-steps 1e1", "--horizon-steps: expected a positive integer, got '1e1'"},
                        Case{"verify " + s + " " + out + " --tolerance abc", "--tolerance: expected a non-negative number"}}) {
    const CliRun run = runCli(c.args + " -o " + out);
    EXPECT_EQ(run.exit_code, 2) << c.args;
    EXPECT_EQ(lineCount(run.output), 1) << run.output;
    EXPECT_NE(run.output.find(c.expected), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_F(Cli, MpcRecordsWhereItsNoiseEntered) {
  const std::string out = (dir_ / "run.json").string();
  const std::string s = test::scenarioPath("intersection3.yaml");
  const CliRun input = runCli("mpc " + s + " --duration 0.5 --noise 0.02 --noise-model input -q -o " + out);
  ASSERT_NE(input.exit_code, 2) << input.output;
  const auto doc = test::readJson(out);
  EXPECT_EQ(doc["noise"], nlohmann::json({{"std", 0.02}, {"model", "input"}}));
  // Through the controls one step moves a unicycle a fraction of a millimetre, not 3 x 0.02 m.
  EXPECT_LT(doc["constraint_backoff"].get<double>(), 0.01);
  EXPECT_GT(doc["constraint_backoff"].get<double>(), 0.0);
  ASSERT_NE(runCli("mpc " + s + " --duration 0.5 --noise 0.02 -q -o " + out).exit_code, 2);
  EXPECT_EQ(test::readJson(out)["noise"], nlohmann::json({{"std", 0.02}, {"model", "state"}}));
  EXPECT_DOUBLE_EQ(test::readJson(out)["constraint_backoff"].get<double>(), 0.06);
}

TEST_F(Cli, MistypedCommandGetsASuggestion) {
  const CliRun run = runCli("sovle " + test::scenarioPath("intersection3.yaml"));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("did you mean solve?"), std::string::npos) << run.output;
  const CliRun flag = runCli("solve " + test::scenarioPath("intersection3.yaml") + " --tolerence 1e-3");
  EXPECT_EQ(flag.exit_code, 2);
  EXPECT_NE(flag.output.find("--tolerence (did you mean --tolerance?)"), std::string::npos) << flag.output;
  const CliRun far = runCli("frobnicate");
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_EQ(far.output.find("did you mean"), std::string::npos) << far.output;
}

TEST_F(Cli, UnwritableOutputExitsThree) {
  const std::string s = test::scenarioPath("intersection3.yaml");
  const CliRun missing_dir = runCli("solve " + s + " -o /nonexistent/dir/x.json");
  EXPECT_EQ(missing_dir.exit_code, 3) << missing_dir.output;
  EXPECT_NE(missing_dir.output.find("cannot write '/nonexistent/dir/x.json'"), std::string::npos)
      << missing_dir.output;
  const CliRun waypoints = runCli("mpc " + s + " --duration 0.2 --waypoints /nonexistent/dir/w.csv");
  EXPECT_EQ(waypoints.exit_code, 3) << waypoints.output;
  // A directory in place of the file.
  const CliRun directory = runCli("solve " + s + " -o " + dir_.string());
  EXPECT_EQ(directory.exit_code, 3);
  EXPECT_NE(directory.output.find("is a directory"), std::string::npos) << directory.output;
  // Checked before the solve: no summary, the solve never ran.
  EXPECT_EQ(missing_dir.output.find("converged"), std::string::npos) << missing_dir.output;
  // A read-only place (root may write anywhere: then only as another user).
  if (::geteuid() != 0) {
    const fs::path locked = dir_ / "locked";
    fs::create_directories(locked);
    fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_EQ(runCli("solve " + s + " -o " + (locked / "x.json").string()).exit_code, 3);
    fs::permissions(locked, fs::perms::owner_all);
  } else if (test::runCli("--version", "runuser -u nobody -- ").exit_code == 0) {  // nobody can run the build
    const std::string copy = (fs::temp_directory_path() / ("pilqr_ro_scenario_" + std::to_string(::getpid()) + ".yaml")).string();
    fs::copy_file(s, copy, fs::copy_options::overwrite_existing);
    fs::permissions(copy, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read);
    const CliRun as_nobody = test::runCli("solve " + copy + " -o /x_pilqr_test.json", "runuser -u nobody -- ");
    fs::remove(copy);
    EXPECT_EQ(as_nobody.exit_code, 3) << as_nobody.output;
    EXPECT_NE(as_nobody.output.find("Permission denied"), std::string::npos) << as_nobody.output;
  }
}

TEST_F(Cli, ScenarioProblemsOfTheFileItselfExitTwo) {
  std::ifstream in(test::scenarioPath("intersection3.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string duplicate = write("dup.yaml", std::string(text).replace(text.find("dt: 0.1"), 7, "dt: 0.1\ndt: 0.2"));
  const CliRun dup = runCli("solve " + duplicate);
  EXPECT_EQ(dup.exit_code, 2);
  EXPECT_NE(dup.output.find("duplicate key 'dt'"), std::string::npos) << dup.output;
  const CliRun empty = runCli("check " + write("empty.yaml", ""));
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.output.find("empty"), std::string::npos) << empty.output;
  const CliRun directory = runCli("check " + dir_.string());
  EXPECT_EQ(directory.exit_code, 2);
  EXPECT_NE(directory.output.find("is a directory"), std::string::npos) << directory.output;
}

TEST_F(Cli, SolveToStandardOutputIsTheResultJson) {
  const SplitRun run = runSplit("solve " + test::scenarioPath("intersection3.yaml") + " -o -", dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto doc = nlohmann::json::parse(run.out);  // throws unless the whole of stdout is the JSON
  EXPECT_EQ(doc["status"], "converged");
  EXPECT_EQ(doc["agents"].size(), 3u);
  EXPECT_NE(run.err.find("converged after"), std::string::npos) << run.err;  // the summary moved to stderr
  // mpc likewise, RUN.json; not together with a waypoint stream.
  const std::string s = test::scenarioPath("intersection3.yaml");
  const SplitRun mpc = runSplit("mpc " + s + " --duration 0.5 --no-plans -o -", dir_);
  ASSERT_EQ(mpc.exit_code, 1) << mpc.err;  // 0.5 s: the goals are not reached yet
  EXPECT_EQ(nlohmann::json::parse(mpc.out)["agents"].size(), 3u);
  EXPECT_NE(mpc.err.find("did not reach its goal"), std::string::npos) << mpc.err;
  const CliRun both = runCli("mpc " + s + " -o - --waypoints -");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.output.find("cannot both be '-'"), std::string::npos) << both.output;
}

TEST_F(Cli, InitStartsFromAResultsControls) {
  const std::string s = test::scenarioPath("intersection3.yaml");
  const std::string first = (dir_ / "first.json").string(), second = (dir_ / "second.json").string();
  ASSERT_EQ(runCli("solve " + s + " -o " + first).exit_code, 0);
  ASSERT_EQ(runCli("solve " + s + " --init " + first + " -o " + second).exit_code, 0);
  const auto cold = test::readJson(first), warm = test::readJson(second);
  // Started at the solution: at most a polishing step, and the same potential.
  EXPECT_LT(warm["iterations"].get<int>(), cold["iterations"].get<int>());
  EXPECT_LT(test::relativeDifference(warm["potential"], cold["potential"]), 1e-8);
  // A result of another scenario does not fit: exit 2 naming the file.
  const std::string other = (dir_ / "other.json").string();
  ASSERT_EQ(runCli("solve " + test::scenarioPath("quad_swap.yaml") + " -o " + other).exit_code, 0);
  const CliRun mismatch = runCli("solve " + s + " --init " + other);
  EXPECT_EQ(mismatch.exit_code, 2) << mismatch.output;
  EXPECT_NE(mismatch.output.find(other), std::string::npos) << mismatch.output;
}

TEST_F(Cli, SolverOptionFlagsReachTheSolver) {
  const std::string s = test::scenarioPath("intersection3.yaml");
  const std::string out = (dir_ / "r.json").string();
  // One line-search step and one iteration: visibly not the default solve.
  const CliRun run = runCli("solve " + s + " --max-line-search-steps 1 --max-iterations 1 --final-gains false -o " + out);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_EQ(test::readJson(out)["iterations"], 1);
  EXPECT_NE(runCli("solve --help").output.find("--dynamics-curvature"), std::string::npos);
}

// Ctrl-C on a long run: exit 130 and no output file, whole or partial.
TEST_F(Cli, InterruptExitsOneThirtyLeavingNoOutput) {
  const std::string run_json = (dir_ / "run.json").string(), csv = (dir_ / "w.csv").string();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string scenario = test::scenarioPath("roundabout6.yaml");
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(PILQR_CLI, PILQR_CLI, "mpc", scenario.c_str(), "--duration", "1000", "--goal-tolerance", "1e-9", "-o",
          run_json.c_str(), "--waypoints", csv.c_str(), static_cast<char*>(nullptr));
    _exit(99);
  }
  // Until the run is under way: the partial waypoint file exists.
  for (int i = 0; i < 200; ++i) {
    bool started = false;
    for (const auto& entry : fs::directory_iterator(dir_)) started = started || entry.path().string().find("w.csv.partial") != std::string::npos;
    if (started) break;
    usleep(20000);
  }
  usleep(300000);
  kill(child, SIGINT);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_TRUE(fs::is_empty(dir_)) << "left behind: " << fs::directory_iterator(dir_)->path();
}

TEST_F(Cli, ClosedPipeEndsQuietly) {
  const fs::path rc = dir_ / "rc", err = dir_ / "err";
  const std::string command = "(" + std::string(PILQR_CLI) + " mpc " + test::scenarioPath("intersection3.yaml") +
                              " -q --waypoints - 2>" + err.string() + "; echo $? >" + rc.string() + ") | head -n 2 >/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::ifstream rc_in(rc), err_in(err);
  int code = -1;
  rc_in >> code;
  EXPECT_EQ(code, 0);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(err_in)), {}), "");
}

// On a terminal a solve shows a progress line (after PILQR_PROGRESS_DELAY);
// into a pipe or a file, never.
TEST_F(Cli, ProgressLineOnlyOnATerminal) {
  if (std::system("command -v script >/dev/null 2>&1") != 0) {
    // Under CI=true a missing tool is an install step (scripts/install-deps.sh), not a reason to test less.
    if (const char* ci = std::getenv("CI"); ci && std::string(ci) == "true")
      FAIL() << "util-linux's 'script' is not installed (Debian: bsdutils)";
    GTEST_SKIP() << "util-linux 'script' not installed";
  }
  const std::string solve = std::string(PILQR_CLI) + " solve " + test::scenarioPath("intersection3.yaml");
  const fs::path tty = dir_ / "tty.txt", piped = dir_ / "piped.txt";
  const std::string on_terminal = "PILQR_PROGRESS_DELAY=0 script -qec '" + solve + "' /dev/null >" + tty.string();
  ASSERT_EQ(std::system(on_terminal.c_str()), 0);
  const std::string off_terminal = "PILQR_PROGRESS_DELAY=0 " + solve + " >" + piped.string() + " 2>&1";
  ASSERT_EQ(std::system(off_terminal.c_str()), 0);
  std::ifstream a(tty), b(piped);
  const std::string shown((std::istreambuf_iterator<char>(a)), {}), hidden((std::istreambuf_iterator<char>(b)), {});
  EXPECT_NE(shown.find("solving intersection3 (50 steps): 0 s"), std::string::npos) << shown;
  EXPECT_EQ(hidden.find("solving intersection3"), std::string::npos) << hidden;
  EXPECT_NE(hidden.find("converged after"), std::string::npos) << hidden;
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
