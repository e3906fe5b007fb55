// SPDX-License-Identifier: BSD-3-Clause
// The lane an imported road user is routed along (docs/commonroad.md, "The
// lane term's values"), on synthetic straight roads where the answer is known:
// a car whose t0 lateral speed carries it over its lane's line within 1.5 s is
// routed into that neighbour and keeps its lateral motion; one whose lane a
// parked car blocks detours into a free neighbour; the ego imported after its
// planning problem's step stays behind the road user ahead of it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "pilqr/costs/lane_term.hpp"
#include "pilqr/io/commonroad.hpp"
#include "pilqr/io/commonroad_import.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/solve/solve_game.hpp"

namespace pilqr {
namespace {

constexpr double kLaneWidth = 3.5, kRoadLength = 300.0;

// Lanes 1, 2, ... from right to left, each kLaneWidth wide, centred on y = (id - 1) * kLaneWidth, driving in +x.
CommonRoadScenario straightRoad(int lanes) {
  CommonRoadScenario s;
  s.source = "road.xml";
  s.version = "2020a";
  s.dt = 0.1;
  for (int id = 1; id <= lanes; ++id) {
    CommonRoadLanelet l;
    l.id = id;
    const double y = (id - 1) * kLaneWidth;
    for (double x = 0.0; x <= kRoadLength; x += 50.0) {
      l.left.points.emplace_back(x, y + 0.5 * kLaneWidth);
      l.right.points.emplace_back(x, y - 0.5 * kLaneWidth);
    }
    if (id > 1) l.adjacent_right = CommonRoadAdjacent{id - 1, true};
    if (id < lanes) l.adjacent_left = CommonRoadAdjacent{id + 1, true};
    s.lanelets.push_back(l);
  }
  return s;
}

CommonRoadShape rectangle(double length, double width) {
  CommonRoadShape r;
  r.length = length, r.width = width;
  return r;
}

// A car recorded at constant velocity for 4 s from (x, y) at `heading` and `speed`.
void addCar(CommonRoadScenario& s, int id, double x, double y, double heading, double speed) {
  CommonRoadDynamicObstacle o;
  o.id = id;
  o.type = "car";
  o.shape = {rectangle(4.5, 1.8)};
  for (int k = 0; k <= 40; ++k) {
    CommonRoadState st;
    st.time_step = k;
    st.position = Eigen::Vector2d(x, y) + speed * k * s.dt * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    st.orientation = heading;
    st.velocity = speed;
    (k == 0 ? o.initial_state : o.trajectory.emplace_back()) = st;
  }
  s.dynamic_obstacles.push_back(o);
}

void addParkedCar(CommonRoadScenario& s, int id, double x, double y) {
  CommonRoadStaticObstacle o;
  o.id = id;
  o.type = "parkedVehicle";
  o.shape = {rectangle(4.5, 2.0)};
  o.initial_state.position = Eigen::Vector2d(x, y);
  s.static_obstacles.push_back(o);
}

Game imported(const CommonRoadScenario& s, int t0 = 0, std::vector<std::string>* warnings = nullptr) {
  CommonRoadImportOptions options;
  options.t0 = t0;
  options.horizon_s = 3.0;
  const CommonRoadImport out = importCommonRoad(s, options);
  if (warnings) *warnings = out.warnings;
  return loadScenarioString(out.yaml, s.source);
}

const Agent& agentNamed(const Game& game, const std::string& name) {
  for (const Agent& a : game.agents)
    if (a.name == name) return a;
  throw std::runtime_error("no agent " + name);
}

std::string firstLane(const Agent& agent) { return agent.route ? agent.route->lanes.front() : "none"; }

double laneParameter(const Agent& agent, const std::string& name) {
  for (const auto& term : agent.costs)
    if (dynamic_cast<const LaneTerm*>(term.get()))
      for (const TermParameter& p : term->parameters())
        if (p.name == name) return p.value(0);
  ADD_FAILURE() << agent.name << " has no lane term with " << name;
  return NAN;
}

// Lateral speed v sin(heading) on a road along +x.
double headingFor(double lateral_speed, double speed) { return std::asin(lateral_speed / speed); }

TEST(CommonRoadRouteChoice, ACarWhoseHeadingCrossesIntoTheLeftLaneWithinOneAndAHalfSecondsIsRoutedThere) {
  // 0.5 m left of its lane's centre: 1.25 m to the line. At 1.0 m/s sideways it crosses after 1.25 s, at
  // 0.7 m/s after 1.8 s (later than a lane change: NGSIM's cars that keep their lane look like that).
  CommonRoadScenario s = straightRoad(2);
  addCar(s, 1, 20.0, 0.5, headingFor(1.0, 15.0), 15.0);
  addCar(s, 2, 80.0, 0.5, headingFor(0.7, 15.0), 15.0);
  addCar(s, 3, 140.0, 0.5, headingFor(-1.0, 15.0), 15.0);  // towards the right: there is no lane there
  const Game game = imported(s);
  EXPECT_EQ(firstLane(agentNamed(game, "car_1")), "2");
  EXPECT_EQ(firstLane(agentNamed(game, "car_2")), "1");
  EXPECT_EQ(firstLane(agentNamed(game, "car_3")), "1");
  // The car changing lanes keeps its lateral motion (no lateral or heading pull); the others their offset.
  EXPECT_EQ(laneParameter(agentNamed(game, "car_1"), "weight_lateral"), 0.0);
  EXPECT_EQ(laneParameter(agentNamed(game, "car_1"), "weight_heading"), 0.0);
  EXPECT_NEAR(laneParameter(agentNamed(game, "car_2"), "offset"), 0.5, 1e-6);
  EXPECT_GT(laneParameter(agentNamed(game, "car_2"), "weight_lateral"), 0.0);
}

TEST(CommonRoadRouteChoice, ACarChangingLanesAloneDrivesAsConstantVelocityPredicts) {
  // Alone on the road, the car changing lanes goes on at its t0 velocity: it ends in the left lane as its
  // recording (constant velocity) does, within a few cm, where a lane term of its own lane held it back.
  CommonRoadScenario s = straightRoad(2);
  addCar(s, 1, 20.0, 0.5, headingFor(1.0, 15.0), 15.0);
  const Game game = imported(s);
  const GameSolution solution = solveGame(game, SolveRequest{});
  ASSERT_TRUE(solution.result.converged());
  const Vector& last = solution.result.trajectory.x.back();
  const double t = game.horizon * game.dt;
  EXPECT_NEAR(last(1), 0.5 + 1.0 * t, 0.05);
  EXPECT_NEAR(last(0), 20.0 + std::sqrt(15.0 * 15.0 - 1.0) * t, 0.05);
}

TEST(CommonRoadRouteChoice, ACarWhoseLaneAParkedCarBlocksDetoursIntoAFreeNeighbour) {
  // The middle one of three lanes, a parked car 30 m ahead: to the right (drivers keep right), or to the left
  // when the car already moves that way or the right lane is blocked too.
  CommonRoadScenario s = straightRoad(3);
  addCar(s, 1, 0.0, kLaneWidth, 0.0, 20.0);
  addParkedCar(s, 9, 30.0, kLaneWidth);
  EXPECT_EQ(firstLane(agentNamed(imported(s), "car_1")), "1");
  // Detouring, it is pulled to the new lane's centre line (not kept at its offset from it).
  EXPECT_NEAR(laneParameter(agentNamed(imported(s), "car_1"), "offset"), 0.0, 1e-9);

  CommonRoadScenario leaning = straightRoad(3);
  addCar(leaning, 1, 0.0, kLaneWidth, headingFor(0.2, 20.0), 20.0);
  addParkedCar(leaning, 9, 30.0, kLaneWidth);
  EXPECT_EQ(firstLane(agentNamed(imported(leaning), "car_1")), "3");

  CommonRoadScenario right_blocked = straightRoad(3);
  addCar(right_blocked, 1, 0.0, kLaneWidth, 0.0, 20.0);
  addParkedCar(right_blocked, 9, 30.0, kLaneWidth);
  addParkedCar(right_blocked, 10, 40.0, 0.0);
  EXPECT_EQ(firstLane(agentNamed(imported(right_blocked), "car_1")), "3");

  // A parked car beyond its reach (20 m/s x 3 s + 30 m) or behind it does not move it.
  CommonRoadScenario far = straightRoad(3);
  addCar(far, 1, 0.0, kLaneWidth, 0.0, 20.0);
  addParkedCar(far, 9, 120.0, kLaneWidth);
  addParkedCar(far, 10, -20.0, kLaneWidth);
  EXPECT_EQ(firstLane(agentNamed(imported(far), "car_1")), "2");
}

TEST(CommonRoadRouteChoice, TheDetouringCarPassesTheParkedCarInItsNewLane) {
  CommonRoadScenario s = straightRoad(3);
  addCar(s, 1, 0.0, kLaneWidth, 0.0, 20.0);
  addParkedCar(s, 9, 30.0, kLaneWidth);
  const Game game = imported(s);
  const GameSolution solution = solveGame(game, SolveRequest{});
  ASSERT_TRUE(solution.result.converged());
  for (const Vector& x : solution.result.trajectory.x)
    if (std::abs(x(0) - 30.0) < 4.5) EXPECT_LT(x(1), 0.5 * kLaneWidth) << "beside the parked car at x = " << x(0);
  EXPECT_NEAR(solution.result.trajectory.x.back()(1), 0.0, 0.3);
}

TEST(CommonRoadRouteChoice, OnTheZamRoadCar42PassesTheParkedCarOnTheRightAsRecorded) {
  // Imported at t0 = 0 its heading is its lane's; the parked car 28 m ahead of it sends it to the right lane,
  // as the recording does (at 1000, the standing obstacle's first push, off its corner, sent it left).
  const Game game =
      imported(readCommonRoadFile(std::string(PILQR_TEST_DATA_DIR) + "/commonroad/ZAM_Tutorial-1_2_T-1.xml"));
  int car = -1;
  for (int i = 0; i < game.agentCount(); ++i)
    if (game.agents[i].name == "car_42") car = i;
  ASSERT_GE(car, 0);
  EXPECT_EQ(firstLane(game.agents[car]), "1");
  const GameSolution solution = solveGame(game, SolveRequest{});
  ASSERT_TRUE(solution.result.converged());
  int beside = 0;
  for (const Vector& x : solution.result.trajectory.x) {
    const Eigen::Vector2d p = x.segment<2>(game.stateOffset(car));
    if (std::abs(p.x() - 30.0) >= 4.5) continue;
    EXPECT_LT(p.y(), 1.75) << "beside the parked car at x = " << p.x();
    ++beside;
  }
  EXPECT_GE(beside, 2);
}

// The ego of a planning problem at step 0, at `speed` behind a car at `gap` m (centre to centre) that drives at
// `leader_speed`.
CommonRoadScenario egoBehind(double gap, double speed, double leader_speed) {
  CommonRoadScenario s = straightRoad(1);
  addCar(s, 1, 20.0 + gap, 0.0, 0.0, leader_speed);
  CommonRoadPlanningProblem p;
  p.id = 100;
  p.initial_state.position = Eigen::Vector2d(20.0, 0.0);
  p.initial_state.velocity = speed;
  s.planning_problems.push_back(p);
  return s;
}

TEST(CommonRoadRouteChoice, TheEgoMovedOnToT0StaysBehindTheRoadUserAheadOfIt) {
  // 12 m behind a car at 6 m/s, at 10 m/s: moved on at its own speed for 1.5 s it would stand 6 m behind that
  // car's centre, 1.5 m from its bumper, closing at 4 m/s. It keeps its gap of 12 m and drives at 6 m/s.
  std::vector<std::string> warnings;
  const Agent close = agentNamed(imported(egoBehind(12.0, 10.0, 6.0), 15, &warnings), "ego");
  EXPECT_NEAR(close.x0(0), 20.0 + 6.0 * 1.5, 1e-6);
  EXPECT_NEAR(close.x0(3), 6.0, 1e-9);
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings.front().find("kept behind car_1"), std::string::npos) << warnings.front();
  // 60 m behind, more than 2 s at its speed: it drives on at its own speed (15 m), and keeps that speed.
  const Agent far = agentNamed(imported(egoBehind(60.0, 10.0, 6.0), 15), "ego");
  EXPECT_NEAR(far.x0(0), 20.0 + 10.0 * 1.5, 1e-6);
  EXPECT_NEAR(far.x0(3), 10.0, 1e-9);
  // 30 m behind: it may close in to 2 s at 10 m/s (20 m between the bumpers), no further.
  const Agent mid = agentNamed(imported(egoBehind(30.0, 10.0, 6.0), 15), "ego");
  const double leader_at_t0 = 20.0 + 30.0 + 6.0 * 1.5, bumpers = 0.5 * (4.5 + 4.508);
  EXPECT_NEAR(leader_at_t0 - mid.x0(0) - bumpers, 20.0, 1e-6);
  EXPECT_NEAR(mid.x0(3), 6.0, 1e-9);
}

}  // namespace
}  // namespace pilqr
