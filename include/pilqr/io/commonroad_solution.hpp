// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// One agent of a result as a CommonRoad solution (`pilqr export commonroad`;
// the format and the state mapping: docs/commonroad.md, "Solutions"): a
// point-mass trajectory (x, y, xVelocity, yVelocity, time) or a kinematic
// single-track one (x, y, steeringAngle, velocity, orientation, time) for a
// planning problem, one state per knot, time steps counted from the result's
// commonroad.t0.
#include <optional>
#include <string>
#include <vector>

#include "pilqr/io/commonroad_evaluation.hpp"

namespace pilqr {

struct CommonRoadSolutionOptions {
  std::string agent = "ego";
  std::optional<int> planning_problem;  // default: the result's commonroad.planning_problem
  std::string vehicle_model;            // "PM" or "KS"; "": KS for agents with a heading, PM otherwise
  int vehicle_type = 2;                 // 1 Ford Escort, 2 BMW 320i, 3 VW Vanagon (CommonRoad's vehicle types)
  std::string cost_function;            // JB1, SA1, WX1, SM1, SM2, SM3, MW1, TR1; "": SM1 (KS) or JB1 (PM)
};

struct CommonRoadSolutionState {
  int time = 0;  // the recording's time step
  double x = 0, y = 0;
  double x_velocity = 0, y_velocity = 0;              // PM
  double steering_angle = 0, velocity = 0, orientation = 0;  // KS
};

struct CommonRoadSolution {
  std::string benchmark_id;  // e.g. KS2:SM1:USA_US101-3_3_T-1:2018b
  std::string vehicle_model, cost_function;
  int vehicle_type = 2;
  int planning_problem = 0;
  std::optional<double> computation_time;  // s: the result's solve time
  std::vector<CommonRoadSolutionState> states;
  std::vector<std::string> warnings;
};

// InputError naming the flag or the result's field: an agent the result does not have (the names listed), a
// model its dynamics cannot be written as, a cost function the model does not support, no planning problem id,
// a result dt that is not the scene's time step.
CommonRoadSolution commonRoadSolution(const PlannedScene& result, const CommonRoadSolutionOptions& options);

// The solution file's XML text (<CommonRoadSolution benchmark_id=...><ksTrajectory planningProblem=...>...).
std::string commonRoadSolutionXml(const CommonRoadSolution& solution);

// The wheelbase (m) of a CommonRoad vehicle type (1, 2, 3): the distance of the axles, a + b.
double commonRoadWheelbase(int vehicle_type);

}  // namespace pilqr
