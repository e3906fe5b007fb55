// SPDX-License-Identifier: BSD-3-Clause
#include "planner_node.hpp"

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Path.h>
#include <ros/this_node.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <cmath>

#include "odometry_mapping.hpp"
#include "pilqr/geometry/culled_costs.hpp"

namespace pilqr::ros_adapter {
namespace {

double secondsBetween(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

Pose poseOf(const geometry_msgs::Pose& p) {
  return {{p.position.x, p.position.y, p.position.z}, {p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w}};
}

geometry_msgs::Pose poseMsg(const Pose& p) {
  geometry_msgs::Pose m;
  m.position.x = p.position[0];
  m.position.y = p.position[1];
  m.position.z = p.position[2];
  m.orientation.x = p.orientation[0];
  m.orientation.y = p.orientation[1];
  m.orientation.z = p.orientation[2];
  m.orientation.w = p.orientation[3];
  return m;
}

geometry_msgs::Twist twistMsg(const Twist& t) {
  geometry_msgs::Twist m;
  m.linear.x = t.linear[0];
  m.linear.y = t.linear[1];
  m.linear.z = t.linear[2];
  m.angular.x = t.angular[0];
  m.angular.y = t.angular[1];
  m.angular.z = t.angular[2];
  return m;
}

bool finite(const Twist& t) {
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(t.linear[a]) || !std::isfinite(t.angular[a])) return false;
  return true;
}

}  // namespace

void Percentile::add(double v) {
  values_[next_] = v;
  next_ = (next_ + 1) % values_.size();
  count_ = std::min(count_ + 1, values_.size());
}

double Percentile::p99() {
  if (count_ == 0) return 0.0;
  std::copy(values_.begin(), values_.begin() + count_, sorted_.begin());
  std::sort(sorted_.begin(), sorted_.begin() + count_);
  return sorted_[static_cast<std::size_t>(std::ceil(0.99 * count_)) - 1];
}

PlannerNode::PlannerNode(const Game& game, const Settings& settings, ros::NodeHandle& nh)
    : game_(game),
      settings_(settings),
      planner_(game, plannerOptions(game, settings)),
      measured_(game, settings.odom_timeout),
      latency_(400) {
  ros::NodeHandle odometry_nh(nh);
  odometry_nh.setCallbackQueue(&odometry_queue_);
  const int N = game_.agentCount();
  agents_.resize(N);
  for (int i = 0; i < N; ++i) {
    const std::string& name = game_.agents[i].name;
    auto& a = agents_[i];
    a.odom = odometry_nh.subscribe<nav_msgs::Odometry>(
        name + "/odom", 5, [this, i](const nav_msgs::Odometry::ConstPtr& m) { onOdometry(i, *m); });
    a.commanded = std::find(settings_.observe.begin(), settings_.observe.end(), name) == settings_.observe.end();
    if (!a.commanded) continue;
    a.goal = nh.subscribe<geometry_msgs::PoseStamped>(
        name + "/goal", 5, [this, i](const geometry_msgs::PoseStamped::ConstPtr& m) { onGoal(i, *m); });
    a.plan = nh.advertise<nav_msgs::Path>(name + "/plan", 1);
    a.cmd_vel = nh.advertise<geometry_msgs::Twist>(name + "/cmd_vel", 1);
    a.waypoint = nh.advertise<geometry_msgs::PoseStamped>(name + "/waypoint", 1);
  }
  status_ = nh.advertise<std_msgs::String>("pilqr/status", 5);
  x_ = game_.jointInitialState();
  ahead_ = x_;
  start_ = Clock::now();
  // The watchdog looks several times per timeout: a stale agent is caught
  // within odom_timeout + a fifth of it (at most 50 ms late).
  const double watch_period = std::min(0.05, settings_.odom_timeout / 5.0);
  watchdog_ = odometry_nh.createWallTimer(ros::WallDuration(watch_period),
                                          [this](const ros::WallTimerEvent&) { watch(); });
  odometry_spinner_.emplace(1, &odometry_queue_);
  odometry_spinner_->start();
  timer_ = nh.createWallTimer(ros::WallDuration(1.0 / settings_.rate), [this](const ros::WallTimerEvent&) { tick(); });
}

PlannerNode::~PlannerNode() {
  timer_.stop();
  watchdog_.stop();
  if (odometry_spinner_) odometry_spinner_->stop();
}

PlannerOptions PlannerNode::plannerOptions(const Game& game, const Settings& s) {
  PlannerOptions o;
  o.plan_horizon = s.plan_horizon.value_or(game.mpc_defaults.horizon_steps.value_or(game.horizon));
  o.rate = s.rate;
  o.solver.max_iterations = game.solver_defaults.max_iterations.value_or(o.solver.max_iterations);
  o.solver.tolerance = game.solver_defaults.tolerance.value_or(o.solver.tolerance);
  // A robot is commanded every period: each replan gets it, unless the scenario sets a budget.
  const auto budget = game.solver_defaults.settings.find("time_budget");
  o.solver.time_budget = budget != game.solver_defaults.settings.end() ? budget->second
                                                                       : 1.0 / s.rate;
  o.initial_time_budget = s.initial_time_budget;
  o.constraint_backoff = s.constraint_backoff;
  if (!s.estimate.empty()) o.estimation = estimationOptions(game, s, o.solver);
  return o;
}

std::vector<MasterWatch::Topic> PlannerNode::topics() const {
  std::vector<MasterWatch::Topic> out;
  auto add = [&](const std::string& name, const std::string& type, bool published) {
    out.push_back({name, type, published});
  };
  for (const auto& a : agents_) {
    add(a.odom.getTopic(), ros::message_traits::datatype<nav_msgs::Odometry>(), false);
    if (!a.commanded) continue;
    add(a.goal.getTopic(), ros::message_traits::datatype<geometry_msgs::PoseStamped>(), false);
    add(a.plan.getTopic(), ros::message_traits::datatype<nav_msgs::Path>(), true);
    add(a.cmd_vel.getTopic(), ros::message_traits::datatype<geometry_msgs::Twist>(), true);
    add(a.waypoint.getTopic(), ros::message_traits::datatype<geometry_msgs::PoseStamped>(), true);
  }
  add(status_.getTopic(), ros::message_traits::datatype<std_msgs::String>(), true);
  std::vector<std::string> advertised;
  ros::this_node::getAdvertisedTopics(advertised);
  if (std::find(advertised.begin(), advertised.end(), "/rosout") != advertised.end())
    add("/rosout", "rosgraph_msgs/Log", true);  // roscpp's log topic
  return out;
}

void PlannerNode::onOdometry(int i, const nav_msgs::Odometry& m) {
  const Agent& agent = game_.agents[i];
  if (!inFrame(m.header.frame_id)) {
    ROS_WARN_THROTTLE(2.0, "%s/odom: frame '%s' is not the planning frame '%s'; ignored", agent.name.c_str(),
                      m.header.frame_id.c_str(), settings_.frame_id.c_str());
    return;
  }
  const Twist twist{{m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z},
                    {m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z}};
  const auto x = stateFromOdometry(agent, poseOf(m.pose.pose), twist);
  if (!x) {
    ROS_WARN_THROTTLE(2.0, "%s/odom: not finite; ignored", agent.name.c_str());
    return;
  }
  measured_.record(i, *x, Clock::now());
}

void PlannerNode::onGoal(int i, const geometry_msgs::PoseStamped& m) {
  const Agent& agent = game_.agents[i];
  if (!inFrame(m.header.frame_id)) {
    ROS_WARN("%s/goal: frame '%s' is not the planning frame '%s'; rejected", agent.name.c_str(),
             m.header.frame_id.c_str(), settings_.frame_id.c_str());
    return;
  }
  const auto goal = goalFromPose(agent, planner_.game().agents[i].tracking.goal, poseOf(m.pose));
  if (!goal) {
    ROS_WARN("%s/goal: not finite; rejected", agent.name.c_str());
    return;
  }
  planner_.setGoal(i, *goal);
  ROS_INFO("%s: new goal (%.3f, %.3f)", agent.name.c_str(), (*goal)(0), (*goal)(1));
}

std::string PlannerNode::names(const std::vector<int>& agents) const {
  std::string out;
  for (int i : agents) out += (out.empty() ? "" : ", ") + game_.agents[i].name;
  return out;
}

void PlannerNode::publishZero() {
  const ros::Time now = ros::Time::now();
  Vector x;
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    if (!agents_[i].commanded) continue;
    agents_[i].cmd_vel.publish(geometry_msgs::Twist());
    if (!measured_.latest(static_cast<int>(i), x)) continue;
    geometry_msgs::PoseStamped hold;  // position-controlled robots: stay where last measured
    hold.header.stamp = now;
    hold.header.frame_id = settings_.frame_id;
    hold.pose = poseMsg(poseFromState(game_.agents[i], x));
    agents_[i].waypoint.publish(hold);
  }
}

void PlannerNode::stopForGood() {
  gate_.stop([this] { publishZero(); });
}

void PlannerNode::watch() {
  measured_.classify(Clock::now(), watched_);
  if (watched_.stale.empty()) return;
  if (gate_.halt([this] { publishZero(); }))
    ROS_WARN("pilqr_ros: odometry of %s older than %.2f s: every robot commanded zero until it is back",
             names(watched_.stale).c_str(), settings_.odom_timeout);
}

void PlannerNode::planInitially(double t) {
  const Plan& initial = planner_.initialPlan(t, x_);
  initial_plan_ = {{"status", std::string(statusName(initial.status))},
                   {"iterations", initial.iterations},
                   {"solve_time_ms", initial.solve_time_ms},
                   {"fallback", std::string(fallbackName(initial.fallback))}};
  ROS_INFO("pilqr_ros: initial plan %s after %d iterations in %.1f ms", std::string(statusName(initial.status)).c_str(),
           initial.iterations, initial.solve_time_ms);
}

nlohmann::json PlannerNode::estimationStatus(const Plan& plan) const {
  const OnlineEstimator& e = *planner_.estimator();
  nlohmann::json values = nlohmann::json::object();
  for (int j = 0; j < e.parameters().size(); ++j) values[e.parameters().label(j)] = e.theta()(j);
  return {{"estimates", values},
          {"refitted", plan.estimated},
          {"changed", plan.estimate_changed},
          {"rms", plan.estimation_rms},
          {"time_ms", plan.estimation_time_ms},
          {"window", e.windowSize()},
          {"failed_predictions", e.failedPredictions()}};
}

void PlannerNode::publishStatus(nlohmann::json status) {
  status["time"] = secondsBetween(start_, Clock::now());
  status["rate_hz"] = measured_rate_;
  status["odom_timeout"] = settings_.odom_timeout;
  if (master_) status["master"] = master_->connected() ? "connected" : "lost";
  if (!settings_.observe.empty()) status["observed"] = settings_.observe;
  if (!initial_plan_.is_null()) status["initial_plan"] = initial_plan_;
  std_msgs::String m;
  m.data = status.dump();
  status_.publish(m);
}

void PlannerNode::tick() {
  const Clock::time_point begin = Clock::now();
  const double t = secondsBetween(start_, begin);
  if (last_tick_) {
    const double period = secondsBetween(*last_tick_, begin);
    measured_rate_ = measured_rate_ > 0.0 ? 0.9 * measured_rate_ + 0.1 / period : 1.0 / period;
  }
  last_tick_ = begin;

  measured_.classify(begin, freshness_);
  std::vector<std::string> missing, stale;
  for (int i : freshness_.missing) missing.push_back(game_.agents[i].name);
  for (int i : freshness_.stale) stale.push_back(game_.agents[i].name);
  nlohmann::json status = {{"missing", missing}, {"stale", stale}};
  if (!missing.empty()) {  // nothing is published until every agent has reported once
    status["status"] = "waiting";
    publishStatus(status);
    return;
  }
  // Any stale agent stops them all (docs/ros.md, "Faults": the others' plans
  // assume it follows its own from a known state).
  if (!stale.empty()) {
    const auto zero = [this] { publishZero(); };
    if (gate_.halt(zero))
      ROS_WARN("pilqr_ros: odometry of %s older than %.2f s: every robot commanded zero until it is back",
               names(freshness_.stale).c_str(), settings_.odom_timeout);
    else
      gate_.repeatZero(zero);
    status["status"] = "stopped";
    status["reason"] = "stale_odometry";
    publishStatus(status);
    return;
  }
  if (gate_.reopen()) ROS_INFO("pilqr_ros: odometry of every agent is fresh again: planning");

  measured_.copyInto(x_);
  try {
    if (settings_.initial_plan && !planner_.started()) planInitially(t);
    const Plan& plan = planner_.update(t, x_);
    // Dropped if the watchdog halted the gate while this replan ran.
    const bool sent = gate_.send([&] { publishPlan(plan); });
    status["status"] = !sent ? "stopped" : plan.replanned ? "planning" : "kept_previous_plan";
    if (!sent) status["reason"] = gate_.state() == CommandGate::State::kStopped ? "stop_signal" : "stale_odometry";
    status["solver_status"] = std::string(statusName(plan.status));
    status["solve_time_ms"] = plan.solve_time_ms;
    status["iterations"] = plan.iterations;
    status["replanned"] = plan.replanned;
    status["fallback"] = std::string(fallbackName(plan.fallback));  // none, previous_plan, braking
    // Over the broad phase's near pairs: the dense scan of every pair per
    // plan costs more than the replan itself at a few hundred agents.
    status["plan_min_distance"] = minPairDistanceCulled(planner_.game(), plan.states);
    if (planner_.estimator()) status["estimation"] = estimationStatus(plan);
  } catch (const std::exception& e) {
    gate_.halt([this] { publishZero(); });  // reopened at the next period with fresh odometry
    status["status"] = "error";
    status["error"] = e.what();
  }
  // One state as a one-step trajectory (minPairDistance reads the knots k < K).
  const double measured_min = minPairDistanceCulled(game_, std::vector<Vector>(2, x_));
  status["min_distance"] = std::isfinite(measured_min) ? nlohmann::json(measured_min) : nlohmann::json(nullptr);
  const double latency_ms = 1e3 * secondsBetween(begin, Clock::now());
  latency_.add(latency_ms);
  status["latency_ms"] = latency_ms;
  status["latency_p99_ms"] = latency_.p99();
  publishStatus(status);
}

void PlannerNode::publishPlan(const Plan& plan) {
  const ros::Time now = ros::Time::now();
  planner_.nextState(ahead_);  // cmd_vel and waypoint: the plan at t + 1/rate
  const int K = planner_.options().plan_horizon;
  const int k_next = std::min(K - 1, static_cast<int>(std::floor(planner_.period() / game_.dt + 1e-9)));
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    if (!agents_[i].commanded) continue;
    const Agent& agent = game_.agents[i];
    const int o = game_.stateOffset(static_cast<int>(i)), n = agent.dynamics->stateDim();
    const Twist command = commandFromPlan(agent, ahead_.segment(o, n), plan.control(game_, static_cast<int>(i), k_next));
    const bool ok = finite(command) && ahead_.segment(o, n).allFinite();
    agents_[i].cmd_vel.publish(ok ? twistMsg(command) : geometry_msgs::Twist());
    if (!ok) continue;

    geometry_msgs::PoseStamped waypoint;
    waypoint.header.stamp = now + ros::Duration(planner_.period());
    waypoint.header.frame_id = settings_.frame_id;
    waypoint.pose = poseMsg(poseFromState(agent, ahead_.segment(o, n)));
    agents_[i].waypoint.publish(waypoint);

    nav_msgs::Path path;
    path.header.stamp = now;
    path.header.frame_id = settings_.frame_id;
    for (int k = 0; k <= K; ++k) {
      geometry_msgs::PoseStamped p;
      p.header.stamp = now + ros::Duration(k * game_.dt);
      p.header.frame_id = settings_.frame_id;
      p.pose = poseMsg(poseFromState(agent, plan.state(game_, static_cast<int>(i), k)));
      path.poses.push_back(p);
    }
    agents_[i].plan.publish(path);
  }
}

}  // namespace pilqr::ros_adapter
