// SPDX-License-Identifier: BSD-3-Clause
// The CommonRoad reader: the three shipped scenarios (counts against the raw
// text, not the parser), both format versions of one scene, and malformed
// inputs (file, line and element path in the message).
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "pilqr/io/commonroad.hpp"
#include "pilqr/io/input_error.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

int occurrences(const std::string& text, const std::string& pattern) {
  const std::regex re(pattern);
  return static_cast<int>(std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator()));
}


// The error message of reading `xml`, or "" when it reads.
std::string readError(const std::string& xml) {
  try {
    readCommonRoadString(xml, "scene.xml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CommonRoadReader, ShippedScenariosHaveWhatTheirTextHolds) {
  for (const char* name : {"USA_US101-3_3_T-1.xml", "FRA_Anglet-1_1_T-1.xml", "ZAM_Tutorial-1_2_T-1.xml"}) {
    SCOPED_TRACE(name);
    const std::string text = test::readText(test::commonRoadPath(name));
    const CommonRoadScenario s = readCommonRoadFile(test::commonRoadPath(name));
    EXPECT_EQ(s.source, test::commonRoadPath(name));
    EXPECT_DOUBLE_EQ(s.dt, 0.1);
    EXPECT_EQ(static_cast<int>(s.lanelets.size()), occurrences(text, "<lanelet id="));
    EXPECT_EQ(static_cast<int>(s.dynamic_obstacles.size()),
              occurrences(text, "<dynamicObstacle id=") + occurrences(text, "<role>dynamic</role>"));
    EXPECT_EQ(static_cast<int>(s.static_obstacles.size()),
              occurrences(text, "<staticObstacle id=") + occurrences(text, "<role>static</role>"));
    EXPECT_EQ(static_cast<int>(s.planning_problems.size()), occurrences(text, "<planningProblem id="));
    int states = 0, points = 0;
    for (const auto& o : s.dynamic_obstacles) states += static_cast<int>(o.trajectory.size());
    for (const auto& l : s.lanelets) points += static_cast<int>(l.left.points.size() + l.right.points.size());
    EXPECT_EQ(states, occurrences(text, "<state>"));
    // Every <point> is a bound's, an initial state's, or a (traffic sign's) position.
    EXPECT_EQ(points + states + static_cast<int>(s.dynamic_obstacles.size() + s.static_obstacles.size() +
                                                 s.planning_problems.size()) +
                  occurrences(text, "<trafficSign id="),
              occurrences(text, "<point>"));
    EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
    for (const auto& o : s.dynamic_obstacles) {
      ASSERT_EQ(o.shape.size(), 1u);
      EXPECT_EQ(o.shape[0].kind, CommonRoadShape::Kind::kRectangle);
      EXPECT_EQ(o.lastTimeStep(), o.initial_state.time_step + static_cast<int>(o.trajectory.size()));
      ASSERT_NE(o.stateAt(o.lastTimeStep()), nullptr);
      EXPECT_EQ(o.stateAt(o.lastTimeStep() + 1), nullptr);
    }
  }
}

TEST(CommonRoadReader, VersionsTypesAndStatesOfTheShippedFiles) {
  const CommonRoadScenario us101 = readCommonRoadFile(test::commonRoadPath("USA_US101-3_3_T-1.xml"));
  EXPECT_EQ(us101.version, "2018b");
  EXPECT_EQ(us101.benchmark_id, "USA_US101-3_3_T-1");
  const CommonRoadDynamicObstacle* car = us101.dynamicObstacle(363);
  ASSERT_NE(car, nullptr);
  EXPECT_EQ(car->type, "car");
  EXPECT_DOUBLE_EQ(car->shape[0].length, 4.1148);  // <length>4.1148</length>, line 3925
  EXPECT_DOUBLE_EQ(car->shape[0].width, 2.4079);
  EXPECT_DOUBLE_EQ(car->initial_state.orientation, -0.7727);
  EXPECT_DOUBLE_EQ(*car->initial_state.velocity, 10.6621);
  EXPECT_FALSE(car->initial_state.acceleration.has_value());
  EXPECT_EQ(car->line, 3920);  // <obstacle id="363">
  ASSERT_NE(car->stateAt(1), nullptr);
  EXPECT_DOUBLE_EQ(car->stateAt(1)->orientation, -0.7596);
  const CommonRoadPlanningProblem& problem = us101.planning_problems.at(0);
  EXPECT_EQ(problem.id, 396);
  ASSERT_EQ(problem.goals.size(), 1u);
  EXPECT_EQ(problem.goals[0].lanelets, std::vector<int>{31});
  EXPECT_DOUBLE_EQ(problem.goals[0].time_step->start, 30);
  EXPECT_DOUBLE_EQ(problem.goals[0].velocity->end, 8.6007);
  const CommonRoadLanelet* lane = us101.lanelet(33);
  ASSERT_NE(lane, nullptr);
  EXPECT_EQ(lane->successors, std::vector<int>{27});
  ASSERT_TRUE(lane->adjacent_left && lane->adjacent_right);
  EXPECT_EQ(lane->adjacent_left->id, 31);
  EXPECT_TRUE(lane->adjacent_right->same_direction);

  const CommonRoadScenario anglet = readCommonRoadFile(test::commonRoadPath("FRA_Anglet-1_1_T-1.xml"));
  EXPECT_EQ(anglet.version, "2020a");
  const CommonRoadDynamicObstacle* truck = anglet.dynamicObstacle(30);
  ASSERT_NE(truck, nullptr);
  EXPECT_EQ(truck->type, "truck");
  EXPECT_DOUBLE_EQ(*truck->initial_state.acceleration, 0.057077);
  EXPECT_FALSE(anglet.lanelet(86824)->adjacent_left->same_direction);  // drivingDir="opposite"
  EXPECT_EQ(anglet.lanelet(86824)->types, std::vector<std::string>{"urban"});
  // Max-speed signs: every lanelet referring to one has its value, the others none.
  const std::string text = test::readText(test::commonRoadPath("FRA_Anglet-1_1_T-1.xml"));
  int limited = 0;
  for (const auto& l : anglet.lanelets) {
    EXPECT_EQ(l.speed_limit.has_value(), !l.traffic_signs.empty()) << l.id;
    if (l.speed_limit) EXPECT_DOUBLE_EQ(*l.speed_limit, 13.88888888888889) << l.id;
    limited += l.speed_limit.has_value();
  }
  EXPECT_EQ(limited, occurrences(text, "<trafficSignRef "));

  const CommonRoadScenario tutorial = readCommonRoadFile(test::commonRoadPath("ZAM_Tutorial-1_2_T-1.xml"));
  ASSERT_EQ(tutorial.static_obstacles.size(), 1u);
  const CommonRoadStaticObstacle& parked = tutorial.static_obstacles[0];
  EXPECT_EQ(parked.type, "parkedVehicle");
  EXPECT_DOUBLE_EQ(parked.initial_state.position.x(), 30.0);
  EXPECT_DOUBLE_EQ(parked.initial_state.position.y(), 3.5);
  EXPECT_EQ(tutorial.lanelets[0].left.line_marking, "unknown");
  EXPECT_DOUBLE_EQ(tutorial.planning_problems[0].goals[0].orientation->start, -1.0491);
}

TEST(CommonRoadReader, CenterLineAndOutline) {
  CommonRoadLanelet l;
  l.left.points = {Eigen::Vector2d(0, 2), Eigen::Vector2d(10, 2)};
  l.right.points = {Eigen::Vector2d(0, -2), Eigen::Vector2d(10, -1)};
  const auto center = l.centerLine();
  ASSERT_EQ(center.size(), 2u);
  EXPECT_EQ(center[1], Eigen::Vector2d(10, 0.5));
  const auto ring = l.outline();
  ASSERT_EQ(ring.size(), 4u);
  EXPECT_EQ(ring[2], Eigen::Vector2d(10, -1));
  EXPECT_EQ(ring[3], Eigen::Vector2d(0, -2));
}

// One scene, a lanelet and a moving car, in either format.
std::string scene(const std::string& version, bool old_obstacles) {
  const std::string car_head = old_obstacles ? "  <obstacle id=\"7\">\n    <role>dynamic</role>\n"
                                             : "  <dynamicObstacle id=\"7\">\n";
  const std::string car_tail = old_obstacles ? "  </obstacle>\n" : "  </dynamicObstacle>\n";
  return "<?xml version='1.0' encoding='UTF-8'?>\n"
         "<commonRoad timeStepSize=\"0.2\" commonRoadVersion=\"" + version + "\" benchmarkID=\"ZAM_Test-1\">\n"
         "  <lanelet id=\"1\">\n"
         "    <leftBound><point><x>0</x><y>2</y></point><point><x>50</x><y>2</y></point></leftBound>\n"
         "    <rightBound><point><x>0</x><y>-2</y></point><point><x>50</x><y>-2</y></point></rightBound>\n" +
         std::string(old_obstacles ? "    <speedLimit>20</speedLimit>\n" : "") +
         "  </lanelet>\n" + car_head +
         "    <type>car</type>\n"
         "    <shape><rectangle><length>4.5</length><width>1.8</width></rectangle></shape>\n"
         "    <initialState><position><point><x>1</x><y>0</y></point></position>"
         "<orientation><exact>0</exact></orientation><time><exact>0</exact></time>"
         "<velocity><exact>5</exact></velocity></initialState>\n"
         "    <trajectory>\n"
         "      <state><position><point><x>2</x><y>0</y></point></position>"
         "<orientation><exact>0</exact></orientation><time><exact>1</exact></time>"
         "<velocity><exact>5</exact></velocity></state>\n"
         "    </trajectory>\n" + car_tail +
         "  <planningProblem id=\"9\">\n"
         "    <initialState><position><point><x>10</x><y>0</y></point></position>"
         "<orientation><exact>0</exact></orientation><time><exact>0</exact></time>"
         "<velocity><exact>8</exact></velocity><yawRate><exact>0</exact></yawRate>"
         "<slipAngle><exact>0</exact></slipAngle></initialState>\n"
         "    <goalState><position><rectangle><length>10</length><width>4</width>"
         "<orientation>0</orientation><center><x>45</x><y>0</y></center></rectangle></position>"
         "<time><intervalStart>10</intervalStart><intervalEnd>20</intervalEnd></time></goalState>\n"
         "  </planningProblem>\n"
         "</commonRoad>\n";
}

TEST(CommonRoadReader, BothFormatsGiveTheSameScene) {
  const CommonRoadScenario old = readCommonRoadString(scene("2018b", true));
  const CommonRoadScenario now = readCommonRoadString(scene("2020a", false));
  for (const CommonRoadScenario* s : {&old, &now}) {
    EXPECT_DOUBLE_EQ(s->dt, 0.2);
    ASSERT_EQ(s->dynamic_obstacles.size(), 1u);
    const auto& car = s->dynamic_obstacles[0];
    EXPECT_EQ(car.id, 7);
    EXPECT_EQ(car.line, s == &old ? 8 : 7);
    ASSERT_EQ(car.trajectory.size(), 1u);
    EXPECT_EQ(car.trajectory[0].position, Eigen::Vector2d(2, 0));
    EXPECT_EQ(car.trajectory[0].line, s == &old ? 14 : 12);
    const auto& goal = s->planning_problems.at(0).goals.at(0);
    ASSERT_EQ(goal.regions.size(), 1u);
    EXPECT_EQ(goal.regions[0].center, Eigen::Vector2d(45, 0));
    EXPECT_DOUBLE_EQ(goal.time_step->end, 20);
  }
  EXPECT_DOUBLE_EQ(*old.lanelets[0].speed_limit, 20.0);
  EXPECT_FALSE(now.lanelets[0].speed_limit.has_value());
}

TEST(CommonRoadReader, MalformedInputsNameFileLineAndElement) {
  const std::string good = scene("2020a", false);
  ASSERT_EQ(readError(good), "");
  EXPECT_EQ(readError(test::replaced(good, "<x>50</x><y>2</y>", "<x>5O</x><y>2</y>")),
            "scene.xml:4: lanelet[id=1]/leftBound/point[1]/x: not a number: '5O'");
  // XML Schema numbers: a leading + is one, hexadecimal or a digit separator is not.
  EXPECT_EQ(readCommonRoadString(test::replaced(good, "<x>50</x><y>2</y>", "<x>+50.5e0</x><y>2</y>"))
                .lanelets[0].left.points[1].x(),
            50.5);
  EXPECT_EQ(readError(test::replaced(good, "<x>50</x><y>2</y>", "<x>0x32</x><y>2</y>")),
            "scene.xml:4: lanelet[id=1]/leftBound/point[1]/x: not a number: '0x32'");
  EXPECT_EQ(readError(test::replaced(good, "<x>50</x><y>2</y>", "<x>inf</x><y>2</y>")),
            "scene.xml:4: lanelet[id=1]/leftBound/point[1]/x: not a number: 'inf'");
  EXPECT_EQ(readError(test::replaced(good, "commonRoadVersion=\"2020a\"", "commonRoadVersion=\"2017a\"")),
            "scene.xml:2: commonRoad/@commonRoadVersion: unknown format version '2017a' (read: 2018b, 2020a)");
  EXPECT_EQ(readError(test::replaced(good, " commonRoadVersion=\"2020a\"", "")),
            "scene.xml:2: commonRoad: missing attribute commonRoadVersion");
  EXPECT_EQ(readError(test::replaced(good, "timeStepSize=\"0.2\"", "timeStepSize=\"-1\"")),
            "scene.xml:2: commonRoad/@timeStepSize: must be > 0");
  EXPECT_EQ(readError(test::replaced(good, "timeStepSize=\"0.2\"", "timeStepSize=\"0.2s\"")),
            "scene.xml:2: commonRoad/@timeStepSize: not a number: '0.2s'");
  EXPECT_EQ(readError(test::replaced(good, "<rightBound><point><x>0</x><y>-2</y></point>", "<rightBound>")),
            "scene.xml:5: lanelet[id=1]/rightBound: a bound needs at least 2 points, got 1");
  EXPECT_EQ(readError(test::replaced(good, "<point><x>50</x><y>-2</y></point></rightBound>",
                               "<point><x>50</x><y>-2</y></point><point><x>60</x><y>-2</y></point></rightBound>")),
            "scene.xml:3: lanelet[id=1]: leftBound has 2 points and rightBound 3: CommonRoad pairs them, they must "
            "be as many");
  EXPECT_EQ(readError(test::replaced(good, "    <type>car</type>\n", "")), "scene.xml:7: dynamicObstacle[id=7]: missing <type>");
  EXPECT_EQ(readError(test::replaced(good, "<shape><rectangle><length>4.5</length>", "<shape><rectangle><length>0</length>")),
            "scene.xml:9: dynamicObstacle[id=7]/shape/rectangle[0]/length: must be > 0");
  EXPECT_EQ(readError(test::replaced(good, "<time><exact>1</exact>", "<time><exact>0</exact>")),
            "scene.xml:12: dynamicObstacle[id=7]/trajectory/state[0]/time: time step 0 does not follow 0: states "
            "must be in increasing time");
  EXPECT_EQ(readError(test::replaced(good, "<velocity><exact>5</exact></velocity></state>",
                               "<velocity><exact>fast</exact></velocity></state>")),
            "scene.xml:12: dynamicObstacle[id=7]/trajectory/state[0]/velocity/exact: not a number: 'fast'");
  EXPECT_EQ(readError(test::replaced(good, "<state><position><point><x>2</x><y>0</y></point></position>",
                               "<state><position><circle><radius>1</radius></circle></position>")),
            "scene.xml:12: dynamicObstacle[id=7]/trajectory/state[0]/position: missing <point>: only exact positions "
            "are read for states (shapes are read in goal states)");
  EXPECT_EQ(readError(test::replaced(good, "<dynamicObstacle id=\"7\">", "<dynamicObstacle id=\"seven\">")),
            "scene.xml:7: dynamicObstacle/@id: not an integer: 'seven'");
  EXPECT_EQ(readError(test::replaced(good, "</commonRoad>", "</commonroad>")).rfind("scene.xml:19: not well-formed XML", 0),
            0u);
  EXPECT_EQ(readError("<scenario/>"), "scene.xml:1: the root element is <scenario>, not <commonRoad>: not a "
                                      "CommonRoad scenario");
  const std::string old = scene("2018b", true);
  EXPECT_EQ(readError(test::replaced(old, "<role>dynamic</role>", "<role>moving</role>")),
            "scene.xml:9: obstacle[id=7]/role: must be 'dynamic' or 'static', got 'moving'");
  EXPECT_EQ(readError(test::replaced(old, "<speedLimit>20</speedLimit>", "<speedLimit>20 km/h</speedLimit>")),
            "scene.xml:6: lanelet[id=1]/speedLimit: not a number: '20 km/h'");
  try {
    readCommonRoadFile("/nonexistent/scene.xml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/scene.xml: cannot open the file");
  }
}

TEST(CommonRoadReader, OdditiesAreWarnings) {
  std::string xml = test::replaced(scene("2020a", false), "  </lanelet>", "    <successor ref=\"99\"/>\n  </lanelet>");
  xml = test::replaced(xml, "<orientation><exact>0</exact></orientation><time><exact>1</exact>",
                 "<orientation><intervalStart>0</intervalStart><intervalEnd>0.2</intervalEnd></orientation>"
                 "<time><exact>1</exact>");
  const CommonRoadScenario s = readCommonRoadString(xml, "scene.xml");
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_EQ(s.warnings[0], "scene.xml:13: dynamicObstacle[id=7]/trajectory/state[0]/orientation: an interval, read "
                           "as its midpoint");
  EXPECT_EQ(s.warnings[1], "scene.xml:3: lanelet[id=1]: successor 99 is not a lanelet of the file");
  EXPECT_DOUBLE_EQ(s.dynamic_obstacles[0].trajectory[0].orientation, 0.1);
}

}  // namespace
}  // namespace pilqr
