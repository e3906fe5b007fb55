// SPDX-License-Identifier: BSD-3-Clause
// What the importer derives from where a vehicle can get within the horizon:
// the pieces of road edge it keeps (cut around each agent's reach, they must
// still hold every place the solved agent goes to), and where the ego starts
// when the scene is imported at a step after its planning problem's.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pilqr/io/commonroad.hpp"
#include "pilqr/io/commonroad_import.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/shapes/polyline.hpp"
#include "pilqr/solve/solve_game.hpp"

namespace pilqr {
namespace {

CommonRoadScenario scene(const std::string& name) {
  return readCommonRoadFile(std::string(PILQR_TEST_DATA_DIR) + "/commonroad/" + name);
}

Game imported(const CommonRoadScenario& s, int t0, std::vector<std::string>* warnings = nullptr) {
  CommonRoadImportOptions options;
  options.t0 = t0;
  const CommonRoadImport out = importCommonRoad(s, options);
  if (warnings) *warnings = out.warnings;
  return loadScenarioString(out.yaml, s.source);
}

int agentNamed(const Game& game, const std::string& name) {
  for (int i = 0; i < game.agentCount(); ++i)
    if (game.agents[i].name == name) return i;
  return -1;
}

class CutRoadEdges : public ::testing::TestWithParam<std::string> {};

// Every knot of every agent projects onto the inside of its road constraint's
// edges, not onto an end (where the cut edge would continue straight instead
// of following the road), with room to spare.
TEST_P(CutRoadEdges, HoldEverywhereTheSolvedAgentsGo) {
  for (int t0 : {0, 10}) {
    const Game game = imported(scene(GetParam()), t0);
    const GameSolution solution = solveGame(game, SolveRequest{});
    ASSERT_TRUE(solution.result.converged()) << "t0 " << t0;
    int checked = 0, cuts = 0;
    for (const auto& constraint : game.constraints) {
      if (constraint->type() != "road") continue;
      const int a = constraint->agents().front();
      for (const ConstraintShape& shape : constraint->geometry()) {
        std::vector<Eigen::Vector2d> points;
        for (const Vector& row : shape.fields.rows("points")) points.emplace_back(row(0), row(1));
        const Polyline edge(points);
        // Where the route itself begins or ends, so does the edge: only an end the cut made must be out of reach.
        ASSERT_TRUE(game.agents[a].route);
        const Polyline centre(game.agents[a].route->centre);
        const bool cut_before = centre.project(points.front()).s > 1.0;
        const bool cut_after = centre.project(points.back()).s < centre.length() - 1.0;
        for (const Vector& x : solution.result.trajectory.x) {
          const double s = edge.project(x.segment<2>(game.stateOffset(a))).s;
          if (cut_before) EXPECT_GT(s, 5.0) << game.agents[a].name << " t0 " << t0;
          if (cut_after) EXPECT_LT(s, edge.length() - 5.0) << game.agents[a].name << " t0 " << t0;
        }
        cuts += cut_before + cut_after;
        ++checked;
      }
    }
    EXPECT_GE(checked, 2 * 8) << "t0 " << t0;
    EXPECT_GE(cuts, checked / 2) << "t0 " << t0;  // most edges were cut: the test sees the cut's ends
  }
}

INSTANTIATE_TEST_SUITE_P(RecordedScenes, CutRoadEdges,
                         ::testing::Values("USA_US101-3_3_T-1.xml", "FRA_Anglet-1_1_T-1.xml"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('-')); });

// The ZAM tutorial road runs along x; its planning problem starts at step 0 at
// (15, 0), heading 0, 22 m/s. Imported at t0 = 5 the ego is 0.5 s further on.
TEST(ImportedEgo, AtALaterStepStartsWhereItsInitialSpeedTakesItAlongItsLane) {
  const CommonRoadScenario s = scene("ZAM_Tutorial-1_2_T-1.xml");
  const CommonRoadState& start = s.planning_problems.front().initial_state;
  ASSERT_EQ(start.time_step, 0);
  std::vector<std::string> warnings;
  const Game game = imported(s, 5, &warnings);
  const int ego = agentNamed(game, "ego");
  ASSERT_GE(ego, 0);
  const double v = *start.velocity;
  EXPECT_NEAR(game.agents[ego].x0(0), start.position.x() + v * 5 * s.dt, 1e-6);
  EXPECT_NEAR(game.agents[ego].x0(1), start.position.y(), 1e-6);
  EXPECT_NEAR(game.agents[ego].x0(2), start.orientation, 1e-9);
  EXPECT_EQ(game.agents[ego].x0(3), v);
  bool warned = false;
  for (const std::string& w : warnings) warned |= w.find("before t0 = 5") != std::string::npos;
  EXPECT_TRUE(warned);
  // At the problem's own step nothing moves.
  const Game at_start = imported(s, 0);
  EXPECT_EQ(at_start.agents[agentNamed(at_start, "ego")].x0.head<2>(), start.position);
}

// On a curving route (FRA Anglet's urban lanes) the ego keeps its offset from
// the centre line and moves along it by speed x time.
TEST(ImportedEgo, FollowsTheCentreLineOfACurvingRoute) {
  const CommonRoadScenario s = scene("FRA_Anglet-1_1_T-1.xml");
  const CommonRoadState& start = s.planning_problems.front().initial_state;
  const Game early = imported(s, start.time_step), late = imported(s, start.time_step + 10);
  const Agent& e0 = early.agents[agentNamed(early, "ego")];
  const Agent& e1 = late.agents[agentNamed(late, "ego")];
  ASSERT_TRUE(e0.route);
  const Polyline centre(e0.route->centre);
  const PolylineProjection p0 = centre.project(e0.x0.head<2>()), p1 = centre.project(e1.x0.head<2>());
  // The loader's centre line is the smoothed curve; the importer walks the raw one: a few cm apart.
  EXPECT_NEAR(p1.s - p0.s, e0.x0(3) * 10 * s.dt, 0.1);
  EXPECT_NEAR(p1.lateral, p0.lateral, 0.1);
  EXPECT_NEAR(std::remainder(e1.x0(2) - p1.heading - (e0.x0(2) - p0.heading), 2 * M_PI), 0.0, 0.05);
}

}  // namespace
}  // namespace pilqr
