// SPDX-License-Identifier: BSD-3-Clause
// pilqr_ros: a ROS 1 node over pilqr::Planner (docs/ros.md). Measured
// odometry in, plans, velocity commands and waypoints out at a fixed rate.
//   pilqr_ros _scenario:=FILE [_rate:=20.0] [_plan_horizon:=N] [_odom_timeout:=0.5] [_frame_id:=world]
//   pilqr_ros --scenario FILE [--rate 20] [--plan-horizon N] [--odom-timeout 0.5] [--frame-id world]
//             [--no-initial-plan] [--initial-time-budget S] [--observe AGENT ...] [--estimate PATH ...] [--window N]
//             [--estimate-prior scenario|previous|none] [--estimate-prior-width PATH=W[,W...] ...] [--estimate-noise S]
// This file is the node's life: settings and the scenario checked before
// anything waits; the master waited for, interruptibly; SIGINT and SIGTERM
// honoured in every state with zero commands wherever they can be sent,
// exit code 0 (planner_node.hpp has the topics, stop_signals.hpp the signals).
#include <ros/master.h>
#include <ros/ros.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "master_watch.hpp"
#include "node_settings.hpp"
#include "odometry_mapping.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "planner_node.hpp"
#include "stop_signals.hpp"

namespace pilqr::ros_adapter {
namespace {

// Time the process has, from the first signal, to end by itself: zero
// commands sent, flushed, connections closed. Past it, it ends anyway.
constexpr std::chrono::milliseconds kStopGrace{600};
// How long zero commands get to leave before the connections close.
constexpr std::chrono::milliseconds kFlush{200};
// A registration with a master that stopped answering gives up after this
// instead of retrying for ever (MasterWatch registers again later).
constexpr double kMasterRetrySeconds = 1.0;

// The scenario, checked for the node: exit code 2 naming the problem.
Game loadChecked(const std::string& path) {
  Game game;
  try {
    game = loadScenarioFile(path);
  } catch (const std::exception& e) {
    std::cerr << "pilqr_ros: " << e.what() << "\n";
    std::exit(2);
  }
  for (const auto& agent : game.agents) {
    std::string why;
    if (!ros::names::validate(agent.name, why)) {
      std::cerr << "pilqr_ros: " << path << ": agent name '" << agent.name << "' is not a valid ROS name (" << why
                << ")\n";
      std::exit(2);
    }
    if (const std::string error = mappingError(agent); !error.empty()) {
      std::cerr << "pilqr_ros: " << path << ": " << error << "\n";
      std::exit(2);
    }
  }
  return game;
}

// The observed agents and estimated parameters against the scenario: exit code 2 naming the problem.
void checkAgainst(const Game& game, const Settings& settings) {
  auto fail = [&](const std::string& message) {
    std::cerr << "pilqr_ros: " << settings.scenario << ": " << message << "\n";
    std::exit(2);
  };
  for (const auto& name : settings.observe)
    if (std::none_of(game.agents.begin(), game.agents.end(), [&](const Agent& a) { return a.name == name; }))
      fail("observe: no agent named '" + name + "'");
  if (std::all_of(game.agents.begin(), game.agents.end(), [&](const Agent& a) {
        return std::find(settings.observe.begin(), settings.observe.end(), a.name) != settings.observe.end();
      }))
    fail("observe: every agent is observed, none is left to command");
  if (settings.estimate.empty()) return;
  try {
    estimationOptions(game, settings, SolverOptions{});  // the paths and the prior's widths
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
}

bool hasMasterUri(const CommandLine& line) {
  if (std::getenv("ROS_MASTER_URI")) return true;
  for (const auto& a : line.ros_arguments)
    if (a.rfind("__master:=", 0) == 0) return true;
  return false;
}

int run(int argc, char** argv) {
  stop_signals::install(kStopGrace);  // first: every thread started later inherits the blocked signals
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // ROS_INFO lines reach a log file as they happen
  const CommandLine line = parseCommandLine(argc, argv);
  const Settings early = settingsFromCommandLine(line);
  // roscpp aborts without a master URI: say so instead.
  if (!hasMasterUri(line)) usage("ROS_MASTER_URI is not set (e.g. export ROS_MASTER_URI=http://localhost:11311)");
  std::vector<std::string> ros_args = line.ros_arguments;
  std::vector<char*> ros_argv;
  for (auto& a : ros_args) ros_argv.push_back(a.data());
  int ros_argc = static_cast<int>(ros_argv.size());
  ros::init(ros_argc, ros_argv.data(), "pilqr_ros", ros::init_options::NoSigintHandler);
  ros::master::setRetryTimeout(ros::WallDuration(kMasterRetrySeconds));

  // A scenario named on the command line is checked before the wait.
  std::optional<Game> game;
  if (!early.scenario.empty()) {
    game = loadChecked(early.scenario);
    checkAgainst(*game, early);
  }
  if (!waitForMaster()) return 0;
  const Settings settings = settingsWithServer(line);
  if (!game || settings.scenario != early.scenario) game = loadChecked(settings.scenario);
  checkAgainst(*game, settings);
  if (stop_signals::requested()) return 0;

  {
    ros::NodeHandle nh;  // ros::start(): the master answered just now
    PlannerNode node(*game, settings, nh);
    stop_signals::setOnStop([&node] { node.stopForGood(); });
    MasterWatch watch(node.topics(), [&line] { writePrivateParameters(line); });
    node.setMasterWatch(&watch);
    ROS_INFO("pilqr_ros: %s, %d agents (%zu observed), %.1f Hz, plan %d steps, odometry timeout %.2f s, "
             "initial plan %s, %zu estimated parameters",
             game->name.c_str(), game->agentCount(), settings.observe.size(), settings.rate, node.planHorizon(),
             settings.odom_timeout, settings.initial_plan ? "on" : "off", settings.estimate.size());
    while (ros::ok() && !stop_signals::requested())
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.01));
    if (ros::ok()) {
      node.stopForGood();
      std::this_thread::sleep_for(kFlush);
    } else {
      ROS_WARN("pilqr_ros: ROS shut the node down (a node of the same name started?)");
    }
    stop_signals::clearOnStop();
    node.setMasterWatch(nullptr);
  }
  ros::shutdown();
  return 0;
}

}  // namespace
}  // namespace pilqr::ros_adapter

int main(int argc, char** argv) {
  int code = 0;
  try {
    code = pilqr::ros_adapter::run(argc, argv);
  } catch (const std::invalid_argument& e) {  // the Planner's refusal of the game or a setting
    std::cerr << "pilqr_ros: " << e.what() << "\n";
    code = 2;
  } catch (const std::exception& e) {
    std::cerr << "pilqr_ros: internal error: " << e.what() << " (please report)\n";
    code = 4;
  }
  pilqr::ros_adapter::stop_signals::finished();
  return code;
}
