#include "node_settings.hpp"

#include <ros/param.h>

#include <cmath>
#include <cstdlib>
#include <iostream>

namespace pilqr::ros_adapter {
namespace {

[[noreturn]] void usage(const std::string& message, int code = 2) {
  (code == 0 ? std::cout : std::cerr) << "pilqr_ros: " << message << "\n"
            << "usage: pilqr_ros _scenario:=FILE [_rate:=20.0] [_plan_horizon:=N] [_odom_timeout:=0.5] "
               "[_frame_id:=world]\n"
            << "   or: pilqr_ros --scenario FILE [--rate 20] [--plan-horizon N] [--odom-timeout 0.5] "
               "[--frame-id world]\n";
  std::exit(code);
}

double number(const std::string& flag, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  usage(flag + " needs a number, got '" + text + "'");
}

}  // namespace

Settings readSettings(int argc, char** argv) {
  Settings s;
  std::optional<double> rate, timeout;
  std::optional<std::string> frame;
  for (int a = 1; a < argc; ++a) {
    const std::string flag = argv[a];
    if (flag == "-h" || flag == "--help") usage("ROS 1 node over pilqr::Planner (docs/ros.md)", 0);
    if (a + 1 >= argc) usage("unknown or incomplete argument '" + flag + "'");
    const std::string value = argv[++a];
    if (flag == "--scenario") s.scenario = value;
    else if (flag == "--rate") rate = number(flag, value);
    else if (flag == "--plan-horizon" || flag == "--plan_horizon") s.plan_horizon = static_cast<int>(number(flag, value));
    else if (flag == "--odom-timeout" || flag == "--odom_timeout") timeout = number(flag, value);
    else if (flag == "--frame-id" || flag == "--frame_id") frame = value;
    else usage("unknown argument '" + flag + "'");
  }
  if (s.scenario.empty()) ros::param::get("~scenario", s.scenario);
  if (s.scenario.empty()) usage("no scenario: give _scenario:=FILE or --scenario FILE");
  double d = 0.0;
  int i = 0;
  std::string text;
  s.rate = rate ? *rate : (ros::param::get("~rate", d) ? d : s.rate);
  s.odom_timeout = timeout ? *timeout : (ros::param::get("~odom_timeout", d) ? d : s.odom_timeout);
  if (!s.plan_horizon && ros::param::get("~plan_horizon", i)) s.plan_horizon = i;
  s.frame_id = frame ? *frame : (ros::param::get("~frame_id", text) ? text : s.frame_id);
  if (!(s.rate > 0.0) || !std::isfinite(s.rate)) usage("rate must be positive");
  if (!(s.odom_timeout > 0.0)) usage("odom_timeout must be positive");
  if (s.plan_horizon && *s.plan_horizon <= 0) usage("plan_horizon must be a positive number of steps");
  return s;
}

}  // namespace pilqr::ros_adapter
