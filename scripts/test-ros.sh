#!/usr/bin/env bash
# The ROS 1 node's integration test (tests/ros/): a real rosmaster on a free
# loopback port, build/pilqr_ros and an independent kinematic plant. Serial by
# design (real time); every process it starts is stopped by it. Skipped when
# the node was not built (ROS 1 not installed).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x build/pilqr_ros ]; then
  echo "test-ros: build/pilqr_ros not built (Debian's ROS 1 packages missing): skipped"
  exit 0
fi
export ROS_IP=127.0.0.1
timeout 300 /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/ros/test_ros_node.py
