<?xml version="1.0"?>
<!-- SPDX-License-Identifier: BSD-3-Clause -->
<!-- The pilqr ROS 1 package, so that roslaunch finds the node (pkg="pilqr"
     type="pilqr_ros"). The node is built by pilqr's own CMake, not catkin:
     build/ros_package/pilqr holds this file, launch/ and the node (docs/ros.md). -->
<package format="2">
  <name>pilqr</name>
  <version>0.1.0</version>
  <description>Game-theoretic multi-agent trajectory planning (Potential iLQR): a ROS 1 node over pilqr::Planner,
    odometry in; plans, velocity commands, waypoints and a JSON status out.</description>
  <maintainer email="maintainers@pilqr.example.org">pilqr developers</maintainer>
  <license>BSD-3-Clause</license>
  <depend>roscpp</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
</package>
