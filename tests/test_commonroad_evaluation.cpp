// SPDX-License-Identifier: BSD-3-Clause
// pilqr evaluate commonroad: a result made of the recording itself (errors 0),
// one made of constant velocity (equal to the baseline), other knot spacings
// and start steps, overlaps (new and pre-existing), knots off the road, and
// the command's errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "pilqr/io/commonroad.hpp"
#include "pilqr/io/commonroad_evaluation.hpp"
#include "pilqr/io/input_error.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

using nlohmann::json;


// A unicycle agent named <type>_<id> driving obstacle o's recording from
// step t0, one knot every `every` steps, `knots` knots after the first.
json recordedAgent(const CommonRoadDynamicObstacle& o, int t0, int every, int knots) {
  json states = json::array();
  for (int k = 0; k <= knots; ++k) {
    const CommonRoadState* s = o.stateAt(t0 + k * every);
    if (!s) break;
    states.push_back({s->position.x(), s->position.y(), s->orientation, s->velocity.value_or(0.0)});
  }
  return {{"name", o.type + "_" + std::to_string(o.id)}, {"dynamics", "unicycle"}, {"states", states}};
}

PlannedScene sceneOf(const json& result) { return readPlannedSceneString(result.dump(), "result.json"); }

TEST(CommonRoadEvaluation, TheRecordingItselfHasNoError) {
  const CommonRoadScenario s = readCommonRoadFile(test::commonRoadPath("USA_US101-3_3_T-1.xml"));
  json result = {{"dt", 0.1}, {"agents", json::array()}};
  for (const auto& o : s.dynamic_obstacles) result["agents"].push_back(recordedAgent(o, 0, 1, 30));
  const CommonRoadEvaluation ev = evaluateAgainstRecording(s, sceneOf(result));
  ASSERT_EQ(ev.agents.size(), s.dynamic_obstacles.size());
  EXPECT_TRUE(ev.not_compared.empty());
  for (const AgentEvaluation& a : ev.agents) {
    EXPECT_EQ(a.knots, 30);
    EXPECT_NEAR(a.compared_s, 3.0, 1e-12);
    for (std::size_t h = 0; h < 3; ++h) {
      EXPECT_EQ(*a.plan.ade[h], 0.0);
      EXPECT_EQ(*a.plan.fde[h], 0.0);
      EXPECT_GT(*a.constant_velocity.ade[h], 0.0);  // the recorded drivers do not drive at constant velocity
    }
    EXPECT_EQ(*a.plan.ade_all, 0.0);
  }
  EXPECT_EQ(*ev.mean_plan.ade[2], 0.0);
  EXPECT_TRUE(ev.planned_overlaps.empty());
  EXPECT_EQ(ev.planned_knots, 31 * 12);
}

TEST(CommonRoadEvaluation, ConstantVelocityEqualsTheBaseline) {
  const CommonRoadScenario s = readCommonRoadFile(test::commonRoadPath("FRA_Anglet-1_1_T-1.xml"));
  json result = {{"dt", 0.1}, {"agents", json::array()}};
  for (const auto& o : s.dynamic_obstacles) {
    const CommonRoadState& x0 = o.initial_state;
    const Eigen::Vector2d v = *x0.velocity * Eigen::Vector2d(std::cos(x0.orientation), std::sin(x0.orientation));
    json states = json::array();
    for (int k = 0; k <= 30; ++k) {
      const Eigen::Vector2d p = x0.position + v * (0.1 * k);
      states.push_back({p.x(), p.y(), x0.orientation, *x0.velocity});
    }
    result["agents"].push_back({{"name", o.type + "_" + std::to_string(o.id)}, {"dynamics", "unicycle"},
                                {"states", states}});
  }
  const CommonRoadEvaluation ev = evaluateAgainstRecording(s, sceneOf(result));
  ASSERT_EQ(ev.agents.size(), s.dynamic_obstacles.size());
  for (const AgentEvaluation& a : ev.agents) {
    for (std::size_t h = 0; h < 3; ++h) {
      EXPECT_NEAR(*a.plan.ade[h], *a.constant_velocity.ade[h], 1e-9) << a.name;
      EXPECT_NEAR(*a.plan.fde[h], *a.constant_velocity.fde[h], 1e-9) << a.name;
    }
  }
  EXPECT_NEAR(*ev.mean_plan.ade_all, *ev.mean_constant_velocity.ade_all, 1e-9);
}

TEST(CommonRoadEvaluation, ErrorsAverageOverTheKnotsUpToEachHorizon) {
  // One car on a straight lane at 10 m/s; the plan is 1 m ahead at every knot after the first.
  std::string xml =
      "<commonRoad timeStepSize=\"0.1\" commonRoadVersion=\"2020a\" benchmarkID=\"ZAM_Line-1\">\n"
      "<lanelet id=\"1\"><leftBound><point><x>-10</x><y>2</y></point><point><x>100</x><y>2</y></point></leftBound>"
      "<rightBound><point><x>-10</x><y>-2</y></point><point><x>100</x><y>-2</y></point></rightBound></lanelet>\n"
      "<dynamicObstacle id=\"5\"><type>car</type><shape><rectangle><length>4</length><width>2</width></rectangle>"
      "</shape><initialState><position><point><x>0</x><y>0</y></point></position><orientation><exact>0</exact>"
      "</orientation><time><exact>0</exact></time><velocity><exact>10</exact></velocity></initialState><trajectory>";
  for (int k = 1; k <= 25; ++k)
    xml += "<state><position><point><x>" + std::to_string(k) + "</x><y>0</y></point></position><orientation><exact>0"
           "</exact></orientation><time><exact>" + std::to_string(k) + "</exact></time><velocity><exact>10</exact>"
           "</velocity></state>";
  xml += "</trajectory></dynamicObstacle>\n</commonRoad>\n";
  const CommonRoadScenario s = readCommonRoadString(xml, "line.xml");
  json states = json::array();
  states.push_back({0, 0, 0, 10});
  for (int k = 1; k <= 30; ++k) states.push_back({k + 1.0, 0, 0, 10});  // 1 m ahead
  const json result = {{"dt", 0.1}, {"agents", {{{"name", "car_5"}, {"dynamics", "unicycle"}, {"states", states}}}}};
  const CommonRoadEvaluation ev = evaluateAgainstRecording(s, sceneOf(result));
  ASSERT_EQ(ev.agents.size(), 1u);
  const AgentEvaluation& a = ev.agents[0];
  EXPECT_EQ(a.knots, 25);  // the recording ends at 2.5 s
  EXPECT_DOUBLE_EQ(*a.plan.ade[0], 1.0);
  EXPECT_DOUBLE_EQ(*a.plan.fde[1], 1.0);
  EXPECT_FALSE(a.plan.ade[2].has_value());  // 3 s is not reached
  EXPECT_FALSE(a.plan.fde[2].has_value());
  EXPECT_DOUBLE_EQ(*a.plan.fde_all, 1.0);
  // The recording is constant velocity: the baseline is exact.
  EXPECT_NEAR(*a.constant_velocity.ade_all, 0.0, 1e-12);
  // The second half of the plan 3 m ahead: ADE over 2 s is (10 * 1 + 10 * 3) / 20.
  json late = result;
  for (int k = 11; k <= 30; ++k) late["agents"][0]["states"][k][0] = k + 3.0;
  const CommonRoadEvaluation ev2 = evaluateAgainstRecording(s, sceneOf(late));
  EXPECT_DOUBLE_EQ(*ev2.agents[0].plan.ade[0], 1.0);
  EXPECT_DOUBLE_EQ(*ev2.agents[0].plan.ade[1], 2.0);
  EXPECT_DOUBLE_EQ(*ev2.agents[0].plan.fde[1], 3.0);
}

TEST(CommonRoadEvaluation, KnotsMeetTheRecordingByTime) {
  const CommonRoadScenario s = readCommonRoadFile(test::commonRoadPath("USA_US101-3_3_T-1.xml"));
  const CommonRoadDynamicObstacle& o = s.dynamic_obstacles.front();
  // Every other step (dt 0.2 s), from step 4 given by the flag and by the result's commonroad block.
  json result = {{"dt", 0.2}, {"agents", {recordedAgent(o, 4, 2, 10)}}};
  EvaluationOptions from_step_4;
  from_step_4.t0 = 4;
  CommonRoadEvaluation ev = evaluateAgainstRecording(s, sceneOf(result), from_step_4);
  ASSERT_EQ(ev.agents.size(), 1u);
  EXPECT_EQ(ev.t0_from, "flag");
  EXPECT_EQ(ev.agents[0].knots, 10);
  EXPECT_EQ(*ev.agents[0].plan.ade_all, 0.0);
  result["commonroad"] = {{"t0", 4}};
  ev = evaluateAgainstRecording(s, sceneOf(result));
  EXPECT_EQ(ev.t0_from, "result");
  EXPECT_EQ(*ev.agents[0].plan.ade_all, 0.0);
  // A flag that disagrees with the result's t0 is an error naming both.
  from_step_4.t0 = 0;
  try {
    evaluateAgainstRecording(s, sceneOf(result), from_step_4);
    ADD_FAILURE() << "--t0 0 against the result's commonroad.t0 4 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--t0: step 0 disagrees with the result's commonroad.t0 = 4"),
              std::string::npos)
        << e.what();
  }
  // From step 0 (a result without the block) the same plan is off.
  result.erase("commonroad");
  EXPECT_GT(*evaluateAgainstRecording(s, sceneOf(result), from_step_4).agents[0].plan.ade_all, 1.0);
  result["commonroad"] = {{"t0", 4}};
  // Knots between the steps (dt 0.15 s): the recording is read linearly between them.
  json between = {{"dt", 0.15}, {"agents", json::array()}};
  json states = json::array();
  for (int k = 0; k <= 20; ++k) {
    const double q = 1.5 * k;
    const int lo = static_cast<int>(q);
    const CommonRoadState *a = o.stateAt(lo), *b = o.stateAt(lo + 1);
    const Eigen::Vector2d p = b ? (a->position * (1 - (q - lo)) + b->position * (q - lo)) : a->position;
    states.push_back({p.x(), p.y(), a->orientation, 0.0});
  }
  between["agents"].push_back({{"name", o.type + "_" + std::to_string(o.id)}, {"dynamics", "unicycle"},
                               {"states", states}});
  ev = evaluateAgainstRecording(s, sceneOf(between));
  EXPECT_EQ(ev.agents[0].knots, 20);
  EXPECT_NEAR(*ev.agents[0].plan.ade_all, 0.0, 1e-12);
}

TEST(CommonRoadEvaluation, AgentsWithoutARecordingAreNamed) {
  const CommonRoadScenario s = readCommonRoadFile(test::commonRoadPath("USA_US101-3_3_T-1.xml"));
  const json rows = json::array({{0, 0, 0, 0}, {1, 0, 0, 0}});
  const json result = {{"dt", 0.1},
                       {"agents",
                        {{{"name", "ego"}, {"dynamics", "unicycle"}, {"states", rows}},
                         {{"name", "car_1"}, {"dynamics", "unicycle"}, {"states", rows}},
                         {{"name", "truck_363"}, {"dynamics", "unicycle"}, {"states", rows}}}}};
  EvaluationOptions late;
  late.t0 = 500;
  const CommonRoadEvaluation ev = evaluateAgainstRecording(s, sceneOf(result), late);
  ASSERT_EQ(ev.not_compared.size(), 3u);
  EXPECT_EQ(ev.not_compared[0].second, "no CommonRoad id at the end of its name (<type>_<id>)");
  EXPECT_EQ(ev.not_compared[1].second, "the scenario has no dynamic obstacle 1");
  EXPECT_EQ(ev.not_compared[2].second, "obstacle 363 is recorded at steps 0..31, not at t0 = 500");
  ASSERT_EQ(ev.warnings.size(), 1u);
  EXPECT_EQ(ev.warnings[0], "agent 'truck_363': obstacle 363 is a car, not a truck");
  EXPECT_EQ(ev.unsized, (std::vector<std::string>{"ego", "car_1"}));
}

TEST(CommonRoadEvaluation, OverlapsNewAndPreExisting) {
  const CommonRoadScenario s = readCommonRoadFile(test::commonRoadPath("ZAM_Tutorial-1_2_T-1.xml"));
  ASSERT_EQ(s.dynamic_obstacles.size(), 2u);
  const CommonRoadDynamicObstacle &a = s.dynamic_obstacles[0], &b = s.dynamic_obstacles[1];
  json result = {{"dt", 0.1}, {"agents", {recordedAgent(a, 0, 1, 10), recordedAgent(b, 0, 1, 10)}}};
  EXPECT_TRUE(evaluateAgainstRecording(s, sceneOf(result)).planned_overlaps.empty());
  // b planned on top of a from knot 4 on: a new overlap (the recordings do not overlap).
  for (int k = 4; k <= 10; ++k) result["agents"][1]["states"][k] = result["agents"][0]["states"][k];
  CommonRoadEvaluation ev = evaluateAgainstRecording(s, sceneOf(result));
  ASSERT_EQ(ev.planned_overlaps.size(), 1u);
  EXPECT_EQ(ev.planned_overlaps[0].first_knot, 4);
  EXPECT_EQ(ev.planned_overlaps[0].knots, 7);
  EXPECT_FALSE(ev.planned_overlaps[0].recorded_too);
  EXPECT_TRUE(ev.recorded_overlaps.empty());
  // A plan through the parked car (obstacle 43 at (30, 3.5), 4.5 m x 2 m).
  json parked = {{"dt", 0.1}, {"agents", {recordedAgent(a, 0, 1, 3)}}};
  parked["agents"][0]["states"][2] = {30.0, 1.6, 0.0, 0.0};  // its half width 1 + the car's 1 reach 1.5
  ev = evaluateAgainstRecording(s, sceneOf(parked));
  ASSERT_EQ(ev.planned_overlaps.size(), 1u);
  EXPECT_EQ(ev.planned_overlaps[0].b, "obstacle 43");
  EXPECT_EQ(ev.planned_overlaps[0].first_knot, 2);
  parked["agents"][0]["states"][2] = {30.0, 1.4, 0.0, 0.0};  // 2 cm clear of it
  EXPECT_TRUE(evaluateAgainstRecording(s, sceneOf(parked)).planned_overlaps.empty());
}

TEST(CommonRoadEvaluation, OverlapsAlsoInTheRecordingArePreExisting) {
  // Two recorded cars side by side 1.5 m apart (2 m wide): they overlap in the recording.
  auto car = [](int id, double y) {
    std::string xml = "<dynamicObstacle id=\"" + std::to_string(id) + "\"><type>car</type><shape><rectangle>"
                      "<length>4</length><width>2</width></rectangle></shape><initialState><position><point><x>0</x>"
                      "<y>" + std::to_string(y) + "</y></point></position><orientation><exact>0</exact></orientation>"
                      "<time><exact>0</exact></time><velocity><exact>10</exact></velocity></initialState><trajectory>";
    for (int k = 1; k <= 5; ++k)
      xml += "<state><position><point><x>" + std::to_string(k) + "</x><y>" + std::to_string(y) +
             "</y></point></position><orientation><exact>0</exact></orientation><time><exact>" + std::to_string(k) +
             "</exact></time></state>";
    return xml + "</trajectory></dynamicObstacle>";
  };
  const std::string xml = "<commonRoad timeStepSize=\"0.1\" commonRoadVersion=\"2020a\">" + car(1, 0) + car(2, 1.5) +
                          "</commonRoad>";
  const CommonRoadScenario s = readCommonRoadString(xml, "pair.xml");
  json result = {{"dt", 0.1}, {"agents", {recordedAgent(s.dynamic_obstacles[0], 0, 1, 5),
                                          recordedAgent(s.dynamic_obstacles[1], 0, 1, 5)}}};
  const CommonRoadEvaluation ev = evaluateAgainstRecording(s, sceneOf(result));
  ASSERT_EQ(ev.planned_overlaps.size(), 1u);
  EXPECT_EQ(ev.planned_overlaps[0].knots, 6);
  EXPECT_TRUE(ev.planned_overlaps[0].recorded_too);
  ASSERT_EQ(ev.recorded_overlaps.size(), 1u);
  EXPECT_EQ(ev.recorded_overlaps[0].a, "car_1");
  EXPECT_EQ(ev.planned_knots, 12);
  EXPECT_EQ(ev.planned_off_road, 12);  // the file has no lanelets: everything is off the road
}

TEST(CommonRoadEvaluation, OffRoadIsOutsideEveryLanelet) {
  const CommonRoadScenario s = readCommonRoadFile(test::commonRoadPath("ZAM_Tutorial-1_2_T-1.xml"));
  // Three lanes between y = -1.75 and 8.75 (ZAM_Tutorial's bounds), x from 0 to 199.
  EXPECT_TRUE(onRoad(s, Eigen::Vector2d(10, 0)));
  EXPECT_TRUE(onRoad(s, Eigen::Vector2d(10, 1.75)));  // the shared bound of two lanes
  EXPECT_TRUE(onRoad(s, Eigen::Vector2d(10, 8.7)));
  EXPECT_FALSE(onRoad(s, Eigen::Vector2d(10, 8.8)));
  EXPECT_FALSE(onRoad(s, Eigen::Vector2d(-0.1, 0)));
  const CommonRoadDynamicObstacle& a = s.dynamic_obstacles[0];
  json result = {{"dt", 0.1}, {"agents", {recordedAgent(a, 0, 1, 9)}}};
  for (int k = 5; k <= 9; ++k) result["agents"][0]["states"][k][1] = 20.0;  // half the knots beside the road
  const CommonRoadEvaluation ev = evaluateAgainstRecording(s, sceneOf(result));
  EXPECT_DOUBLE_EQ(ev.agents[0].off_road_fraction, 0.5);
  EXPECT_DOUBLE_EQ(ev.agents[0].recorded_off_road_fraction, 0.0);
  EXPECT_EQ(ev.planned_off_road, 5);
}

TEST(CommonRoadEvaluation, ResultErrorsNameTheJsonPath) {
  auto error = [](const std::string& text) {
    try {
      readPlannedSceneString(text, "r.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error(R"({"agents": []})"), "r.json: dt: missing");
  EXPECT_EQ(error(R"({"dt": 0, "agents": []})"), "r.json: dt: must be > 0");
  EXPECT_EQ(error(R"({"dt": 0.1, "agents": [{"name": "a", "dynamics": "unicycle", "states": [[0, 0]]}]})"),
            "r.json: agents[0].states[0]: must be a row of at least 3 numbers (unicycle's state)");
  EXPECT_EQ(error(R"({"dt": 0.1, "agents": [{"name": "a", "states": [[0, null]]}]})"),
            "r.json: agents[0].states[0][1]: must be a number, got null");
  EXPECT_EQ(error(R"({"dt": 0.1, "agents": [], "commonroad": {"t0": -2}})"),
            "r.json: commonroad.t0: must be a time step (an integer >= 0)");
  EXPECT_EQ(error("{\"dt\": 0.1,\n \"agents\": [}").rfind("r.json:2: JSON syntax error", 0), 0u);
  // Sizes from the block, and a heading from the direction of motion when the state has none.
  const PlannedScene scene = readPlannedSceneString(
      R"({"dt": 0.1, "agents": [{"name": "ego", "dynamics": "double_integrator", "states": [[0, 0, 0, 0], [0, 0, 0, 2]]}],
          "commonroad": {"t0": 3, "agents": {"ego": {"length": 4.5, "width": 1.8}}}})");
  EXPECT_EQ(*scene.t0, 3);
  EXPECT_EQ(scene.sizes.at("ego"), Eigen::Vector2d(4.5, 1.8));
  EXPECT_NEAR(scene.agents[0].heading[0], M_PI / 2, 1e-12);  // carried back from the first motion
  EXPECT_NEAR(scene.agents[0].heading[1], M_PI / 2, 1e-12);
}

TEST(CommonRoadEvaluation, CommandWritesJsonAndRejectsBadInput) {
  const std::string out = testing::TempDir() + "/cr_eval.json", result = testing::TempDir() + "/cr_result.json";
  const CommonRoadScenario s = readCommonRoadFile(test::commonRoadPath("ZAM_Tutorial-1_2_T-1.xml"));
  std::ofstream(result) << json{{"dt", 0.1}, {"agents", {recordedAgent(s.dynamic_obstacles[0], 0, 1, 30)}}}.dump();
  const test::CliRun ok = test::runCli("evaluate commonroad " + test::commonRoadPath("ZAM_Tutorial-1_2_T-1.xml") + " " + result +
                                       " -o " + out);
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("car_42 plan      0.000"), std::string::npos) << ok.output;
  const json eval = test::readJson(out);
  EXPECT_EQ(eval["scene"]["lanelets"], 3);
  EXPECT_EQ(eval["agents"][0]["plan"]["ade"][2], 0.0);
  EXPECT_EQ(eval["t0_from"], "default");

  const test::CliRun missing = test::runCli("evaluate commonroad /nonexistent.xml " + result);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("error: /nonexistent.xml: cannot open the file"), std::string::npos);
  const std::string broken = testing::TempDir() + "/cr_broken.xml";
  std::ofstream(broken) << "<commonRoad timeStepSize=\"0.1\" commonRoadVersion=\"2020a\">\n<lanelet id=\"1\">\n"
                           "<leftBound/>\n</lanelet>\n</commonRoad>\n";
  const test::CliRun bad = test::runCli("evaluate commonroad " + broken + " " + result);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find(broken + ":3: lanelet[id=1]/leftBound: a bound needs at least 2 points, got 0"),
            std::string::npos)
      << bad.output;
  EXPECT_EQ(test::runCli("evaluate commonroad " + test::commonRoadPath("ZAM_Tutorial-1_2_T-1.xml") + " " + result + " --t0 -1")
                .exit_code,
            2);
  EXPECT_EQ(test::runCli("evaluate commonroad " + test::commonRoadPath("ZAM_Tutorial-1_2_T-1.xml") + " " + result +
                         " -o /nonexistent/dir/e.json")
                .exit_code,
            3);
}

}  // namespace
}  // namespace pilqr
