// SPDX-License-Identifier: BSD-3-Clause
// The lane term an imported road user gets (docs/commonroad.md, "The lane
// term's values"): at rest at the recorded start (its lateral offset and
// speed along the lane are the recorded ones, measured on the curve the
// loader builds from the route), so that a vehicle alone keeps doing what it
// does instead of being pulled to its centre line.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pilqr/costs/lane_term.hpp"
#include "pilqr/io/commonroad.hpp"
#include "pilqr/io/commonroad_import.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/shapes/polyline.hpp"
#include "pilqr/solve/solve_game.hpp"

namespace pilqr {
namespace {

double parameter(const AgentCostTerm& term, const std::string& name) {
  for (const TermParameter& p : term.parameters())
    if (p.name == name) return p.value(0);
  ADD_FAILURE() << "no parameter " << name;
  return NAN;
}

const AgentCostTerm* laneTerm(const Agent& agent) {
  for (const auto& term : agent.costs)
    if (dynamic_cast<const LaneTerm*>(term.get())) return term.get();
  return nullptr;
}

class ImportedLaneTerm : public ::testing::TestWithParam<std::string> {
 protected:
  Game imported(int t0) const {
    const CommonRoadScenario scene = readCommonRoadFile(std::string(PILQR_TEST_DATA_DIR) + "/commonroad/" + GetParam());
    CommonRoadImportOptions options;
    options.t0 = t0;
    options.horizon_s = 2.0;
    return loadScenarioString(importCommonRoad(scene, options).yaml, GetParam());
  }
};

TEST_P(ImportedLaneTerm, IsAtRestAtTheRecordedStart) {
  for (int t0 : {0, 10}) {
    const Game game = imported(t0);
    int checked = 0, off_centre = 0;
    for (const Agent& agent : game.agents) {
      const AgentCostTerm* lane = laneTerm(agent);
      if (!lane || !agent.route) continue;
      const PolylineProjection p = Polyline(agent.route->centre).project(agent.x0.head<2>());
      // A car routed into the lane it is moving into has no lateral weight there: its offset is not held.
      if (parameter(*lane, "weight_lateral") > 0.0)
        EXPECT_NEAR(parameter(*lane, "offset"), p.lateral, 1e-6) << agent.name << " t0 " << t0;
      EXPECT_NEAR(parameter(*lane, "nominal_speed"), agent.x0(3) * std::cos(agent.x0(2) - p.heading), 1e-6)
          << agent.name;
      off_centre += std::abs(p.lateral) > 0.1;
      ++checked;
    }
    EXPECT_GE(checked, 8) << "t0 " << t0;
    // NGSIM's drivers are where they are; FRA Anglet's traffic is simulated on the centre lines.
    if (GetParam().starts_with("USA")) EXPECT_GE(off_centre, 5) << "t0 " << t0;
  }
}

TEST_P(ImportedLaneTerm, AVehicleAloneKeepsItsLateralOffset) {
  // Every vehicle solved on its own (no couplings): it stays where it drives
  // across its lane, instead of moving towards the centre line. One whose lane
  // term holds it neither to the centre line nor to the lane's heading
  // (undecided: docs/commonroad.md) goes on along its own heading instead.
  Game game = imported(0);
  game.couplings.clear();
  game.constraints.clear();
  const GameSolution solution = solveGame(game, SolveRequest{});
  ASSERT_TRUE(solution.result.converged());
  int checked = 0;
  for (int i = 0; i < game.agentCount(); ++i) {
    const Agent& agent = game.agents[i];
    if (!laneTerm(agent) || !agent.route || agent.name == "ego") continue;
    const Polyline centre(agent.route->centre);
    const double start = centre.project(agent.x0.head<2>()).lateral;
    const AgentCostTerm& lane = *laneTerm(agent);
    const bool undecided = parameter(lane, "weight_lateral") == 0.0 && parameter(lane, "weight_heading") == 0.0;
    const Eigen::Vector2d across(-std::sin(agent.x0(2)), std::cos(agent.x0(2)));
    for (const Vector& x : solution.result.trajectory.x) {
      const Eigen::Vector2d p = x.segment<2>(game.stateOffset(i));
      if (undecided)
        EXPECT_NEAR(across.dot(p - agent.x0.head<2>()), 0.0, 0.15) << agent.name << " off its heading's line";
      else
        EXPECT_NEAR(centre.project(p).lateral, start, 0.15) << agent.name;
    }
    ++checked;
  }
  EXPECT_GE(checked, 8);
}

INSTANTIATE_TEST_SUITE_P(RecordedScenes, ImportedLaneTerm,
                         ::testing::Values("USA_US101-3_3_T-1.xml", "FRA_Anglet-1_1_T-1.xml"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('-')); });

}  // namespace
}  // namespace pilqr
