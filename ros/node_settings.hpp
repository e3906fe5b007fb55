#pragma once
// pilqr_ros's settings: plain flags (--scenario FILE --rate 20 ...) first,
// then the node's private parameters (_scenario:=FILE _rate:=20.0 ...) for
// what the flags left unset, then the defaults. Bad values end the process
// with exit code 2 and a usage line.
#include <optional>
#include <string>

namespace pilqr::ros_adapter {

struct Settings {
  std::string scenario;
  double rate = 20.0;
  std::optional<int> plan_horizon;
  double odom_timeout = 0.5;
  std::string frame_id = "world";
};

// After ros::init. Reads parameters without waiting for a master, so flags,
// help and bad values answer at once.
Settings readSettings(int argc, char** argv);

}  // namespace pilqr::ros_adapter
