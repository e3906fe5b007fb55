// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The lane term an imported road user gets (docs/commonroad.md, "The lane
// term's values"): its parameters chosen from the recorded state at t0 so
// that an agent nobody interacts with keeps doing what it does (the
// constant-velocity prediction, along its lane), and the equilibrium departs
// from that only where the others make it.
#include <Eigen/Core>
#include <vector>

namespace pilqr::commonroad_import {

struct LaneChoice {
  double nominal_speed = 0.0;  // m/s along the lane
  double offset = 0.0;         // m, left of the centre line positive
  double weight_lateral = 1.0, weight_heading = 4.0, weight_speed = 1.0;
};

// x0 = (px, py, heading, speed); centre = the route's centre line as the
// scenario's loader joins it (routeCentre). Without a usable centre line: the
// speed as nominal speed, offset 0.
LaneChoice laneChoiceFor(const std::vector<Eigen::Vector2d>& centre, const Eigen::Vector4d& x0);

// The centre lines of a route's lanes joined as the loader joins them (each
// joint the midpoint of the two ends), so the offset is measured from the
// line the lane term follows.
std::vector<Eigen::Vector2d> routeCentre(const std::vector<const std::vector<Eigen::Vector2d>*>& lanes);

}  // namespace pilqr::commonroad_import
