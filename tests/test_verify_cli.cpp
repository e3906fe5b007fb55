// SPDX-License-Identifier: BSD-3-Clause
// `pilqr verify` and `pilqr solve --verify`: the certificate table, the
// verdict as exit code, bad results as exit 2 naming the field.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include "pilqr/io/result_reader.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/game/trajectory.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test::CliRun;
using test::runCli;

using pilqr::test::contains;

class VerifyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pilqr_verify_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  // Solves a scenario into dir_/<name>.json and returns the path.
  std::string solved(const std::string& scenario, const std::string& name, const std::string& flags = "") {
    const std::string out = path(name + ".json");
    const CliRun run = runCli("solve " + scenario + " --quiet " + flags + " -o " + out);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return out;
  }
  fs::path dir_;
};

TEST_F(VerifyCli, SolvedShippedScenarioIsCertified) {
  const std::string scenario = test::scenarioPath("intersection3.yaml");
  const std::string result = solved(scenario, "i3");
  const CliRun run = runCli("verify " + scenario + " " + result);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  for (const char* part : {"agent", "J_i", "best-response J_i", "gap", "||grad||", "best response", "car1", "car2",
                           "car3", "converged", "verdict: open-loop Nash equilibrium"})
    EXPECT_TRUE(contains(run.output, part)) << part << "\n" << run.output;
  EXPECT_FALSE(contains(run.output, "warning")) << run.output;
  // One table row per agent, in the scenario's order.
  EXPECT_LT(run.output.find("  car1 "), run.output.find("  car2 "));
  EXPECT_LT(run.output.find("  car2 "), run.output.find("  car3 "));

  const CliRun quiet = runCli("verify --quiet " + scenario + " " + result);
  EXPECT_EQ(quiet.exit_code, 0);
  EXPECT_EQ(quiet.output, "");
}

TEST_F(VerifyCli, PerturbedControlsOfOneAgentAreNotNash) {
  const std::string scenario = test::dataPath("head_on2.yaml");
  const Game game = loadScenarioFile(scenario);
  json doc = test::readJson(solved(scenario, "h2"));
  ASSERT_EQ(runCli("verify " + scenario + " " + path("h2.json")).exit_code, 0);
  // West weaves: a deviation west itself would undo. States made consistent.
  auto& controls = doc["agents"][1]["controls"];
  for (std::size_t k = 0; k < controls.size(); ++k)
    controls[k][0] = controls[k][0].get<double>() + 0.3 * std::sin(0.5 * static_cast<double>(k));
  const Trajectory t = test::trajectoryFromJson(game, doc);
  const std::vector<Vector> x = rollout(game, t.u);
  for (int k = 0; k <= game.horizon; ++k)
    for (int a = 0; a < 4; ++a) doc["agents"][1]["states"][k][a] = x[k](game.stateOffset(1) + a);
  const CliRun run = runCli("verify " + scenario + " " + write("perturbed.json", doc.dump()));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(contains(run.output, "verdict: not a Nash equilibrium")) << run.output;
  EXPECT_TRUE(contains(run.output, "west lower")) << run.output;
  EXPECT_FALSE(contains(run.output, "warning")) << run.output;
  // A loose enough tolerance accepts it.
  EXPECT_EQ(runCli("verify --tolerance 0.5 " + scenario + " " + path("perturbed.json")).exit_code, 0);
}

// The certificate is of the reported controls rolled out from x0; the
// reported states are only compared with that rollout.
TEST_F(VerifyCli, CertifiesTheRolloutOfTheControlsNotTheReportedStates) {
  const std::string scenario = test::dataPath("head_on2.yaml");
  const json original = test::readJson(solved(scenario, "h2"));
  // Perturbed controls with the solved (now stale) states: still not Nash.
  json stale = original;
  for (auto& u : stale["agents"][0]["controls"]) u[1] = u[1].get<double>() + 0.5;
  const CliRun run = runCli("verify " + scenario + " " + write("stale.json", stale.dump()));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(contains(run.output, "warning: reported states differ from the rollout")) << run.output;
  EXPECT_TRUE(contains(run.output, "agent 'east'")) << run.output;
  // Perturbed states with the solved controls: Nash, with a warning.
  json moved = original;
  moved["agents"][1]["states"][20][0] = moved["agents"][1]["states"][20][0].get<double>() + 0.25;
  const CliRun warned = runCli("verify " + scenario + " " + write("moved.json", moved.dump()));
  EXPECT_EQ(warned.exit_code, 0) << warned.output;
  EXPECT_TRUE(contains(warned.output, "by 2.50e-01 (max abs, at agent 'west' step 20)")) << warned.output;
  // Below 1e-6 it is no warning.
  json tiny = original;
  tiny["agents"][1]["states"][20][0] = tiny["agents"][1]["states"][20][0].get<double>() + 1e-8;
  const CliRun quiet_diff = runCli("verify " + scenario + " " + write("tiny.json", tiny.dump()));
  EXPECT_EQ(quiet_diff.exit_code, 0) << quiet_diff.output;
  EXPECT_FALSE(contains(quiet_diff.output, "warning")) << quiet_diff.output;
}

TEST_F(VerifyCli, ResultOfAnotherScenarioExitsTwoNamingTheField) {
  const std::string other = solved(test::dataPath("t_junction3.yaml"), "tj3");
  const CliRun run = runCli("verify " + test::dataPath("head_on2.yaml") + " " + other);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(contains(run.output, "horizon: result horizon is 50, scenario horizon is 40")) << run.output;
  EXPECT_FALSE(contains(run.output, "verdict")) << run.output;
  // Same horizon, other agents: the agent is named.
  json doc = test::readJson(other);
  doc.erase("horizon");
  doc.erase("integrator");
  const CliRun names = runCli("verify " + test::scenarioPath("intersection3.yaml") + " " +
                              write("renamed.json", doc.dump()));
  EXPECT_EQ(names.exit_code, 2) << names.output;
  EXPECT_TRUE(contains(names.output, "agents[0].name: agent 'north' is not in scenario 'intersection3'"))
      << names.output;
  // Row counts.
  json short_doc = test::readJson(other);
  short_doc.erase("horizon");
  short_doc["agents"][2]["controls"].erase(49);
  const CliRun rows = runCli("verify " + test::dataPath("t_junction3.yaml") + " " +
                             write("short.json", short_doc.dump()));
  EXPECT_EQ(rows.exit_code, 2) << rows.output;
  EXPECT_TRUE(contains(rows.output, "agents[2].controls: result has 49 control rows, scenario horizon is 50"))
      << rows.output;
  // Syntax, missing files, missing arguments.
  const CliRun syntax = runCli("verify " + test::dataPath("head_on2.yaml") + " " +
                               write("broken.json", "{\n \"agents\": [\n  {\"name\": \"east\",, }]}"));
  EXPECT_EQ(syntax.exit_code, 2) << syntax.output;
  EXPECT_TRUE(contains(syntax.output, "broken.json:3: JSON syntax error")) << syntax.output;
  EXPECT_EQ(runCli("verify " + test::dataPath("head_on2.yaml") + " " + path("missing.json")).exit_code, 2);
  EXPECT_EQ(runCli("verify " + test::dataPath("head_on2.yaml")).exit_code, 2);
  EXPECT_EQ(runCli("verify " + path("missing.yaml") + " " + other).exit_code, 2);
}

// certifyNash uses each agent's own cost, so a non-potential game works: the
// symmetric game's equilibrium is not one when car2 cares less about proximity.
TEST_F(VerifyCli, WorksForAsymmetricGames) {
  const std::string scenario = test::scenarioPath("intersection3.yaml");
  const std::string result = solved(scenario, "i3");
  std::ifstream in(scenario);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::size_t at = text.find("weight: 100.0");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 13, "weight: {car1: 100.0, car2: 20.0, car3: 100.0}");
  const std::string asymmetric = write("asym.yaml", text);
  ASSERT_EQ(runCli("check " + asymmetric).exit_code, 1);  // not a potential game
  const CliRun run = runCli("verify " + asymmetric + " " + result);
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(contains(run.output, "car2 lowers its own cost")) << run.output;
}

TEST_F(VerifyCli, SolveVerifyWritesTheNashBlock) {
  const std::string scenario = test::scenarioPath("intersection3.yaml");
  const std::string out = path("v.json");
  const CliRun run = runCli("solve " + scenario + " --verify -o " + out);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(contains(run.output, "verify: open-loop Nash equilibrium: max gap")) << run.output;
  const json doc = test::readJson(out);
  ASSERT_TRUE(doc.contains("nash")) << doc.dump();
  const json& nash = doc["nash"];
  ASSERT_EQ(nash["gap"].size(), 3u);
  ASSERT_EQ(nash["grad"].size(), 3u);
  // The block is the certificate of the written controls: recompute it in
  // process from the file (the CLI's best-response options: 1e-12, 500 iterations).
  const Game game = loadScenarioFile(scenario);
  SolverOptions certificate_options;
  certificate_options.tolerance = 1e-12;
  certificate_options.max_iterations = 500;
  const NashCertificate expected = certifyNash(game, readResultFile(out, game), certificate_options);
  double largest = 0.0;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(nash["gap"][i].get<double>(), expected.agents[i].gap, 1e-12) << "agent " << i;
    EXPECT_NEAR(nash["grad"][i].get<double>(), expected.agents[i].gradient_norm,
                1e-9 * expected.agents[i].gradient_norm)
        << "agent " << i;
    largest = std::max(largest, nash["gap"][i].get<double>());
  }
  EXPECT_EQ(nash["max_gap"].get<double>(), largest);
  EXPECT_LE(nash["max_gap"].get<double>(), 1e-6);

  // Without --verify the result is as before: no nash block.
  const std::string plain = solved(scenario, "plain");
  EXPECT_FALSE(test::readJson(plain).contains("nash"));
  // An unconverged result shows a gap (and exits 1, as a failing certificate does).
  const CliRun early = runCli("solve " + scenario + " --max-iterations 2 --verify -o " + path("early.json"));
  EXPECT_EQ(early.exit_code, 1) << early.output;
  EXPECT_GT(test::readJson(path("early.json"))["nash"]["max_gap"].get<double>(), 1e-4);
  // And verify agrees with the block it wrote.
  EXPECT_EQ(runCli("verify --quiet " + scenario + " " + path("early.json")).exit_code, 1);
}

TEST_F(VerifyCli, Help) {
  const CliRun run = runCli("verify --help");
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_TRUE(contains(run.output, "--tolerance")) << run.output;
  EXPECT_TRUE(contains(runCli("--help").output, "verify"));
}

}  // namespace
}  // namespace pilqr

namespace pilqr {
namespace {

// `pilqr verify --feedback`: the feedback certificate with the result's gains.
TEST(VerifyFeedbackCli, FeedbackResultIsCertifiedOnlyWithItsGains) {
  const std::string scenario = test::scenarioPath("intersection3.yaml");
  const fs::path dir = fs::temp_directory_path() / ("pilqr_verify_feedback_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string with_gains = (dir / "fb.json").string(), without = (dir / "fb_nogains.json").string();
  const std::string solve = "solve " + scenario + " --quiet --solver ilqgames --equilibrium feedback -o ";
  ASSERT_EQ(runCli(solve + with_gains + " --gains").exit_code, 0);
  ASSERT_EQ(runCli(solve + without).exit_code, 0);

  const CliRun feedback = runCli("verify " + scenario + " " + with_gains + " --feedback");
  EXPECT_EQ(feedback.exit_code, 0) << feedback.output;
  EXPECT_TRUE(contains(feedback.output, "verdict: feedback Nash equilibrium")) << feedback.output;
  // The same answer is no open-loop equilibrium.
  EXPECT_EQ(runCli("verify " + scenario + " " + with_gains + " -q").exit_code, 1);

  // With the gains zeroed the others play open loop: no longer certified.
  json doc = test::readJson(with_gains);
  for (auto& agent : doc["agents"])
    for (auto& K : agent["gains"])
      for (auto& row : K)
        for (auto& v : row) v = 0.0;
  const std::string zeroed = (dir / "fb_zero.json").string();
  std::ofstream(zeroed) << doc.dump();
  EXPECT_EQ(runCli("verify " + scenario + " " + zeroed + " --feedback -q").exit_code, 1);

  const CliRun missing = runCli("verify " + scenario + " " + without + " --feedback");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_TRUE(contains(missing.output, "agents[0].gains: missing")) << missing.output;
  doc["agents"][1]["gains"][3][0][2] = "x";
  const std::string bad = (dir / "fb_bad.json").string();
  std::ofstream(bad) << doc.dump();
  const CliRun malformed = runCli("verify " + scenario + " " + bad + " --feedback");
  EXPECT_EQ(malformed.exit_code, 2) << malformed.output;
  EXPECT_TRUE(contains(malformed.output, "agents[1].gains[3][0][2]: not a finite number")) << malformed.output;
  fs::remove_all(dir);
}

// `pilqr solve --verify` on a feedback solve runs the feedback certificate,
// as `pilqr verify --feedback` does (the open-loop one fails a feedback
// equilibrium: it once made every such solve exit 1).
TEST(VerifyFeedbackCli, SolveVerifyCertifiesAFeedbackSolveAsFeedback) {
  const std::string scenario = test::scenarioPath("intersection3.yaml");
  const fs::path dir = fs::temp_directory_path() / ("pilqr_solve_verify_feedback_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string out = (dir / "fb.json").string();
  const CliRun run = runCli("solve " + scenario + " --solver ilqgames --equilibrium feedback --gains --verify -o " + out);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(contains(run.output, "verify: feedback Nash equilibrium")) << run.output;
  const json doc = test::readJson(out);
  ASSERT_TRUE(doc.contains("nash")) << doc.dump();
  EXPECT_TRUE(doc["nash"]["holds"].get<bool>());
  EXPECT_TRUE(doc["nash"]["feedback"].get<bool>());
  // The block agrees with pilqr verify --feedback on the written result, and the
  // open-loop certificate of the same controls does not hold.
  EXPECT_EQ(runCli("verify " + scenario + " " + out + " --feedback -q").exit_code, 0);
  EXPECT_EQ(runCli("verify " + scenario + " " + out + " -q").exit_code, 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pilqr
