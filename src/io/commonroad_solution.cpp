// SPDX-License-Identifier: BSD-3-Clause
// A result's agent as a CommonRoad solution file (docs/commonroad.md, "Solutions").
#include "pilqr/io/commonroad_solution.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include <pugixml.hpp>

#include "pilqr/io/input_error.hpp"

namespace pilqr {
namespace {

// Below this speed (m/s) a yaw rate says nothing of the steering angle: the previous knot's angle is kept.
constexpr double kSteeringSpeed = 0.1;

const std::vector<std::string> kCostFunctions{"JB1", "SA1", "WX1", "SM1", "SM2", "SM3", "MW1", "TR1"};
const std::vector<std::string> kPointMassCostFunctions{"JB1", "WX1", "MW1"};  // what CommonRoad scores a PM by

std::string commaList(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

bool isOneOf(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string xmlNumber(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v == 0.0 ? 0.0 : v);  // no "-0"
  return text;
}

// The yaw rate at each knot: from the unicycle's ω control where the result has controls, else from the heading
// change to the next knot; the last knot repeats the one before.
std::vector<double> yawRates(const PlannedAgent& a, double dt) {
  const std::size_t n = a.states.size();
  std::vector<double> rate(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    if (a.dynamics == "unicycle" && !a.controls.empty() && !a.controls.front().empty())
      rate[k] = a.controls[std::min(k, a.controls.size() - 1)][0];
    else if (k + 1 < n)
      rate[k] = std::remainder(a.states[k + 1][2] - a.states[k][2], 2.0 * std::numbers::pi) / dt;
    else if (k > 0)
      rate[k] = rate[k - 1];
  }
  return rate;
}

// The steering angle of a kinematic single-track model at each knot: the bicycle's own δ control where it has
// one; else atan(L ω / v) with the vehicle type's wheelbase L, held over knots slower than kSteeringSpeed.
std::vector<double> steeringAngles(const PlannedAgent& a, double dt, double wheelbase) {
  const std::size_t n = a.states.size();
  std::vector<double> delta(n, 0.0);
  if (a.dynamics == "bicycle" && !a.controls.empty() && !a.controls.front().empty()) {
    for (std::size_t k = 0; k < n; ++k) delta[k] = a.controls[std::min(k, a.controls.size() - 1)][0];
    return delta;
  }
  const std::vector<double> rate = yawRates(a, dt);
  double held = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double v = a.states[k][3];
    if (std::abs(v) > kSteeringSpeed) held = std::atan(wheelbase * rate[k] / v);
    delta[k] = held;
  }
  return delta;
}

}  // namespace

double commonRoadWheelbase(int vehicle_type) {
  // a + b of CommonRoad's vehicle parameters (vehicle models documentation): Ford Escort, BMW 320i, VW Vanagon.
  switch (vehicle_type) {
    case 1: return 0.88392 + 1.50876;
    case 2: return 1.156 + 1.422;
    case 3: return 1.3314 + 1.4616;
    default: throw InputError("", 0, "--vehicle-type", "must be 1, 2 or 3, got " + std::to_string(vehicle_type));
  }
}

CommonRoadSolution commonRoadSolution(const PlannedScene& result, const CommonRoadSolutionOptions& options) {
  const auto fail = [&](const std::string& field, const std::string& message) -> void {
    throw InputError(result.source, 0, field, message);
  };
  const PlannedAgent* agent = nullptr;
  std::vector<std::string> names;
  for (const PlannedAgent& a : result.agents) {
    names.push_back(a.name);
    if (a.name == options.agent) agent = &a;
  }
  if (!agent) fail("--agent", "the result has no agent '" + options.agent + "' (its agents: " + commaList(names) + ")");
  if (agent->states.empty()) fail("--agent", "agent '" + agent->name + "' has no states");

  CommonRoadSolution out;
  const bool heading = agent->dynamics == "unicycle" || agent->dynamics == "bicycle";
  const bool velocity = agent->dynamics == "double_integrator";
  if (!heading && !velocity)
    fail("--agent", "agent '" + agent->name + "' is a " +
                        (agent->dynamics.empty() ? std::string("model the result does not name") : agent->dynamics) +
                        ": only unicycle, bicycle (KS or PM) and double_integrator (PM) agents are written");
  out.vehicle_model = options.vehicle_model.empty() ? (heading ? "KS" : "PM") : options.vehicle_model;
  if (out.vehicle_model != "KS" && out.vehicle_model != "PM")
    fail("--vehicle-model", "must be KS (kinematic single-track) or PM (point mass), got '" + out.vehicle_model + "'");
  if (out.vehicle_model == "KS" && !heading)
    fail("--vehicle-model", "a kinematic single-track trajectory needs a heading and a speed; agent '" +
                                agent->name + "' is a " + agent->dynamics + ": write it as PM");
  out.vehicle_type = options.vehicle_type;
  const double wheelbase = commonRoadWheelbase(out.vehicle_type);
  out.cost_function = options.cost_function.empty() ? (out.vehicle_model == "KS" ? "SM1" : "JB1") : options.cost_function;
  if (!isOneOf(kCostFunctions, out.cost_function))
    fail("--cost-function", "unknown cost function '" + out.cost_function + "' (known: " + commaList(kCostFunctions) + ")");
  if (out.vehicle_model == "PM" && !isOneOf(kPointMassCostFunctions, out.cost_function))
    fail("--cost-function", "CommonRoad scores a point-mass solution by " + commaList(kPointMassCostFunctions) +
                                " only, not by " + out.cost_function);

  if (options.planning_problem) {
    out.planning_problem = *options.planning_problem;
  } else if (result.planning_problem) {
    out.planning_problem = *result.planning_problem;
  } else {
    fail("--planning-problem", "the result names no planning problem (no commonroad.planning_problem): give its id");
  }
  if (result.recording_dt && std::abs(result.dt - *result.recording_dt) > 1e-9 * *result.recording_dt)
    fail("dt", "the result's time step " + xmlNumber(result.dt) + " s is not the scene's " +
                   xmlNumber(*result.recording_dt) + " s (commonroad.dt): a solution has one state per time step");
  std::string scene = result.benchmark_id.empty() ? result.scenario : result.benchmark_id;
  if (scene.empty()) fail("scenario", "the result names no scene (no commonroad.benchmark_id, no scenario)");
  std::string version = result.version;
  if (version.empty()) {
    version = "2020a";
    out.warnings.push_back("the result does not say the scene's format version (commonroad.version): 2020a assumed");
  }
  out.benchmark_id = out.vehicle_model + std::to_string(out.vehicle_type) + ":" + out.cost_function + ":" + scene +
                     ":" + version;
  if (result.solve_time_ms && *result.solve_time_ms > 0.0) out.computation_time = *result.solve_time_ms / 1000.0;

  const int t0 = result.t0.value_or(0);
  const std::vector<double> delta =
      out.vehicle_model == "KS" ? steeringAngles(*agent, result.dt, wheelbase) : std::vector<double>();
  for (std::size_t k = 0; k < agent->states.size(); ++k) {
    const std::vector<double>& x = agent->states[k];
    CommonRoadSolutionState s;
    s.time = t0 + static_cast<int>(k);
    s.x = x[0], s.y = x[1];
    if (heading) {
      s.orientation = x[2], s.velocity = x[3];
      s.x_velocity = x[3] * std::cos(x[2]), s.y_velocity = x[3] * std::sin(x[2]);
    } else {
      s.x_velocity = x[2], s.y_velocity = x[3];
    }
    if (!delta.empty()) s.steering_angle = delta[k];
    out.states.push_back(s);
  }
  return out;
}

std::string commonRoadSolutionXml(const CommonRoadSolution& solution) {
  pugi::xml_document doc;
  auto declaration = doc.append_child(pugi::node_declaration);
  declaration.append_attribute("version") = "1.0";
  declaration.append_attribute("encoding") = "UTF-8";
  auto root = doc.append_child("CommonRoadSolution");
  root.append_attribute("benchmark_id") = solution.benchmark_id.c_str();
  if (solution.computation_time) root.append_attribute("computation_time") = xmlNumber(*solution.computation_time).c_str();
  const bool ks = solution.vehicle_model == "KS";
  auto trajectory = root.append_child(ks ? "ksTrajectory" : "pmTrajectory");
  trajectory.append_attribute("planningProblem") = solution.planning_problem;
  const auto field = [](pugi::xml_node state, const char* name, const std::string& text) {
    state.append_child(name).text() = text.c_str();
  };
  for (const CommonRoadSolutionState& s : solution.states) {
    auto state = trajectory.append_child(ks ? "ksState" : "pmState");
    field(state, "x", xmlNumber(s.x));
    field(state, "y", xmlNumber(s.y));
    if (ks) {
      field(state, "steeringAngle", xmlNumber(s.steering_angle));
      field(state, "velocity", xmlNumber(s.velocity));
      field(state, "orientation", xmlNumber(s.orientation));
    } else {
      field(state, "xVelocity", xmlNumber(s.x_velocity));
      field(state, "yVelocity", xmlNumber(s.y_velocity));
    }
    field(state, "time", std::to_string(s.time));
  }
  std::ostringstream text;
  doc.save(text, "  ", pugi::format_default, pugi::encoding_utf8);
  return text.str();
}

}  // namespace pilqr
