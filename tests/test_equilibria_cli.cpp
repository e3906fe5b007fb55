// SPDX-License-Identifier: BSD-3-Clause
// `pilqr solve --equilibria N`, `--select`, `pilqr verify` of the listed
// equilibria, `pilqr mpc --equilibria` and `pilqr bench equilibria`: the JSON
// the issue pins, each entry checked as an ordinary result, and the errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "pilqr/game/objective.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/io/result_reader.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::CliRun;
using test::runCli;

using pilqr::test::contains;

class EquilibriaCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pilqr_equilibria_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  fs::path dir_;
  const std::string intersection_ = test::scenarioPath("intersection3.yaml");
};

TEST_F(EquilibriaCli, ListsDistinctCertifiedEquilibriaWithTheLowestOnTop) {
  const CliRun run = runCli("solve " + intersection_ + " --equilibria 8 --threads 2 -o " + path("r.json"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(contains(run.output, "equilibria (")) << run.output;
  EXPECT_TRUE(contains(run.output, "selected #0 (lowest_potential)")) << run.output;
  const json doc = test::readJson(path("r.json"));
  const Game game = loadScenarioFile(intersection_);
  const json& list = doc.at("equilibria");
  ASSERT_GE(list.size(), 2u);
  ASSERT_LE(list.size(), 8u);
  EXPECT_EQ(doc.at("selection").at("rule"), "lowest_potential");
  EXPECT_EQ(doc.at("selection").at("selected"), 0);
  EXPECT_EQ(doc.at("enumeration").at("found"), list.size());
  // The top level is the lowest, as an ordinary result: its potential and controls are entry 0's.
  EXPECT_EQ(doc.at("potential").get<double>(), list[0].at("potential").get<double>());
  EXPECT_EQ(doc.at("agents")[0].at("controls"), list[0].at("agents")[0].at("controls"));
  EXPECT_TRUE(doc.contains("topology"));
  for (size_t e = 0; e < list.size(); ++e) {
    const json& entry = list[e];
    if (e > 0) EXPECT_GT(entry.at("potential").get<double>(), list[e - 1].at("potential").get<double>());
    EXPECT_EQ(entry.at("status"), "converged");
    EXPECT_EQ(entry.at("certified"), true);
    for (const json& a : entry.at("agents")) {
      EXPECT_EQ(a.at("states").size(), static_cast<size_t>(game.horizon + 1));
      EXPECT_EQ(a.at("controls").size(), static_cast<size_t>(game.horizon));
      EXPECT_TRUE(a.at("cost").is_number());
    }
    ASSERT_FALSE(entry.at("topology").empty());
    for (const json& pair : entry.at("topology")) {
      EXPECT_EQ(pair.at("agents").size(), 2u);
      EXPECT_TRUE(pair.at("first").is_string()) << "every pair of the intersection crosses paths";
      EXPECT_TRUE(pair.at("side") == "left" || pair.at("side") == "right");
      EXPECT_TRUE(pair.at("turn") == "clockwise" || pair.at("turn") == "counter_clockwise");
      EXPECT_TRUE(pair.at("says").is_string());
    }
    // Written back exactly as it is, an ordinary result: the reader takes it
    // without a warning (scenario, dt, horizon, integrator are its own),
    // pilqr verify certifies it (exit 0), and so does certifyNash here.
    for (const char* key : {"scenario", "dt", "horizon", "integrator", "solver", "min_distance"})
      EXPECT_TRUE(entry.contains(key)) << "entry " << e << " lacks " << key;
    EXPECT_EQ(entry.at("scenario"), doc.at("scenario"));
    const std::string file = write("entry" + std::to_string(e) + ".json", entry.dump());
    const CliRun verify = runCli("verify -q " + intersection_ + " " + file);
    EXPECT_EQ(verify.exit_code, 0) << "entry " << e << "\n" << verify.output;
    std::vector<std::string> warnings;
    Trajectory t;
    t.u = readResultFile(file, game, &warnings).u;
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    t.x = rollout(game, t.u);
    EXPECT_NEAR(potentialCost(game, t), entry.at("potential").get<double>(), 1e-9 * entry.at("potential").get<double>());
    SolverOptions tight;
    tight.tolerance = 1e-12;
    tight.max_iterations = 500;
    EXPECT_TRUE(certifyNash(game, t, tight).holds(1e-6)) << "entry " << e;
  }
}

TEST_F(EquilibriaCli, ConstrainedEntriesAreOrdinaryConstrainedResults) {
  const std::string limits = test::scenarioPath("intersection3_limits.yaml");
  ASSERT_EQ(runCli("solve " + limits + " --equilibria 3 --threads 2 -q -o " + path("l.json")).exit_code, 0);
  const json doc = test::readJson(path("l.json"));
  const json& list = doc.at("equilibria");
  ASSERT_GE(list.size(), 2u);
  for (size_t e = 0; e < list.size(); ++e) {
    const json& entry = list[e];
    // The constraint block of an ordinary constrained result, measured on this entry's own solution.
    ASSERT_TRUE(entry.contains("constraints")) << "entry " << e;
    EXPECT_TRUE(entry.at("constraints").at("max_violation").is_number()) << "entry " << e;
    EXPECT_LE(entry.at("constraints").at("max_violation").get<double>(),
              entry.at("constraints").at("tolerance").get<double>());
    const std::string file = write("limits" + std::to_string(e) + ".json", entry.dump());
    const CliRun verify = runCli("verify -q " + limits + " " + file);
    EXPECT_EQ(verify.exit_code, 0) << "entry " << e << "\n" << verify.output;
  }
  // A certificate's verdict belongs to the entry: two entries differ in their controls.
  EXPECT_NE(list[0].at("agents")[0].at("controls"), list[1].at("agents")[0].at("controls"));
}

TEST_F(EquilibriaCli, VerifyCertifiesEveryListedEquilibrium) {
  ASSERT_EQ(runCli("solve " + intersection_ + " --equilibria 4 -q -o " + path("r.json")).exit_code, 0);
  const CliRun run = runCli("verify " + intersection_ + " " + path("r.json"));
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(contains(run.output, "listed equilibria: 4")) << run.output;
  EXPECT_TRUE(contains(run.output, "verdict (listed): all 4 are open-loop Nash equilibria")) << run.output;
  // One entry's controls bent: verify fails and names it.
  json doc = test::readJson(path("r.json"));
  auto& controls = doc["equilibria"][2]["agents"][0]["controls"];
  for (size_t k = 0; k < controls.size(); ++k)
    controls[k][0] = controls[k][0].get<double>() + 0.3 * std::sin(0.5 * static_cast<double>(k));
  const CliRun bent = runCli("verify " + intersection_ + " " + write("bent.json", doc.dump()));
  EXPECT_EQ(bent.exit_code, 1) << bent.output;
  EXPECT_TRUE(contains(bent.output, "verdict: open-loop Nash equilibrium")) << "the top level still holds";
  EXPECT_TRUE(contains(bent.output, "verdict (listed): 1 of 4 fail: #2")) << bent.output;
  // A malformed entry is bad input naming its path.
  doc = test::readJson(path("r.json"));
  doc["equilibria"][1]["agents"][2]["controls"].erase(0);
  const CliRun malformed = runCli("verify " + intersection_ + " " + write("malformed.json", doc.dump()));
  EXPECT_EQ(malformed.exit_code, 2) << malformed.output;
  EXPECT_TRUE(contains(malformed.output, "equilibria[1].agents[2].controls")) << malformed.output;
}

TEST_F(EquilibriaCli, SelectionRules) {
  ASSERT_EQ(runCli("solve " + intersection_ + " --equilibria 6 -q --select agent:car2 -o " + path("car2.json")).exit_code, 0);
  const json doc = test::readJson(path("car2.json"));
  const json& list = doc.at("equilibria");
  const int selected = doc.at("selection").at("selected").get<int>();
  EXPECT_EQ(doc.at("selection").at("rule"), "agent");
  EXPECT_EQ(doc.at("selection").at("agent"), "car2");
  for (const json& e : list) EXPECT_GE(e.at("agents")[1].at("cost").get<double>(), list[selected].at("agents")[1].at("cost").get<double>());
  EXPECT_EQ(doc.at("agents")[1].at("cost"), list[selected].at("agents")[1].at("cost"));
  // closest: a previous plan that is entry 3 itself selects entry 3.
  json previous = list[3];
  previous["scenario"] = "intersection3";
  const std::string prev = write("prev.json", previous.dump());
  ASSERT_EQ(runCli("solve " + intersection_ + " --equilibria 6 -q --select closest:" + prev + " -o " + path("c.json")).exit_code, 0);
  const json closest = test::readJson(path("c.json"));
  EXPECT_EQ(closest.at("selection").at("rule"), "closest");
  EXPECT_NEAR(closest.at("potential").get<double>(), list[3].at("potential").get<double>(), 1e-6 * list[3].at("potential").get<double>());
  ASSERT_EQ(runCli("solve " + intersection_ + " --equilibria 6 -q --select total_cost -o " + path("t.json")).exit_code, 0);
  const json total = test::readJson(path("t.json"));
  auto sum = [](const json& e) {
    double s = 0.0;
    for (const json& a : e.at("agents")) s += a.at("cost").get<double>();
    return s;
  };
  const json& chosen = total.at("equilibria")[total.at("selection").at("selected").get<int>()];
  for (const json& e : total.at("equilibria")) EXPECT_GE(sum(e), sum(chosen) - 1e-9);
}

TEST_F(EquilibriaCli, BadUseIsExitTwoNamingTheFlag) {
  auto expect = [&](const std::string& args, const std::string& part) {
    const CliRun run = runCli(args);
    EXPECT_EQ(run.exit_code, 2) << args << "\n" << run.output;
    EXPECT_TRUE(contains(run.output, part)) << args << "\n" << run.output;
  };
  expect("solve " + intersection_ + " --equilibria 0", "--equilibria");
  expect("solve " + intersection_ + " --equilibria x", "--equilibria");
  expect("solve " + intersection_ + " --select total_cost", "--select chooses among equilibria");
  expect("solve " + intersection_ + " --equilibria 2 --select best", "--select");
  expect("solve " + intersection_ + " --equilibria 2 --select agent:truck", "no agent 'truck'");
  expect("solve " + intersection_ + " --equilibria 2 --select closest:" + path("missing.json"), "missing.json");
  expect("solve " + intersection_ + " --equilibria 2 --solver ilqgames", "--solver ilqgames");
  expect("solve " + intersection_ + " --equilibria 2 --mode decentralized", "--mode decentralized");
  expect("solve " + test::dataPath("asymmetric_merge3.yaml") + " --equilibria 2", "--symmetrize");
  expect("mpc " + intersection_ + " --equilibria 0", "--equilibria");
  expect("mpc " + intersection_ + " --equilibria 2 --switch-margin -1", "--switch-margin");
  // The symmetrized game is a potential game: that one works.
  EXPECT_EQ(runCli("solve " + test::dataPath("asymmetric_merge3.yaml") + " --equilibria 2 --symmetrize -q").exit_code, 0);
}

TEST_F(EquilibriaCli, TheDefaultSolveWritesNoneOfIt) {
  ASSERT_EQ(runCli("solve " + intersection_ + " -q -o " + path("plain.json")).exit_code, 0);
  const json doc = test::readJson(path("plain.json"));
  for (const char* key : {"equilibria", "selection", "enumeration", "topology"}) EXPECT_FALSE(doc.contains(key)) << key;
}

TEST_F(EquilibriaCli, MpcReportsTopologySwitches) {
  const CliRun plain = runCli("mpc " + intersection_ + " --noise 0.02 --goal-tolerance 0.5 --no-plans -o " + path("plain.run.json"));
  EXPECT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_TRUE(contains(plain.output, "topology switches ")) << plain.output;
  const json run = test::readJson(path("plain.run.json"));
  EXPECT_TRUE(run.at("topology").at("switches").is_number_integer());
  EXPECT_EQ(run.at("topology").at("alternatives"), 0);
  const CliRun consistent =
      runCli("mpc " + intersection_ + " --noise 0.02 --goal-tolerance 0.5 --equilibria 3 --switch-margin 0.1 -o " + path("c.run.json"));
  EXPECT_EQ(consistent.exit_code, 0) << consistent.output;
  EXPECT_TRUE(contains(consistent.output, "3 other classes solved per replan")) << consistent.output;
  const json c = test::readJson(path("c.run.json"));
  EXPECT_EQ(c.at("topology").at("alternatives"), 3);
  EXPECT_EQ(c.at("topology").at("switch_margin"), 0.1);
  EXPECT_EQ(c.at("topology").at("switches"), 0);
  EXPECT_TRUE(c.at("plans")[0].contains("switched_pairs"));
}

TEST_F(EquilibriaCli, BenchPrintsTheComparisonAndWritesCrossings) {
  const CliRun bench = runCli("bench equilibria --crossings none --restarts 16 --repeats 1");
  EXPECT_EQ(bench.exit_code, 0) << bench.output;
  EXPECT_TRUE(contains(bench.output, "intersection3")) << bench.output;
  EXPECT_TRUE(contains(bench.output, "rel. gap")) << bench.output;
  const CliRun written = runCli("bench equilibria --write-crossing 4 2 " + path("c4.yaml"));
  ASSERT_EQ(written.exit_code, 0) << written.output;
  const Game crossing = loadScenarioFile(path("c4.yaml"));
  EXPECT_EQ(crossing.agentCount(), 4);
  const CliRun solved = runCli("solve " + path("c4.yaml") + " --equilibria 3 -q -o " + path("c4.json"));
  EXPECT_EQ(solved.exit_code, 0) << solved.output;
  EXPECT_GE(test::readJson(path("c4.json")).at("equilibria").size(), 2u);
  EXPECT_EQ(runCli("bench equilibria --write-crossing 1 2 " + path("x.yaml")).exit_code, 2);
}

}  // namespace
}  // namespace pilqr
