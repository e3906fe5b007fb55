// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The node's topics around one pilqr::Planner (docs/ros.md): odometry and
// goals in; plans, velocity commands, waypoints and a JSON status out, at a
// fixed rate.
//
// Threads. The replans (a wall timer) and the goal callbacks run on the
// global callback queue, which main() serves: they never overlap, which is
// the Planner's thread-safety contract. Odometry arrives on a queue and a
// thread of its own, with the watchdog's timer, so that arrival times stay
// true and a stale odometry stops the robots even while a long replan runs.
// The stop signal's zero commands come from the signal thread. Every
// command goes through one CommandGate.
//
// Observed agents (Settings::observe) are planned for, from their odometry,
// but not commanded; with Settings::estimate the Planner re-estimates their
// parameters from the window of their measured states every replan.
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "command_gate.hpp"
#include "master_watch.hpp"
#include "measured_states.hpp"
#include "node_settings.hpp"
#include "pilqr/mpc/planner.hpp"

namespace pilqr::ros_adapter {

// The 99th percentile of the recent latencies (a fixed window, no growth).
class Percentile {
 public:
  explicit Percentile(std::size_t window) : values_(window, 0.0), sorted_(window, 0.0) {}
  void add(double v);
  double p99();

 private:
  std::vector<double> values_, sorted_;
  std::size_t next_ = 0, count_ = 0;
};

class PlannerNode {
 public:
  PlannerNode(const Game& game, const Settings& settings, ros::NodeHandle& nh);
  ~PlannerNode();
  PlannerNode(const PlannerNode&) = delete;
  PlannerNode& operator=(const PlannerNode&) = delete;

  // Every robot commanded zero, for good (the stop signal; any thread).
  void stopForGood();
  // The topics to register again with a restarted master.
  std::vector<MasterWatch::Topic> topics() const;
  int planHorizon() const { return planner_.options().plan_horizon; }
  // The status reports whether the master answers (null: not watched).
  void setMasterWatch(const MasterWatch* watch) { master_ = watch; }

 private:
  // An observed agent (Settings::observe) has only its odometry: no goal, plan or commands.
  struct AgentIo {
    bool commanded = true;
    ros::Subscriber odom, goal;
    ros::Publisher plan, cmd_vel, waypoint;
  };
  using Clock = std::chrono::steady_clock;

  static PlannerOptions plannerOptions(const Game& game, const Settings& s);
  bool inFrame(const std::string& frame) const { return frame.empty() || frame == settings_.frame_id; }
  void onOdometry(int i, const nav_msgs::Odometry& m);
  void onGoal(int i, const geometry_msgs::PoseStamped& m);
  // Zero Twist to every agent, and a waypoint holding its last measured pose.
  void publishZero();
  // The watchdog (odometry thread): halts the gate when an agent's odometry goes stale.
  void watch();
  void tick();
  void publishPlan(const Plan& plan);
  void publishStatus(nlohmann::json status);
  // Before the first command: the initial plan from the agents at rest (Settings::initial_plan).
  void planInitially(double t);
  // The online estimates (labels and values) and the last refit, for the status.
  nlohmann::json estimationStatus(const Plan& plan) const;
  std::string names(const std::vector<int>& agents) const;

  Game game_;
  Settings settings_;
  Planner planner_;
  MeasuredStates measured_;
  CommandGate gate_;
  ros::CallbackQueue odometry_queue_;  // before the subscriptions on it: it outlives them
  std::vector<AgentIo> agents_;
  ros::Publisher status_;
  std::optional<ros::AsyncSpinner> odometry_spinner_;
  ros::WallTimer timer_, watchdog_;
  const MasterWatch* master_ = nullptr;
  MeasuredStates::Freshness freshness_, watched_;  // the tick's and the watchdog's
  Vector x_, ahead_;
  Clock::time_point start_;
  std::optional<Clock::time_point> last_tick_;
  double measured_rate_ = 0.0;
  Percentile latency_;
  nlohmann::json initial_plan_;  // the initial plan's outcome (null: none yet, or off)
};

}  // namespace pilqr::ros_adapter
