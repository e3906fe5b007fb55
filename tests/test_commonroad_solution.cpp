// SPDX-License-Identifier: BSD-3-Clause
// The scene's origin (`commonroad:` block: loader, result, evaluation) and the
// CommonRoad solution export (`pilqr export commonroad`), its XML read back
// with pugixml and compared with the result JSON state by state.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <sstream>

#include "pilqr/io/commonroad.hpp"
#include "pilqr/io/commonroad_evaluation.hpp"
#include "pilqr/io/commonroad_solution.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "test_support.hpp"

namespace {

using nlohmann::json;
using pilqr::test::runCli;

const std::string kData = std::string(PILQR_TEST_DATA_DIR) + "/commonroad/";

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("pilqr_solution_" + name);
  std::filesystem::create_directories(dir);
  return dir;
}

json readJson(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const pilqr::InputError& e) {
    return e.what();
  }
  return "";
}

// A result of two agents: a unicycle ego (turning, one knot slower than the steering threshold) and a double
// integrator, with a commonroad block.
json result(const std::string& ego_dynamics = "unicycle") {
  json ego = {{"name", "ego"}, {"dynamics", ego_dynamics}};
  ego["states"] = {{0.0, 0.0, 0.0, 10.0}, {1.0, 0.05, 0.1, 10.5}, {2.1, 0.2, 0.25, 0.05}, {3.0, 0.5, 0.3, 9.0}};
  ego["controls"] = {{1.0, 5.0}, {-0.5, 2.0}, {0.2, 0.0}};
  json walker = {{"name", "walker"}, {"dynamics", "double_integrator"}};
  walker["states"] = {{5.0, 5.0, 1.0, -1.0}, {5.1, 4.9, 1.0, -1.0}, {5.2, 4.8, 1.0, -1.0}, {5.3, 4.7, 1.0, -1.0}};
  walker["controls"] = {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}};
  return {{"scenario", "Scene-1"},
          {"dt", 0.1},
          {"solve_time_ms", 12.5},
          {"agents", {ego, walker}},
          {"commonroad",
           {{"benchmark_id", "ZAM_Test-1_1_T-1"},
            {"version", "2020a"},
            {"planning_problem", 42},
            {"t0", 7},
            {"t0_s", 0.7},
            {"dt", 0.1},
            {"agents", {{"ego", {{"planning_problem", 42}, {"length", 4.5}, {"width", 1.8}}}}}}}};
}

pilqr::PlannedScene scene(const json& doc) { return pilqr::readPlannedSceneString(doc.dump(), "r.json"); }

pugi::xml_node parsed(pugi::xml_document& doc, const std::string& xml) {
  const pugi::xml_parse_result ok = doc.load_string(xml.c_str());
  EXPECT_TRUE(ok) << ok.description();
  return doc.child("CommonRoadSolution");
}

double field(pugi::xml_node state, const char* name) {
  const pugi::xml_node n = state.child(name);
  EXPECT_TRUE(n) << "no <" << name << ">";
  return std::stod(n.text().get());
}

TEST(CommonRoadSolution, KinematicSingleTrackStatesAreTheResultsWithTheSteeringOfTheYawRate) {
  const json doc = result();
  pilqr::CommonRoadSolutionOptions options;
  const pilqr::CommonRoadSolution solution = pilqr::commonRoadSolution(scene(doc), options);
  pugi::xml_document xml;
  const pugi::xml_node root = parsed(xml, pilqr::commonRoadSolutionXml(solution));
  EXPECT_STREQ(root.attribute("benchmark_id").value(), "KS2:SM1:ZAM_Test-1_1_T-1:2020a");
  EXPECT_DOUBLE_EQ(root.attribute("computation_time").as_double(), 0.0125);
  const pugi::xml_node trajectory = root.child("ksTrajectory");
  ASSERT_TRUE(trajectory);
  EXPECT_EQ(trajectory.attribute("planningProblem").as_int(), 42);
  const double wheelbase = 1.156 + 1.422;  // BMW 320i, vehicle type 2
  double held = 0.0;
  int k = 0;
  for (pugi::xml_node s = trajectory.child("ksState"); s; s = s.next_sibling("ksState"), ++k) {
    ASSERT_LT(k, 4);
    const auto& x = doc["agents"][0]["states"][k];
    EXPECT_EQ(field(s, "x"), x[0].get<double>());  // written round-trip exact
    EXPECT_EQ(field(s, "y"), x[1].get<double>());
    EXPECT_EQ(field(s, "orientation"), x[2].get<double>());
    EXPECT_EQ(field(s, "velocity"), x[3].get<double>());
    EXPECT_EQ(std::stoi(s.child("time").text().get()), 7 + k) << "time steps count from the result's t0";
    // The yaw rate is the control ω (the last knot repeats the last control); below 0.1 m/s the angle is held.
    const double omega = doc["agents"][0]["controls"][std::min(k, 2)][0].get<double>();
    const double v = x[3].get<double>();
    if (std::abs(v) > 0.1) held = std::atan(wheelbase * omega / v);
    EXPECT_NEAR(field(s, "steeringAngle"), held, 1e-15) << "knot " << k;
  }
  EXPECT_EQ(k, 4);
}

TEST(CommonRoadSolution, BicycleSteeringIsItsControlAndPointMassVelocitiesItsHeading) {
  const json doc = result("bicycle");
  const pilqr::CommonRoadSolution ks = pilqr::commonRoadSolution(scene(doc), {});
  for (std::size_t k = 0; k < ks.states.size(); ++k)
    EXPECT_EQ(ks.states[k].steering_angle, doc["agents"][0]["controls"][std::min<std::size_t>(k, 2)][0].get<double>());

  pilqr::CommonRoadSolutionOptions pm;
  pm.vehicle_model = "PM";
  pm.vehicle_type = 3;
  pm.planning_problem = 9;  // the flag over the result's
  const pilqr::CommonRoadSolution solution = pilqr::commonRoadSolution(scene(doc), pm);
  pugi::xml_document xml;
  const pugi::xml_node root = parsed(xml, pilqr::commonRoadSolutionXml(solution));
  EXPECT_STREQ(root.attribute("benchmark_id").value(), "PM3:JB1:ZAM_Test-1_1_T-1:2020a");
  const pugi::xml_node trajectory = root.child("pmTrajectory");
  EXPECT_EQ(trajectory.attribute("planningProblem").as_int(), 9);
  int k = 0;
  for (pugi::xml_node s = trajectory.child("pmState"); s; s = s.next_sibling("pmState"), ++k) {
    const auto& x = doc["agents"][0]["states"][k];
    const double theta = x[2].get<double>(), v = x[3].get<double>();
    EXPECT_EQ(field(s, "x"), x[0].get<double>());
    EXPECT_EQ(field(s, "y"), x[1].get<double>());
    EXPECT_NEAR(field(s, "xVelocity"), v * std::cos(theta), 1e-14);
    EXPECT_NEAR(field(s, "yVelocity"), v * std::sin(theta), 1e-14);
    EXPECT_FALSE(s.child("orientation")) << "a point-mass state has no orientation";
  }
  EXPECT_EQ(k, 4);

  pilqr::CommonRoadSolutionOptions walker;
  walker.agent = "walker";
  const pilqr::CommonRoadSolution w = pilqr::commonRoadSolution(scene(doc), walker);
  EXPECT_EQ(w.vehicle_model, "PM") << "a double integrator has no heading: PM by default";
  EXPECT_EQ(w.states[2].x_velocity, 1.0);
  EXPECT_EQ(w.states[2].y_velocity, -1.0);
}

TEST(CommonRoadSolution, ErrorsNameTheFlagOrField) {
  const json doc = result();
  pilqr::CommonRoadSolutionOptions o;
  o.agent = "car_1";
  EXPECT_NE(errorOf([&] { pilqr::commonRoadSolution(scene(doc), o); }).find(
                "--agent: the result has no agent 'car_1' (its agents: ego, walker)"),
            std::string::npos);
  o = {};
  o.agent = "walker";
  o.vehicle_model = "KS";
  EXPECT_NE(errorOf([&] { pilqr::commonRoadSolution(scene(doc), o); }).find("--vehicle-model: a kinematic single-track"),
            std::string::npos);
  o = {};
  o.vehicle_model = "PM";
  o.cost_function = "SM1";
  EXPECT_NE(errorOf([&] { pilqr::commonRoadSolution(scene(doc), o); }).find("--cost-function: CommonRoad scores a "
                                                                            "point-mass solution by JB1, WX1, MW1"),
            std::string::npos);
  o = {};
  o.cost_function = "XX9";
  EXPECT_NE(errorOf([&] { pilqr::commonRoadSolution(scene(doc), o); }).find("unknown cost function 'XX9'"),
            std::string::npos);
  json other = doc;
  other["commonroad"].erase("planning_problem");
  EXPECT_NE(errorOf([&] { pilqr::commonRoadSolution(scene(other), {}); }).find("--planning-problem: the result names "),
            std::string::npos);
  other = doc;
  other["dt"] = 0.2;
  EXPECT_NE(errorOf([&] { pilqr::commonRoadSolution(scene(other), {}); }).find("dt: the result's time step 0.2"),
            std::string::npos);
  other = doc;
  other.erase("commonroad");
  o = {};
  o.planning_problem = 3;
  const pilqr::CommonRoadSolution plain = pilqr::commonRoadSolution(scene(other), o);
  EXPECT_EQ(plain.benchmark_id, "KS2:SM1:Scene-1:2020a") << "without a block: the result's scenario name";
  EXPECT_EQ(plain.states.front().time, 0);
  ASSERT_EQ(plain.warnings.size(), 1u);
}

// --- the scene's origin: loader, result, evaluation -------------------------------------------------------

const char* kScenario = R"(name: s
dt: 0.1
horizon: 3
commonroad:
  benchmark_id: ZAM_Test-1_1_T-1
  planning_problem: 4
  t0: 12
  t0_s: 1.2
  dt: 0.1
  others: interactive
  agents:
    ego: {planning_problem: 4, length: 4.5, width: 1.8}
    car_7: {obstacle_id: 7, type: car, length: 4, width: 2}
agents:
  - {name: ego, dynamics: unicycle, x0: [0, 0, 0, 1], goal: [3, 0, 0, 1], Q: [0, 1, 0, 1], R: [1, 1]}
  - {name: car_7, dynamics: unicycle, x0: [0, 5, 0, 1], goal: [3, 5, 0, 1], Q: [0, 1, 0, 1], R: [1, 1]}
)";

std::string loadError(const std::string& from, const std::string& to) {
  std::string text = kScenario;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  return errorOf([&] { pilqr::loadScenarioString(text, "s.yaml"); });
}

TEST(SceneOrigin, LoaderReadsTheBlockAndNamesTheBadField) {
  const pilqr::Game game = pilqr::loadScenarioString(kScenario, "s.yaml");
  ASSERT_TRUE(game.origin);
  EXPECT_EQ(game.origin->benchmark_id, "ZAM_Test-1_1_T-1");
  EXPECT_EQ(game.origin->t0, 12);
  EXPECT_DOUBLE_EQ(game.origin->t0_s, 1.2);
  ASSERT_EQ(game.origin->agents.size(), 2u);
  EXPECT_EQ(game.origin->agents[1].obstacle_id, 7);
  EXPECT_EQ(game.origin->agents[1].type, "car");

  EXPECT_NE(loadError("t0_s: 1.2", "t0_s: 1.3").find("commonroad.t0_s: is 1.3 s, but step t0 = 12 at dt = 0.1 s"),
            std::string::npos);
  EXPECT_NE(loadError("    car_7: {", "    car_8: {").find("commonroad.agents.car_8: no agent of the scenario is "
                                                           "named 'car_8'"),
            std::string::npos);
  EXPECT_NE(loadError("obstacle_id: 7", "obstacle_id: 8").find("commonroad.agents.car_7.obstacle_id: obstacle 8 "
                                                               "disagrees with the id 7"),
            std::string::npos);
  EXPECT_NE(loadError("  t0: 12", "  t0: -1").find("commonroad.t0: must be an integer >= 0"), std::string::npos);
  EXPECT_NE(loadError("  dt: 0.1\n  others", "  others").find("commonroad: missing"), std::string::npos);
  EXPECT_NE(loadError("others: interactive", "others: sometimes").find("commonroad.others: must be 'interactive' or"),
            std::string::npos);
  EXPECT_NE(loadError("length: 4, width: 2", "length: 4").find("length and width come together"), std::string::npos);
  EXPECT_NE(loadError("  planning_problem: 4\n", "  planning_problem: 4\n  origin: x\n").find("commonroad.origin"),
            std::string::npos);
}

TEST(SceneOrigin, SolveCopiesTheBlockAndEvaluateTakesItsT0) {
  // An imported scene at t0 = 10: the result carries the block, the evaluation reads t0 from it.
  const auto dir = scratch("origin");
  const std::string xml = kData + "ZAM_Tutorial-1_2_T-1.xml";
  const std::string yaml = (dir / "s.yaml").string(), out = (dir / "r.json").string();
  auto run = runCli("import commonroad " + xml + " -o " + yaml + " --horizon-s 1 --t0 10 -q");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const pilqr::Game game = pilqr::loadScenarioFile(yaml);
  ASSERT_TRUE(game.origin);
  EXPECT_EQ(game.origin->t0, 10);
  EXPECT_EQ(game.origin->benchmark_id, pilqr::readCommonRoadFile(xml).benchmark_id);
  EXPECT_EQ(game.origin->planning_problem, 100);
  for (const auto& a : game.origin->agents) {
    ASSERT_TRUE(a.length && a.width) << a.name;
    if (a.name == "ego") EXPECT_EQ(a.planning_problem, 100);
    else EXPECT_EQ(a.name, a.type + "_" + std::to_string(*a.obstacle_id));
  }
  EXPECT_EQ(game.origin->agents.size(), game.agents.size());
  run = runCli("solve " + yaml + " -o " + out + " -q");
  ASSERT_LE(run.exit_code, 1) << run.output;
  const json doc = readJson(out);
  ASSERT_TRUE(doc.contains("commonroad"));
  EXPECT_EQ(doc["commonroad"]["t0"], 10);
  EXPECT_DOUBLE_EQ(doc["commonroad"]["t0_s"].get<double>(), 10 * game.dt);
  EXPECT_EQ(doc["commonroad"]["planning_problem"], 100);
  EXPECT_EQ(doc["commonroad"]["agents"]["ego"]["width"].get<double>(), *game.origin->agents[0].width);

  const pilqr::CommonRoadScenario recording = pilqr::readCommonRoadFile(xml);
  const pilqr::CommonRoadEvaluation ev = pilqr::evaluateAgainstRecording(recording, pilqr::readPlannedScene(out));
  EXPECT_EQ(ev.t0, 10);
  EXPECT_EQ(ev.t0_from, "result");
  run = runCli("evaluate commonroad " + xml + " " + out + " --t0 3");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--t0: step 3 disagrees with the result's commonroad.t0 = 10"), std::string::npos)
      << run.output;
  run = runCli("evaluate commonroad " + xml + " " + out + " --t0 10 -q");
  EXPECT_EQ(run.exit_code, 0) << run.output;

  // An old result (no block) keeps working, knot 0 at step 0 unless --t0 says otherwise.
  json old = doc;
  old.erase("commonroad");
  std::ofstream((dir / "old.json").string()) << old.dump();
  const pilqr::PlannedScene old_scene = pilqr::readPlannedScene((dir / "old.json").string());
  EXPECT_EQ(pilqr::evaluateAgainstRecording(recording, old_scene).t0_from, "default");
  pilqr::EvaluationOptions flag;
  flag.t0 = 10;
  EXPECT_EQ(pilqr::evaluateAgainstRecording(recording, old_scene, flag).t0, 10);
}

TEST(CommonRoadSolutionCli, TheWrittenFileHoldsEveryStateOfTheResult) {
  const auto dir = scratch("cli");
  const std::string xml = kData + "ZAM_Tutorial-1_2_T-1.xml";
  const std::string yaml = (dir / "s.yaml").string(), out = (dir / "r.json").string();
  const std::string solution = (dir / "solution.xml").string();
  ASSERT_EQ(runCli("import commonroad " + xml + " -o " + yaml + " --horizon-s 2 --others recorded -q").exit_code, 0);
  ASSERT_LE(runCli("solve " + yaml + " -o " + out + " -q").exit_code, 1);
  auto run = runCli("export commonroad " + out + " --agent ego -o " + solution);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string id = pilqr::readCommonRoadFile(xml).benchmark_id;  // ZAM_Tutorial-1_1_T-1 in the file
  EXPECT_NE(run.output.find("KS2:SM1:" + id + ":2020a, planning problem 100"), std::string::npos) << run.output;
  const json doc = readJson(out);
  const json* ego = nullptr;
  for (const auto& a : doc["agents"])
    if (a["name"] == "ego") ego = &a;
  ASSERT_NE(ego, nullptr);
  pugi::xml_document file;
  ASSERT_TRUE(file.load_file(solution.c_str()));
  const pugi::xml_node trajectory = file.child("CommonRoadSolution").child("ksTrajectory");
  EXPECT_EQ(trajectory.attribute("planningProblem").as_int(), 100);
  std::size_t k = 0;
  for (pugi::xml_node s = trajectory.child("ksState"); s; s = s.next_sibling("ksState"), ++k) {
    ASSERT_LT(k, (*ego)["states"].size());
    const auto& x = (*ego)["states"][k];
    EXPECT_EQ(field(s, "x"), x[0].get<double>());
    EXPECT_EQ(field(s, "y"), x[1].get<double>());
    EXPECT_EQ(field(s, "orientation"), x[2].get<double>());
    EXPECT_EQ(field(s, "velocity"), x[3].get<double>());
    EXPECT_EQ(std::stoi(s.child("time").text().get()), static_cast<int>(k));
    EXPECT_TRUE(std::isfinite(field(s, "steeringAngle")));
  }
  EXPECT_EQ(k, (*ego)["states"].size());

  // Errors: an unknown agent lists the names (2), a result without states (2), an unwritable path (3).
  run = runCli("export commonroad " + out + " --agent car_1 -o " + solution);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("the result has no agent 'car_1' (its agents: ego)"), std::string::npos) << run.output;
  json stateless = doc;
  stateless["agents"][0]["states"] = json::array();
  std::ofstream((dir / "stateless.json").string()) << stateless.dump();
  run = runCli("export commonroad " + (dir / "stateless.json").string() + " -o " + solution);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("agents[0].states: must be a non-empty array"), std::string::npos) << run.output;
  run = runCli("export commonroad " + out + " -o /nonexistent-dir/solution.xml");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  run = runCli("export commonroad " + out + " --vehicle-model ST -o " + solution);
  EXPECT_EQ(run.exit_code, 2) << run.output;
}

}  // namespace
