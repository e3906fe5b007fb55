// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// pilqr_ros's settings: plain flags (--scenario FILE --rate 20 ...) first,
// then the node's private parameters (_scenario:=FILE _rate:=20.0 on the
// command line, or set on the parameter server, e.g. by roslaunch), then the
// defaults. Bad values end the process with exit code 2 and a usage line.
//
// roscpp's ros::init writes `_name:=value` arguments to the parameter server
// and waits for the master to do it. The node takes them out of the arguments
// it gives ros::init and writes them itself once the master answers, so that
// the settings, help and bad values answer at once, master or not.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pilqr/sensitivity/online_estimator.hpp"

namespace pilqr::ros_adapter {

struct Settings {
  std::string scenario;
  double rate = 20.0;
  std::optional<int> plan_horizon;
  double odom_timeout = 0.5;
  std::string frame_id = "world";
  // The first plan, solved at rest before any command (Planner::initialPlan),
  // as pilqr mpc does: on by default; its budget in s (0: only the iteration caps).
  bool initial_plan = true;
  double initial_time_budget = 0.0;
  // Agents the node observes (their odometry) and does not command; the
  // estimated parameters (online estimation, docs/inverse.md) over a window
  // of that many measured states.
  std::vector<std::string> observe, estimate;
  int window = 10;
  // The estimation's prior, as pilqr mpc's --estimate-prior, --estimate-prior-width
  // and --estimate-noise: centred on the 'scenario' values, the 'previous'
  // estimate, or 'none'; PATH=W[,W...] widths over the defaults; the residuals'
  // standard deviation it is weighed against (unset: the library's default).
  std::string estimate_prior = "scenario";
  std::vector<std::string> estimate_prior_width;
  std::optional<double> estimate_noise;
  // PlannerOptions::constraint_backoff (m): hard constraints planned this
  // much tighter, for a robot pushed off its plan by about a third of it per period.
  double constraint_backoff = 0.0;
};

struct CommandLine {
  // What the flags and the `_name:=value` arguments set (flags win).
  std::optional<std::string> scenario, frame_id, estimate_prior;
  std::optional<double> rate, odom_timeout, initial_time_budget, constraint_backoff, estimate_noise;
  std::optional<int> plan_horizon, window;
  std::optional<bool> initial_plan;
  std::optional<std::vector<std::string>> observe, estimate, estimate_prior_width;
  std::vector<std::pair<std::string, std::string>> private_parameters;  // name (no '_'), value
  // argv[0], remappings (a:=b) and special arguments (__ns:=, __name:=,
  // __master:=, ...): what ros::init gets.
  std::vector<std::string> ros_arguments;
};

// Before ros::init and without a master. Exits 0 on --help, 2 on a bad flag or value.
CommandLine parseCommandLine(int argc, char** argv);

// The settings the command line fixes; the rest at their defaults.
Settings settingsFromCommandLine(const CommandLine& line);

// After the master answered: the private parameters on the server for what
// the command line left unset, checked (exit 2). Writes the command line's
// `_name:=value` arguments to the server first, typed as roscpp types them.
Settings settingsWithServer(const CommandLine& line);

// The online estimation that `s` asks for (s.estimate not empty), its prior's
// widths checked against the scenario: throws std::invalid_argument naming
// the setting (estimate, estimate_prior_width) for a bad one.
OnlineEstimationOptions estimationOptions(const Game& game, const Settings& s, const SolverOptions& solver);

// The command line's `_name:=value` arguments onto the parameter server
// (again, after a master restart).
void writePrivateParameters(const CommandLine& line);

// A list setting's entries: separated by ';' or white space (and ',' with
// `commas`: agent names; a parameter path has commas inside its brackets).
std::vector<std::string> splitList(const std::string& text, bool commas);

// Exit code 2 with the usage line and `message`.
[[noreturn]] void usage(const std::string& message, int code = 2);

}  // namespace pilqr::ros_adapter
