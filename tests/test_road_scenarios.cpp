// SPDX-License-Identifier: BSD-3-Clause
// Maps, routes and the road terms in scenarios: the loader's checks of a
// `map:` and a `route:`, a lane-following solve that stays on its lane, and
// CommonRoad scenes imported and solved (`pilqr import commonroad`).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "pilqr/costs/road_term.hpp"
#include "pilqr/io/commonroad.hpp"
#include "pilqr/io/commonroad_evaluation.hpp"
#include "pilqr/io/input_error.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "test_support.hpp"

namespace {

using pilqr::test::runCli;

// A road bending left by 90 degrees (radius 30 m), two lanes joined end to end; a car starting 0.3 m right of
// centre (its footprint inside the road's clearance).
const std::string kRoad = R"(
dt: 0.1
horizon: 40
map:
  lanes:
    - id: 1
      centre: [[-30, 0], [0, 0]]
      width: 3.5
      successors: [2]
    - id: 2
      centre: [[0, 0], [7.76, 1.02], [15, 4.02], [21.21, 8.79], [25.98, 15], [28.98, 22.24], [30, 30], [30, 50]]
      width: 3.5
      speed_limit: 10
agents:
  - name: car
    dynamics: unicycle
    x0: [-20, -0.3, 0, 8]
    goal: [0, 0, 0, 8]
    Q: [0, 0, 0, 0]
    R: [2, 0.5]
    route: [1, 2]
    costs:
      - {type: lane, weight_lateral: 1, weight_heading: 4, weight_speed: 1}
      - {type: road, length: 4.5, width: 1.8, margin: 0.1, weight: 50}
      - {type: acceleration_limits, longitudinal_max: 4, lateral_max: 4, speed_min: 0}
)";

std::string roadScenarioWith(const std::string& from, const std::string& to) {
  std::string s = kRoad;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

std::string loadError(const std::string& text) {
  try {
    pilqr::loadScenarioString(text, "road.yaml");
  } catch (const pilqr::InputError& e) {
    return e.what();
  }
  return "(loaded)";
}

TEST(RoadScenarios, MapAndRouteLoad) {
  const pilqr::Game game = pilqr::loadScenarioString(kRoad, "road.yaml");
  ASSERT_EQ(game.agents[0].costs.size(), 3u);
  EXPECT_EQ(game.agents[0].costs[0]->type(), "lane");
  // The lane term took the route's speed limit as its nominal speed.
  EXPECT_DOUBLE_EQ(game.agents[0].costs[0]->parameters()[0].value(0), 10.0);
}

TEST(RoadScenarios, LoaderNamesTheBadField) {
  EXPECT_NE(loadError(roadScenarioWith("route: [1, 2]", "route: [2, 1]")).find("agents[0].route[1]: lane '1' does not follow lane '2'"),
            std::string::npos);
  EXPECT_NE(loadError(roadScenarioWith("[[-30, 0], [0, 0]]", "[[-30, 0], [-30, 0], [0, 0]]")).find("map.lanes[0].centre[1]"),
            std::string::npos);
  EXPECT_NE(loadError(roadScenarioWith("successors: [2]", "successors: [7]")).find("map.lanes[0].successors[0]: no lane '7'"),
            std::string::npos);
  EXPECT_NE(loadError(roadScenarioWith("route: [1, 2]", "route: [1, 9]")).find("no lane '9'"), std::string::npos);
  EXPECT_NE(loadError(roadScenarioWith("weight_heading: 4", "weight_heading: -4")).find("weight_heading"), std::string::npos);
}

TEST(RoadScenarios, CarFollowsTheBendOnTheRoadWithinItsLimits) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "pilqr_road_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "road.yaml") << kRoad;
  const auto run = runCli("solve " + (dir / "road.yaml").string() + " -o " + (dir / "road.json").string() + " -q");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json result = nlohmann::json::parse(std::ifstream(dir / "road.json"));
  const auto& states = result["agents"][0]["states"];
  const pilqr::Game game = pilqr::loadScenarioString(kRoad, "road.yaml");
  const auto& road = dynamic_cast<const pilqr::RoadTerm&>(*game.agents[0].costs[1]);
  double worst = -INFINITY;
  for (std::size_t k = 0; k < states.size(); ++k) {
    pilqr::Vector x(4);
    for (int a = 0; a < 4; ++a) x(a) = states[k][a].get<double>();
    worst = std::max(worst, road.violation(x));
    EXPECT_GE(x(3), -1e-3) << "knot " << k;
    if (k > 0) {
      const double omega = result["agents"][0]["controls"][k - 1][0].get<double>();
      const double accel = result["agents"][0]["controls"][k - 1][1].get<double>();
      EXPECT_LE(std::abs(x(3) * omega), 4.3) << "lateral acceleration at knot " << k;
      EXPECT_LE(std::abs(accel), 4.3) << "knot " << k;
    }
  }
  // Every circle of the footprint within 2 cm of the clearance (a soft constraint).
  EXPECT_LE(worst, 0.02);
  // It went round the bend: the last knot is beyond its start in y.
  EXPECT_GT(states.back()[1].get<double>(), 5.0);
}

// The distance from p to a polyline's raw segments (no smoothing), and whether p is left of it at the closest one.
double segmentDistance(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p, bool* left = nullptr) {
  double best = INFINITY;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d d = line[i + 1] - line[i];
    const double t = std::clamp((p - line[i]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const Eigen::Vector2d q = line[i] + t * d;
    if ((p - q).norm() < best) {
      best = (p - q).norm();
      if (left) *left = d.x() * (p - q).y() - d.y() * (p - q).x() > 0.0;
    }
  }
  return best;
}

struct Solved {
  nlohmann::json result;
  int exit_code = 0;
  std::string output;
};

Solved solveText(const std::string& text, const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "pilqr_road_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / (name + ".yaml")) << text;
  const auto run = runCli("solve " + (dir / (name + ".yaml")).string() + " -o " + (dir / (name + ".json")).string() +
                          " -q");
  Solved out{{}, run.exit_code, run.output};
  std::ifstream in(dir / (name + ".json"));
  if (in) out.result = nlohmann::json::parse(in);
  return out;
}

// The corners of a unicycle's 4.5 x 1.8 m rectangle at each state row of a result, against the route's raw edges:
// the smallest clearance (distance beyond the margin, negative when a corner is across an edge or within it).
double smallestClearance(const nlohmann::json& states, const pilqr::AgentRoute& route, double margin) {
  double worst = INFINITY;
  for (const auto& x : states)
    for (const double along : {-2.25, 2.25})
      for (const double across : {-0.9, 0.9}) {
        const double th = x[2].get<double>();
        const Eigen::Vector2d c(x[0].get<double>() + along * std::cos(th) - across * std::sin(th),
                                x[1].get<double>() + along * std::sin(th) + across * std::cos(th));
        bool left_of_left = false, left_of_right = false;
        const double dl = segmentDistance(route.left, c, &left_of_left);
        const double dr = segmentDistance(route.right, c, &left_of_right);
        worst = std::min(worst, (left_of_left ? -dl : dl) - margin);
        worst = std::min(worst, (left_of_right ? dr : -dr) - margin);
      }
  return worst;
}

// A goal inside the bend pulls the car to cut the corner; the hard road constraint keeps its footprint on the
// road (where the soft term alone lets it off).
TEST(RoadConstraint, KeepsTheFootprintOnTheRoadWhereTheGoalPullsOff) {
  std::string text = roadScenarioWith("goal: [0, 0, 0, 8]\n    Q: [0, 0, 0, 0]", "goal: [18, 22, 0, 8]\n    Q: [2, 2, 0, 0]");
  const std::string soft_road = "      - {type: road, length: 4.5, width: 1.8, margin: 0.1, weight: 50}\n";
  text.replace(text.find(soft_road), soft_road.size(), "");
  const std::string hard =
      text + "constraints:\n  - {type: road, agents: [car], length: 4.5, width: 1.8, margin: 0.1}\n";
  const pilqr::Game game = pilqr::loadScenarioString(hard, "road.yaml");
  ASSERT_TRUE(game.agents[0].route);
  ASSERT_EQ(game.constraints.size(), 1u);
  EXPECT_EQ(game.constraints[0]->rowCount(), 2 * 4);  // the capsule: 4 circles of radius 0.9 m, two edges
  EXPECT_EQ(game.constraints[0]->geometry().size(), 2u);  // the route's left and right edges

  const Solved free = solveText(text, "pulled_free");
  ASSERT_FALSE(free.result.is_null()) << free.output;
  EXPECT_LT(smallestClearance(free.result["agents"][0]["states"], *game.agents[0].route, 0.1), -0.5)
      << "without the constraint the goal pulls the car off the road";

  const Solved held = solveText(hard, "pulled_held");
  ASSERT_EQ(held.exit_code, 0) << held.output;
  const auto& block = held.result["constraints"];
  EXPECT_LE(block["by_type"]["road"].get<double>(), block["tolerance"].get<double>());
  // Against the raw (unsmoothed) edges: the arcs that smooth a vertex of the 15-degree polygon cut it by <= 9 cm.
  EXPECT_GE(smallestClearance(held.result["agents"][0]["states"], *game.agents[0].route, 0.1), -0.09);
}

TEST(RoadConstraint, LoaderNamesTheMissingRouteAndBadPolygons) {
  const std::string base = R"(
dt: 0.1
horizon: 5
agents:
  - {name: a, dynamics: double_integrator, x0: [0, 0, 0, 0], goal: [0, 0, 0, 0], Q: [1, 1, 1, 1], R: [1, 1]}
constraints:
)";
  const std::string no_route = loadError(base + "  - {type: road, agents: [a], width: 1}\n");
  EXPECT_NE(no_route.find("road.yaml:7: constraints[0]: agent 0 (0-based, in the scenario's order) has no route"),
            std::string::npos)
      << no_route;
  const std::string crossing =
      loadError(base + "  - {type: polygon_obstacle, agents: all, points: [[0, 0], [1, 1], [1, 0], [0, 1]]}\n");
  EXPECT_NE(crossing.find("constraints[0].points"), std::string::npos) << crossing;
  const std::string negative =
      loadError(base + "  - {type: polygon_obstacle, agents: all, points: [[0, 0], [1, 0], [0, 1]], radius: -1}\n");
  EXPECT_NE(negative.find("constraints[0].radius: must be non-negative"), std::string::npos) << negative;
}

// A square kerb on the straight line to the goal: the disc of radius 0.5 goes round it.
TEST(PolygonObstacle, KeepsTheDiscOutOfTheSquare) {
  const std::string base = R"(
dt: 0.1
horizon: 50
agents:
  - {name: a, dynamics: double_integrator, x0: [-6, 0.2, 0, 0], goal: [6, 0, 0, 0], Q: [1, 1, 0, 0], R: [1, 1]}
)";
  const std::string constrained =
      base + "constraints:\n  - {type: polygon_obstacle, agents: all, points: [[-1, -1], [1, -1], [1, 1], [-1, 1]], "
             "radius: 0.5}\n";
  const auto boxDistance = [](double x, double y) {
    const double dx = std::abs(x) - 1.0, dy = std::abs(y) - 1.0;
    if (dx <= 0.0 && dy <= 0.0) return std::max(dx, dy);
    return std::hypot(std::max(dx, 0.0), std::max(dy, 0.0));
  };
  const auto closest = [&](const nlohmann::json& states) {
    double d = INFINITY;
    for (const auto& x : states) d = std::min(d, boxDistance(x[0].get<double>(), x[1].get<double>()));
    return d;
  };
  const Solved free = solveText(base, "square_free");
  ASSERT_EQ(free.exit_code, 0) << free.output;
  EXPECT_LT(closest(free.result["agents"][0]["states"]), 0.0) << "the free path crosses the square";
  const Solved held = solveText(constrained, "square_held");
  ASSERT_EQ(held.exit_code, 0) << held.output;
  EXPECT_GE(closest(held.result["agents"][0]["states"]), 0.5 - 1e-4);
  EXPECT_LE(held.result["constraints"]["by_type"]["polygon_obstacle"].get<double>(), 1e-4);
  EXPECT_GT(held.result["agents"][0]["states"].back()[0].get<double>(), 4.0) << "it got past the square";
}

class ImportedScene : public ::testing::TestWithParam<std::string> {};

TEST_P(ImportedScene, SolvesOnTheRoadWithoutNewOverlaps) {
  const std::string xml = std::string(PILQR_TEST_DATA_DIR) + "/commonroad/" + GetParam();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("pilqr_import_" + GetParam());
  std::filesystem::create_directories(dir);
  const std::string yaml = (dir / "s.yaml").string(), json = (dir / "r.json").string();
  auto run = runCli("import commonroad " + xml + " -o " + yaml + " --horizon-s 3");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  run = runCli("solve " + yaml + " -o " + json + " -q");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const pilqr::CommonRoadScenario scene = pilqr::readCommonRoadFile(xml);
  const pilqr::CommonRoadEvaluation ev = pilqr::evaluateAgainstRecording(scene, pilqr::readPlannedScene(json));
  // Every recorded road user at step 0 is an agent named <type>_<id> and compared.
  int recorded = 0;
  for (const auto& o : scene.dynamic_obstacles) recorded += o.stateAt(0) != nullptr;
  EXPECT_EQ(static_cast<int>(ev.agents.size()), recorded);
  for (const auto& o : ev.planned_overlaps)
    EXPECT_TRUE(o.recorded_too || o.a == "ego" || o.b == "ego") << o.a << " - " << o.b << " from knot " << o.first_knot;
  EXPECT_LE(ev.planned_off_road, ev.recorded_off_road) << "planned knots off the road";
}

INSTANTIATE_TEST_SUITE_P(CommonRoad, ImportedScene,
                         ::testing::Values("USA_US101-3_3_T-1.xml", "FRA_Anglet-1_1_T-1.xml", "ZAM_Tutorial-1_2_T-1.xml"),
                         [](const auto& info) {
                           std::string n = info.param.substr(0, info.param.find('-'));
                           return n;
                         });

}  // namespace
