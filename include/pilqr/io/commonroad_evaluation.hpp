// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// How well a result predicts a CommonRoad recording (`pilqr evaluate
// commonroad`; measures and formulas: docs/commonroad.md).
//
// An agent of the result is compared with the dynamic obstacle whose id is
// the number after the last underscore of its name (`car_363`, `truck_3100`).
// Knot k of the result is at time k dt_result after the recording's step t0;
// the recording is read at that time (linearly between two steps when the
// times do not meet). Per agent: the average and final displacement error
// (ADE, FDE) over 0 < t <= H for each horizon H and over all compared knots,
// of the plan and of a constant-velocity prediction from the recorded state at
// t0. Over the scene: overlaps of the vehicles' rectangles (the planned poses
// with the recorded length and width; the recordings among themselves at the
// same times, to tell pre-existing overlaps apart; the planned poses against
// recorded obstacles that are not agents), and the fraction of knots whose
// centre point is outside every lanelet.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pilqr/io/commonroad.hpp"

namespace pilqr {

struct PlannedAgent {
  std::string name;
  std::string dynamics;                   // "" when the result does not say
  std::vector<Eigen::Vector2d> position;  // knots 0..K
  std::vector<double> heading;            // knots 0..K, rad
  std::vector<std::vector<double>> states, controls;  // as the result has them (controls: K rows, or none)
};

// The parts of a result JSON (docs/result-format.md) the evaluation and the
// export read, and its optional "commonroad" block (docs/commonroad.md, "The
// scene's origin"): {"t0": STEP, "planning_problem": ID, "benchmark_id": ...,
// "agents": {NAME: {"length": L, "width": W, ...}}} (sizes for agents that are
// no recorded obstacle).
struct PlannedScene {
  std::string source;
  std::string scenario;  // the result's "scenario" name, "" when it has none
  double dt = 0.0;
  std::vector<PlannedAgent> agents;
  std::optional<int> t0;
  std::optional<int> planning_problem;
  std::string benchmark_id, version;  // of the scene it was imported from ("" when not said)
  std::optional<double> recording_dt;  // the scene's time step, s
  std::optional<double> solve_time_ms;
  std::map<std::string, Eigen::Vector2d> sizes;  // name -> (length, width)
};

// Throws InputError naming the JSON path (e.g. "agents[2].states[4][1]").
PlannedScene readPlannedScene(const std::string& path);
PlannedScene readPlannedSceneString(const std::string& json_text, const std::string& source = "<string>");

struct DisplacementErrors {
  std::vector<std::optional<double>> ade, fde;  // per horizon: null when the comparison does not reach it
  std::optional<double> ade_all, fde_all;       // over all compared knots
};

struct AgentEvaluation {
  std::string name, type;
  int obstacle_id = 0;
  int knots = 0;           // compared knots (k >= 1 with a recording at their time)
  double compared_s = 0;   // time of the last compared knot
  DisplacementErrors plan, constant_velocity;
  double off_road_fraction = 0.0;           // of the plan's knots 0..K
  double recorded_off_road_fraction = 0.0;  // of the recording at the compared knots' times (and t0)
};

struct Overlap {
  std::string a, b;        // agent names, or "obstacle 12" for a recorded obstacle that is no agent
  int first_knot = 0;
  int knots = 0;
  bool recorded_too = false;  // the recordings overlap at every one of those knots (pre-existing)
};

struct EvaluationOptions {
  std::optional<int> t0;                 // when the result has no commonroad.t0 (default 0); must agree with it
  std::vector<double> horizons{1, 2, 3};  // s
};

struct CommonRoadEvaluation {
  int t0 = 0;
  std::string t0_from;  // "flag", "result" or "default"
  std::vector<double> horizons;
  std::vector<AgentEvaluation> agents;
  std::vector<std::pair<std::string, std::string>> not_compared;  // name, why
  DisplacementErrors mean_plan, mean_constant_velocity;            // over the compared agents
  std::vector<Overlap> planned_overlaps;   // between planned footprints, and with other obstacles
  std::vector<Overlap> recorded_overlaps;  // between the compared agents' recordings
  std::vector<std::string> unsized;        // agents left out of the overlap test (no size known)
  int planned_knots = 0, planned_off_road = 0;    // over all agents' knots 0..K
  int recorded_knots = 0, recorded_off_road = 0;  // over the compared agents' recordings
  std::vector<std::string> warnings;
};

// InputError when options.t0 and the result's commonroad.t0 disagree (naming both).
CommonRoadEvaluation evaluateAgainstRecording(const CommonRoadScenario& scenario, const PlannedScene& result,
                                              const EvaluationOptions& options = {});

// A point is on the road when it is inside a lanelet's outline or within 1e-6 m of it.
bool onRoad(const CommonRoadScenario& scenario, const Eigen::Vector2d& p);

}  // namespace pilqr
