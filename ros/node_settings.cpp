// SPDX-License-Identifier: BSD-3-Clause
#include "node_settings.hpp"

#include <ros/param.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <tuple>

#include "pilqr/sensitivity/online_estimation_settings.hpp"

namespace pilqr::ros_adapter {
namespace {

double number(const std::string& name, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  usage(name + " needs a number, got '" + text + "'");
}

int wholeNumber(const std::string& name, const std::string& text) {
  const double v = number(name, text);
  if (v != std::floor(v) || std::abs(v) > 1e9) usage(name + " needs a whole number of steps, got '" + text + "'");
  return static_cast<int>(v);
}

bool truth(const std::string& name, const std::string& text) {
  if (text == "true" || text == "True" || text == "TRUE" || text == "1") return true;
  if (text == "false" || text == "False" || text == "FALSE" || text == "0") return false;
  usage(name + " needs true or false, got '" + text + "'");
}

// The prior's own values, as pilqr mpc checks them (its names: onlinePriorMeanFromName).
void checkEstimationPrior(const Settings& s) {
  try {
    if (s.estimate_prior != "none") onlinePriorMeanFromName(s.estimate_prior);
  } catch (const std::invalid_argument& e) {
    usage(std::string("estimate_prior: ") + e.what() + " (or 'none': no prior)");
  }
  if (s.estimate_noise && (!(*s.estimate_noise > 0.0) || !std::isfinite(*s.estimate_noise)))
    usage("estimate_noise must be positive");
}

// The prior against the other settings: only once the server's are in, which may complete them.
void checkEstimationPriorUse(const Settings& s) {
  if (s.estimate.empty() && (s.estimate_prior != "scenario" || !s.estimate_prior_width.empty() || s.estimate_noise))
    usage("estimate_prior, estimate_prior_width and estimate_noise are for estimate");
  if (s.estimate_prior == "none" && (!s.estimate_prior_width.empty() || s.estimate_noise))
    usage("estimate_prior_width and estimate_noise need a prior (not estimate_prior none)");
}

// `with_server`: the server's settings are in (the scenario and what completes a setting may come from there).
void check(const Settings& s, bool with_server) {
  if (with_server && s.scenario.empty()) usage("no scenario: give _scenario:=FILE or --scenario FILE");
  if (!(s.rate > 0.0) || !std::isfinite(s.rate)) usage("rate must be positive");
  if (!(s.odom_timeout > 0.0) || !std::isfinite(s.odom_timeout)) usage("odom_timeout must be positive");
  if (s.plan_horizon && *s.plan_horizon <= 0) usage("plan_horizon must be a positive number of steps");
  if (!(s.initial_time_budget >= 0.0) || !std::isfinite(s.initial_time_budget))
    usage("initial_time_budget must be a non-negative number of seconds");
  if (!(s.constraint_backoff >= 0.0) || !std::isfinite(s.constraint_backoff))
    usage("constraint_backoff must be a non-negative distance (m)");
  if (s.window < 2) usage("window must be at least 2 measured states");
  if (!s.estimate.empty() && s.observe.empty())
    usage("estimate needs the agents it observes: give observe (the agents the node does not command)");
  checkEstimationPrior(s);
  if (with_server) checkEstimationPriorUse(s);
}

// One setting by its parameter name (flags use dashes or underscores).
void set(CommandLine& line, const std::string& name, const std::string& value, bool from_flag) {
  auto put = [&](auto& slot, auto v) {
    if (from_flag || !slot) slot = v;
  };
  if (name == "scenario") put(line.scenario, value);
  else if (name == "rate") put(line.rate, number(from_flag ? "--rate" : "rate", value));
  else if (name == "plan_horizon")
    put(line.plan_horizon, wholeNumber(from_flag ? "--plan-horizon" : "plan_horizon", value));
  else if (name == "odom_timeout") put(line.odom_timeout, number(from_flag ? "--odom-timeout" : "odom_timeout", value));
  else if (name == "frame_id") put(line.frame_id, value);
  else if (name == "initial_plan") put(line.initial_plan, truth(from_flag ? "--initial-plan" : "initial_plan", value));
  else if (name == "initial_time_budget")
    put(line.initial_time_budget, number(from_flag ? "--initial-time-budget" : "initial_time_budget", value));
  else if (name == "constraint_backoff")
    put(line.constraint_backoff, number(from_flag ? "--constraint-backoff" : "constraint_backoff", value));
  else if (name == "window") put(line.window, wholeNumber(from_flag ? "--window" : "window", value));
  else if (name == "estimate_prior") put(line.estimate_prior, value);
  else if (name == "estimate_noise")
    put(line.estimate_noise, number(from_flag ? "--estimate-noise" : "estimate_noise", value));
  else if (name == "observe" || name == "estimate" || name == "estimate_prior_width") {
    auto& slot = name == "observe" ? line.observe : name == "estimate" ? line.estimate : line.estimate_prior_width;
    // A flag is repeated, once per entry; a parameter holds the whole list.
    if (from_flag) {
      if (!slot) slot.emplace();
      slot->push_back(value);
    } else if (!slot) {
      slot = splitList(value, name == "observe");
    }
  } else if (from_flag) usage("unknown argument '--" + name + "'");
}

// roscpp's typing of a `_name:=value` argument: int, else double, else bool, else string.
void writeParameter(const std::string& name, const std::string& value) {
  const std::string key = "~" + name;
  char* end = nullptr;
  const long i = std::strtol(value.c_str(), &end, 10);
  if (!value.empty() && *end == '\0' && i >= INT32_MIN && i <= INT32_MAX)
    return ros::param::set(key, static_cast<int>(i));
  const double d = std::strtod(value.c_str(), &end);
  if (!value.empty() && *end == '\0') return ros::param::set(key, d);
  if (value == "true" || value == "True" || value == "TRUE") return ros::param::set(key, true);
  if (value == "false" || value == "False" || value == "FALSE") return ros::param::set(key, false);
  ros::param::set(key, value);
}

}  // namespace

std::vector<std::string> splitList(const std::string& text, bool commas) {
  std::vector<std::string> out;
  std::string entry;
  for (char c : text + ";") {
    if (c == ';' || c == ' ' || c == '\t' || c == '\n' || (commas && c == ',')) {
      if (!entry.empty()) out.push_back(entry);
      entry.clear();
    } else {
      entry += c;
    }
  }
  return out;
}

[[noreturn]] void usage(const std::string& message, int code) {
  (code == 0 ? std::cout : std::cerr)
      << "pilqr_ros: " << message << "\n"
      << "usage: pilqr_ros _scenario:=FILE [_rate:=20.0] [_plan_horizon:=N] [_odom_timeout:=0.5] "
         "[_frame_id:=world]\n"
      << "                 [_initial_plan:=true] [_initial_time_budget:=0] [_observe:=AGENT,...] "
         "[_estimate:='PATH;...'] [_window:=10] [_constraint_backoff:=0]\n"
      << "                 [_estimate_prior:=scenario|previous|none] [_estimate_prior_width:='PATH=W[,W...];...'] "
         "[_estimate_noise:=1]\n"
      << "   or: pilqr_ros --scenario FILE [--rate 20] [--plan-horizon N] [--odom-timeout 0.5] "
         "[--frame-id world]\n"
      << "                 [--no-initial-plan] [--initial-time-budget S] [--observe AGENT ...] "
         "[--estimate PATH ...] [--window N] [--constraint-backoff M]\n"
      << "                 [--estimate-prior scenario|previous|none] [--estimate-prior-width PATH=W[,W...] ...] "
         "[--estimate-noise S]\n"
      << "Waits for the ROS master (retrying); SIGINT or SIGTERM stops it at once with zero commands "
         "(exit code 0). docs/ros.md\n";
  std::exit(code);
}

CommandLine parseCommandLine(int argc, char** argv) {
  CommandLine line;
  line.ros_arguments.push_back(argc > 0 ? argv[0] : "pilqr_ros");
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "-h" || arg == "--help") usage("ROS 1 node over pilqr::Planner (docs/ros.md)", 0);
    const auto assign = arg.find(":=");
    if (assign != std::string::npos) {
      if (arg.size() > 1 && arg[0] == '_' && arg[1] != '_')
        line.private_parameters.emplace_back(arg.substr(1, assign - 1), arg.substr(assign + 2));
      else
        line.ros_arguments.push_back(arg);
      continue;
    }
    if (arg == "--no-initial-plan") {
      line.initial_plan = false;
      continue;
    }
    if (arg.rfind("--", 0) != 0 || a + 1 >= argc) usage("unknown or incomplete argument '" + arg + "'");
    std::string name = arg.substr(2);
    for (char& c : name)
      if (c == '-') c = '_';
    set(line, name, argv[++a], true);
  }
  for (const auto& [name, value] : line.private_parameters) set(line, name, value, false);
  return line;
}

Settings settingsFromCommandLine(const CommandLine& line) {
  Settings s;
  if (line.scenario) s.scenario = *line.scenario;
  if (line.rate) s.rate = *line.rate;
  if (line.odom_timeout) s.odom_timeout = *line.odom_timeout;
  if (line.frame_id) s.frame_id = *line.frame_id;
  s.plan_horizon = line.plan_horizon;
  if (line.initial_plan) s.initial_plan = *line.initial_plan;
  if (line.initial_time_budget) s.initial_time_budget = *line.initial_time_budget;
  if (line.window) s.window = *line.window;
  if (line.constraint_backoff) s.constraint_backoff = *line.constraint_backoff;
  if (line.observe) s.observe = *line.observe;
  if (line.estimate) s.estimate = *line.estimate;
  if (line.estimate_prior) s.estimate_prior = *line.estimate_prior;
  if (line.estimate_prior_width) s.estimate_prior_width = *line.estimate_prior_width;
  s.estimate_noise = line.estimate_noise;
  check(s, false);  // the scenario may come from the server
  return s;
}

OnlineEstimationOptions estimationOptions(const Game& game, const Settings& s, const SolverOptions& solver) {
  // As pilqr mpc --estimate: the observed agents' parameters.
  OnlineEstimationSettings e{s.estimate, {}, s.window, s.estimate_prior, s.estimate_prior_width, s.estimate_noise};
  for (const auto& name : s.observe)
    for (int i = 0; i < game.agentCount(); ++i)
      if (game.agents[i].name == name) e.observed_agents.push_back(i);
  return onlineEstimationOptions(game, e, solver,
                                 {"estimate", "estimate_prior", "estimate_prior_width", "estimate_noise"});
}

void writePrivateParameters(const CommandLine& line) {
  for (const auto& [name, value] : line.private_parameters) writeParameter(name, value);
}

Settings settingsWithServer(const CommandLine& line) {
  writePrivateParameters(line);
  Settings s = settingsFromCommandLine(line);
  double d = 0.0;
  int i = 0;
  std::string text;
  if (!line.scenario && ros::param::get("~scenario", text)) s.scenario = text;
  if (!line.rate && ros::param::get("~rate", d)) s.rate = d;
  if (!line.odom_timeout && ros::param::get("~odom_timeout", d)) s.odom_timeout = d;
  if (!line.plan_horizon && ros::param::get("~plan_horizon", i)) s.plan_horizon = i;
  if (!line.frame_id && ros::param::get("~frame_id", text)) s.frame_id = text;
  bool flag = false;
  if (!line.initial_plan && ros::param::get("~initial_plan", flag)) s.initial_plan = flag;
  if (!line.initial_time_budget && ros::param::get("~initial_time_budget", d)) s.initial_time_budget = d;
  if (!line.window && ros::param::get("~window", i)) s.window = i;
  if (!line.constraint_backoff && ros::param::get("~constraint_backoff", d)) s.constraint_backoff = d;
  if (!line.estimate_prior && ros::param::get("~estimate_prior", text)) s.estimate_prior = text;
  if (!line.estimate_noise && ros::param::get("~estimate_noise", d)) s.estimate_noise = d;
  // A list on the server (rosparam's YAML list) or one string of entries.
  std::vector<std::string> list;
  for (auto [name, slot, given] :
       {std::tuple{"~observe", &s.observe, line.observe.has_value()},
        std::tuple{"~estimate", &s.estimate, line.estimate.has_value()},
        std::tuple{"~estimate_prior_width", &s.estimate_prior_width, line.estimate_prior_width.has_value()}}) {
    if (given) continue;
    if (ros::param::get(name, list)) *slot = list;
    else if (ros::param::get(name, text)) *slot = splitList(text, std::string(name) == "~observe");
  }
  check(s, true);
  return s;
}

}  // namespace pilqr::ros_adapter
