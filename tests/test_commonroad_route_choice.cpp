// SPDX-License-Identifier: BSD-3-Clause
// The lane an imported road user is routed along (docs/commonroad.md, "Lane
// changes, detours and the ego's start"), on synthetic straight roads where
// the answer is known: a car whose lateral speed (from its positions before
// t0, else a clear one from its heading) carries it over its lane's line soon
// is routed into that neighbour and settles there; one whose lane a parked car
// blocks detours into a free neighbour; the ego imported after its planning
// problem's step stays behind the road user ahead of it in its lane.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "pilqr/costs/lane_term.hpp"
#include "pilqr/io/commonroad.hpp"
#include "pilqr/io/commonroad_import.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/shapes/polygon.hpp"
#include "pilqr/shapes/polyline.hpp"
#include "pilqr/solve/solve_game.hpp"

namespace pilqr {
namespace {

constexpr double kLaneWidth = 3.5, kRoadLength = 300.0;

// Lanes 1, 2, ... from right to left, each kLaneWidth wide, centred on y = (id - 1) * kLaneWidth, driving in +x.
// Split at x = `split` (0: not split), each lane is two lanelets: id up to there, 10 + id after.
CommonRoadScenario straightRoad(int lanes, double split = 0.0) {
  CommonRoadScenario s;
  s.source = "road.xml";
  s.version = "2020a";
  s.dt = 0.1;
  const auto piece = [&](int id, double from, double to, int base) {
    CommonRoadLanelet l;
    l.id = base + id;
    const double y = (id - 1) * kLaneWidth;
    for (double x = from; x <= to + 1e-9; x += 50.0) {
      l.left.points.emplace_back(x, y + 0.5 * kLaneWidth);
      l.right.points.emplace_back(x, y - 0.5 * kLaneWidth);
    }
    if (id > 1) l.adjacent_right = CommonRoadAdjacent{base + id - 1, true};
    if (id < lanes) l.adjacent_left = CommonRoadAdjacent{base + id + 1, true};
    return l;
  };
  for (int id = 1; id <= lanes; ++id) {
    if (split <= 0.0) {
      s.lanelets.push_back(piece(id, 0.0, kRoadLength, 0));
      continue;
    }
    CommonRoadLanelet first = piece(id, 0.0, split, 0), second = piece(id, split, kRoadLength, 10);
    first.successors = {second.id};
    second.predecessors = {first.id};
    s.lanelets.push_back(first);
    s.lanelets.push_back(second);
  }
  return s;
}

CommonRoadShape rectangle(double length, double width) {
  CommonRoadShape r;
  r.length = length, r.width = width;
  return r;
}

// A car recorded at constant velocity for 4 s from (x, y) at `heading` and `speed`; `recorded_heading`, when
// given, is the heading its states say (NGSIM's scatter about the direction it moves in).
void addCar(CommonRoadScenario& s, int id, double x, double y, double heading, double speed,
            std::optional<double> recorded_heading = std::nullopt) {
  CommonRoadDynamicObstacle o;
  o.id = id;
  o.type = "car";
  o.shape = {rectangle(4.5, 1.8)};
  for (int k = 0; k <= 40; ++k) {
    CommonRoadState st;
    st.time_step = k;
    st.position = Eigen::Vector2d(x, y) + speed * k * s.dt * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    st.orientation = recorded_heading.value_or(heading);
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

Game importedWithRoutes(const CommonRoadScenario& s, int t0 = 0, std::vector<std::string>* warnings = nullptr,
              double horizon_s = 3.0) {
  CommonRoadImportOptions options;
  options.t0 = t0;
  options.horizon_s = horizon_s;
  const CommonRoadImport out = importCommonRoad(s, options);
  if (warnings) *warnings = out.warnings;
  return loadScenarioString(out.yaml, s.source);
}

const Agent& agentByName(const Game& game, const std::string& name) {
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

TEST(CommonRoadRouteChoice, AtTheFirstStepOnlyAClearHeadingIntoTheLeftLaneRoutesACarThere) {
  // One state per car: its heading is all there is. 0.5 m left of its lane's centre, 1.25 m from the line: at
  // 1.5 m/s sideways it crosses after 0.83 s, at 1.0 m/s after 1.25 s (later than the rule's 1 s). 1.4 m left,
  // 0.35 m from the line, at 0.4 m/s it crosses after 0.88 s, but that slow a drift is NGSIM's heading noise.
  CommonRoadScenario s = straightRoad(2);
  addCar(s, 1, 20.0, 0.5, headingFor(1.5, 15.0), 15.0);
  addCar(s, 2, 80.0, 0.5, headingFor(1.0, 15.0), 15.0);
  addCar(s, 3, 140.0, 1.4, headingFor(0.4, 15.0), 15.0);
  addCar(s, 4, 200.0, 0.5, headingFor(-1.5, 15.0), 15.0);  // towards the right: there is no lane there
  const Game game = importedWithRoutes(s);
  EXPECT_EQ(firstLane(agentByName(game, "car_1")), "2");
  EXPECT_EQ(firstLane(agentByName(game, "car_2")), "1");
  EXPECT_EQ(firstLane(agentByName(game, "car_3")), "1");
  EXPECT_EQ(firstLane(agentByName(game, "car_4")), "1");
  // The car changing lanes keeps its lateral motion (no pull to a centre line) and is turned along the new lane.
  EXPECT_EQ(laneParameter(agentByName(game, "car_1"), "weight_lateral"), 0.0);
  EXPECT_GT(laneParameter(agentByName(game, "car_1"), "weight_heading"), 0.0);
  // car_2 and car_3 cross within 3 s, on no clear signal: undecided, their lane term holds them neither to its
  // centre line nor to its heading (they go on along their own), at their speed along the lane.
  for (const char* name : {"car_2", "car_3"}) {
    EXPECT_EQ(laneParameter(agentByName(game, name), "weight_lateral"), 0.0) << name;
    EXPECT_EQ(laneParameter(agentByName(game, name), "weight_heading"), 0.0) << name;
    EXPECT_GT(laneParameter(agentByName(game, name), "weight_speed"), 0.0) << name;
  }
}

TEST(CommonRoadRouteChoice, ImportedWithUndecidedLaneTheAmbiguousCarIsHeldInItsLane) {
  // As scripts/fit_commonroad.py imports its observations: the car whose heading crosses its line in 1.25 s on no
  // clear signal is held at its offset like every lane keeper.
  CommonRoadScenario s = straightRoad(2);
  addCar(s, 2, 80.0, 0.5, headingFor(1.0, 15.0), 15.0);
  CommonRoadImportOptions options;
  options.undecided_follow_heading = false;
  const Game game = loadScenarioString(importCommonRoad(s, options).yaml, s.source);
  const Agent& car = agentByName(game, "car_2");
  EXPECT_EQ(firstLane(car), "1");
  EXPECT_NEAR(laneParameter(car, "offset"), 0.5, 1e-6);
  EXPECT_GT(laneParameter(car, "weight_lateral"), 0.0);
  EXPECT_GT(laneParameter(car, "weight_heading"), 0.0);
}

TEST(CommonRoadRouteChoice, AtTheFirstStepACarWhoseHeadingIsNoSignalKeepsItsLaneAndOffset) {
  // Sideways at 0.2 m/s (below the scatter of a recorded heading), or at 0.5 m/s with its line 5.5 s away: both
  // keep their lane, held at their t0 offset.
  CommonRoadScenario s = straightRoad(2);
  addCar(s, 1, 20.0, 0.5, headingFor(0.2, 15.0), 15.0);
  addCar(s, 2, 80.0, -1.0, headingFor(0.5, 15.0), 15.0);
  const Game game = importedWithRoutes(s);
  for (const auto& [name, offset] : {std::pair{"car_1", 0.5}, std::pair{"car_2", -1.0}}) {
    const Agent& car = agentByName(game, name);
    EXPECT_EQ(firstLane(car), "1") << name;
    EXPECT_NEAR(laneParameter(car, "offset"), offset, 1e-6) << name;
    EXPECT_GT(laneParameter(car, "weight_lateral"), 0.0) << name;
    EXPECT_GT(laneParameter(car, "weight_heading"), 0.0) << name;
  }
}

TEST(CommonRoadRouteChoice, ACarWhoseHeadingCannotTellTheBranchesOfAForkApartIsUndecided) {
  // Lanelet 1 ends at x = 100, where it forks into 2 (straight on) and 3 (bearing left at 5.7 degrees, then
  // straight): the two overlap for their first metres. car_1, 1.5 m past the fork, points halfway between them;
  // car_2, beside it, points along lanelet 2: the branch 5.7 degrees off cannot be the one it follows.
  CommonRoadScenario s;
  s.source = "fork.xml";
  s.version = "2020a";
  s.dt = 0.1;
  const auto lanelet = [&](int id, const std::vector<Eigen::Vector2d>& centre) {
    CommonRoadLanelet l;
    l.id = id;
    for (std::size_t i = 0; i < centre.size(); ++i) {
      const Eigen::Vector2d along = i + 1 < centre.size() ? centre[i + 1] - centre[i] : centre[i] - centre[i - 1];
      const Eigen::Vector2d left = 0.5 * kLaneWidth * Eigen::Vector2d(-along.y(), along.x()).normalized();
      l.left.points.push_back(centre[i] + left);
      l.right.points.push_back(centre[i] - left);
    }
    return l;
  };
  CommonRoadLanelet trunk = lanelet(1, {{0.0, 0.0}, {50.0, 0.0}, {100.0, 0.0}});
  CommonRoadLanelet straight = lanelet(2, {{100.0, 0.0}, {150.0, 0.0}, {250.0, 0.0}});
  CommonRoadLanelet bearing = lanelet(3, {{100.0, 0.0}, {150.0, 5.0}, {250.0, 5.0}});
  trunk.successors = {2, 3};
  straight.predecessors = bearing.predecessors = {1};
  s.lanelets = {trunk, straight, bearing};
  const double half = 0.5 * std::atan2(5.0, 50.0);
  addCar(s, 1, 101.5, 0.0, half, 10.0);
  addCar(s, 2, 101.5, -0.5, 0.0, 10.0);
  const Game game = importedWithRoutes(s);
  const Agent& between = agentByName(game, "car_1");
  EXPECT_EQ(laneParameter(between, "weight_lateral"), 0.0);
  EXPECT_EQ(laneParameter(between, "weight_heading"), 0.0);
  const Agent& along = agentByName(game, "car_2");
  EXPECT_EQ(firstLane(along), "2");
  EXPECT_GT(laneParameter(along, "weight_lateral"), 0.0);
  EXPECT_GT(laneParameter(along, "weight_heading"), 0.0);
}

TEST(CommonRoadRouteChoice, AfterTheFirstStepThePositionsBeforeT0TellTheLateralSpeedNotTheHeading) {
  // Imported at t0 = 5 (0.5 s recorded before it). car_1 moves left at 1 m/s, 1.25 m from its line at t0 (it
  // crosses after 1.25 s), but its recorded heading is the lane's; car_2 drives straight 0.75 m from its line,
  // its recorded heading pointing at the line at 1 m/s (0.75 s), as NGSIM's noisy headings do.
  CommonRoadScenario s = straightRoad(2);
  addCar(s, 1, 20.0, 0.0, headingFor(1.0, 15.0), 15.0, 0.0);
  addCar(s, 2, 100.0, 1.0, 0.0, 15.0, headingFor(1.0, 15.0));
  const Game game = importedWithRoutes(s, 5);
  EXPECT_EQ(firstLane(agentByName(game, "car_1")), "2");
  EXPECT_EQ(firstLane(agentByName(game, "car_2")), "1");
}

TEST(CommonRoadRouteChoice, ACarChangingLanesSettlesInItsNewLane) {
  // Three lanes, 6 s: at its t0 velocity (1.5 m/s sideways) the car would cross the middle lane and leave the
  // road on the left (9.5 m); the new lane's heading weight turns it along the middle lane, in it.
  CommonRoadScenario s = straightRoad(3);
  addCar(s, 1, 20.0, 0.5, headingFor(1.5, 15.0), 15.0);
  const Game game = importedWithRoutes(s, 0, nullptr, 6.0);
  ASSERT_EQ(firstLane(agentByName(game, "car_1")), "2");
  const GameSolution solution = solveGame(game, SolveRequest{});
  ASSERT_TRUE(solution.result.converged());
  const Vector& last = solution.result.trajectory.x.back();
  EXPECT_GT(last(1), 0.5 * kLaneWidth);
  EXPECT_LT(last(1), 1.5 * kLaneWidth);
  EXPECT_LT(std::abs(last(3) * std::sin(last(2))), 0.5) << "still crossing at the end: " << last.transpose();
}

TEST(CommonRoadRouteChoice, ACarWhoseLaneAParkedCarBlocksDetoursIntoAFreeNeighbour) {
  // The middle one of three lanes, a parked car 30 m ahead: to the right (drivers keep right), or to the left
  // when the car already moves that way or the right lane is blocked too.
  CommonRoadScenario s = straightRoad(3);
  addCar(s, 1, 0.0, kLaneWidth, 0.0, 20.0);
  addParkedCar(s, 9, 30.0, kLaneWidth);
  EXPECT_EQ(firstLane(agentByName(importedWithRoutes(s), "car_1")), "1");
  // Detouring, it is pulled to the new lane's centre line (not kept at its offset from it).
  EXPECT_NEAR(laneParameter(agentByName(importedWithRoutes(s), "car_1"), "offset"), 0.0, 1e-9);

  CommonRoadScenario leaning = straightRoad(3);
  addCar(leaning, 1, 0.0, kLaneWidth, headingFor(0.2, 20.0), 20.0);
  addParkedCar(leaning, 9, 30.0, kLaneWidth);
  EXPECT_EQ(firstLane(agentByName(importedWithRoutes(leaning), "car_1")), "3");

  CommonRoadScenario right_blocked = straightRoad(3);
  addCar(right_blocked, 1, 0.0, kLaneWidth, 0.0, 20.0);
  addParkedCar(right_blocked, 9, 30.0, kLaneWidth);
  addParkedCar(right_blocked, 10, 40.0, 0.0);
  EXPECT_EQ(firstLane(agentByName(importedWithRoutes(right_blocked), "car_1")), "3");

  // A parked car beyond its reach (20 m/s x 3 s + 30 m) or behind it does not move it.
  CommonRoadScenario far = straightRoad(3);
  addCar(far, 1, 0.0, kLaneWidth, 0.0, 20.0);
  addParkedCar(far, 9, 120.0, kLaneWidth);
  addParkedCar(far, 10, -20.0, kLaneWidth);
  EXPECT_EQ(firstLane(agentByName(importedWithRoutes(far), "car_1")), "2");
}

TEST(CommonRoadRouteChoice, AParkedCarInTheNextLaneletOfTheLaneBlocksItToo) {
  // The lanes end at x = 150, where their successors begin: the car at x = 100 reaches 90 m ahead, so a parked
  // car at x = 160 (in the successor) blocks its lane, one at x = 200 does not.
  CommonRoadScenario s = straightRoad(3, 150.0);
  addCar(s, 1, 100.0, kLaneWidth, 0.0, 20.0);
  addParkedCar(s, 9, 160.0, kLaneWidth);
  EXPECT_EQ(firstLane(agentByName(importedWithRoutes(s), "car_1")), "1");

  CommonRoadScenario beyond = straightRoad(3, 150.0);
  addCar(beyond, 1, 100.0, kLaneWidth, 0.0, 20.0);
  addParkedCar(beyond, 9, 200.0, kLaneWidth);
  EXPECT_EQ(firstLane(agentByName(importedWithRoutes(beyond), "car_1")), "2");
}

TEST(CommonRoadRouteChoice, TheDetouringCarPassesTheParkedCarInItsNewLane) {
  CommonRoadScenario s = straightRoad(3);
  addCar(s, 1, 0.0, kLaneWidth, 0.0, 20.0);
  addParkedCar(s, 9, 30.0, kLaneWidth);
  const Game game = importedWithRoutes(s);
  const GameSolution solution = solveGame(game, SolveRequest{});
  ASSERT_TRUE(solution.result.converged());
  for (const Vector& x : solution.result.trajectory.x)
    if (std::abs(x(0) - 30.0) < 4.5) EXPECT_LT(x(1), 0.5 * kLaneWidth) << "beside the parked car at x = " << x(0);
  EXPECT_NEAR(solution.result.trajectory.x.back()(1), 0.0, 0.3);
}

TEST(CommonRoadRouteChoice, OnTheZamRoadCar42PassesTheParkedCarInTheLaneItIsRecordedIn) {
  // Imported at t0 = 0 its heading is its lane's, and the parked car ahead of it blocks that lane: it is routed
  // into the lane its recording passes the parked car in, and passes it there.
  const CommonRoadScenario scene =
      readCommonRoadFile(std::string(PILQR_TEST_DATA_DIR) + "/commonroad/ZAM_Tutorial-1_2_T-1.xml");
  ASSERT_EQ(scene.static_obstacles.size(), 1u);
  const Eigen::Vector2d parked = scene.static_obstacles.front().initial_state.position;
  const CommonRoadDynamicObstacle* recorded = nullptr;
  for (const auto& o : scene.dynamic_obstacles)
    if (o.id == 42) recorded = &o;
  ASSERT_NE(recorded, nullptr);
  // The lanelet its recording is in beside the parked car: the recorded state nearest to it along x.
  const CommonRoadState* beside_parked = nullptr;
  for (int k = 0; const CommonRoadState* st = recorded->stateAt(k); ++k)
    if (!beside_parked || std::abs(st->position.x() - parked.x()) < std::abs(beside_parked->position.x() - parked.x()))
      beside_parked = st;
  std::string recorded_lane, parked_lane;
  for (const auto& l : scene.lanelets) {
    if (insideRing(l.outline(), beside_parked->position)) recorded_lane = std::to_string(l.id);
    if (insideRing(l.outline(), parked)) parked_lane = std::to_string(l.id);
  }
  ASSERT_FALSE(recorded_lane.empty());
  ASSERT_NE(recorded_lane, parked_lane);

  const Game game = importedWithRoutes(scene);
  int car = -1;
  for (int i = 0; i < game.agentCount(); ++i)
    if (game.agents[i].name == "car_42") car = i;
  ASSERT_GE(car, 0);
  EXPECT_EQ(firstLane(game.agents[car]), recorded_lane);
  const GameSolution solution = solveGame(game, SolveRequest{});
  ASSERT_TRUE(solution.result.converged());
  const Polyline route(game.agents[car].route->centre);
  int beside = 0;
  for (const Vector& x : solution.result.trajectory.x) {
    const Eigen::Vector2d p = x.segment<2>(game.stateOffset(car));
    if (std::abs(p.x() - parked.x()) >= 4.5) continue;
    EXPECT_LT(std::abs(route.project(p).lateral), 0.5 * kLaneWidth) << "beside the parked car at x = " << p.x();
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
  const Agent close = agentByName(importedWithRoutes(egoBehind(12.0, 10.0, 6.0), 15, &warnings), "ego");
  EXPECT_NEAR(close.x0(0), 20.0 + 6.0 * 1.5, 1e-6);
  EXPECT_NEAR(close.x0(3), 6.0, 1e-9);
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings.front().find("kept behind car_1"), std::string::npos) << warnings.front();
  // 60 m behind, more than 2 s at its speed: it drives on at its own speed (15 m), and keeps that speed.
  const Agent far = agentByName(importedWithRoutes(egoBehind(60.0, 10.0, 6.0), 15), "ego");
  EXPECT_NEAR(far.x0(0), 20.0 + 10.0 * 1.5, 1e-6);
  EXPECT_NEAR(far.x0(3), 10.0, 1e-9);
  // 30 m behind: it may close in to 2 s at 10 m/s (20 m between the bumpers), no further.
  const Agent mid = agentByName(importedWithRoutes(egoBehind(30.0, 10.0, 6.0), 15), "ego");
  const double leader_at_t0 = 20.0 + 30.0 + 6.0 * 1.5, bumpers = 0.5 * (4.5 + 4.508);
  EXPECT_NEAR(leader_at_t0 - mid.x0(0) - bumpers, 20.0, 1e-6);
  EXPECT_NEAR(mid.x0(3), 6.0, 1e-9);
}

TEST(CommonRoadRouteChoice, TheEgoMovedOnToT0IsNotHeldBackByACarThatLeftItsLane) {
  // Two lanes; the car 12 m ahead at step 0 moves into the left lane by t0 = 15 (2.5 m/s sideways): the ego
  // drives on at its own speed, as if alone.
  CommonRoadScenario s = egoBehind(12.0, 10.0, 6.0);
  s.lanelets = straightRoad(2).lanelets;
  s.dynamic_obstacles.clear();
  addCar(s, 1, 32.0, 0.0, headingFor(2.5, 6.0), 6.0);
  std::vector<std::string> warnings;
  const Agent ego = agentByName(importedWithRoutes(s, 15, &warnings), "ego");
  EXPECT_NEAR(ego.x0(0), 20.0 + 10.0 * 1.5, 1e-6);
  EXPECT_NEAR(ego.x0(3), 10.0, 1e-9);
  for (const std::string& w : warnings) EXPECT_EQ(w.find("kept behind"), std::string::npos) << w;
}

TEST(CommonRoadRouteChoice, TheEgoMovedOnToT0BehindACarItOverlapsAtItsStepEndsBumperToBumper) {
  // A planning problem 3 m (centre to centre) behind a car: the two overlap at step 0. Moved on, the ego comes
  // no closer than bumper to bumper, not the overlap again.
  const Agent ego = agentByName(importedWithRoutes(egoBehind(3.0, 10.0, 6.0), 15), "ego");
  const double leader_at_t0 = 20.0 + 3.0 + 6.0 * 1.5, bumpers = 0.5 * (4.5 + 4.508);
  EXPECT_NEAR(leader_at_t0 - ego.x0(0), bumpers, 1e-6);
}

}  // namespace
}  // namespace pilqr
