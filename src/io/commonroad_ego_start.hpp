// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Where the ego is at t0 when its planning problem starts earlier. Imported at
// a later step, the recorded road users are where they were at t0 while the
// planning problem's initial state is where the ego was at its own step: left
// there, the ego stands in a place the traffic has long driven on (on the ZAM
// tutorial road at t0 = 5, car_42 cuts into the lane 2 m behind it and no plan
// avoids it). The ego is moved on at its initial speed along its lane
// instead, keeping its lateral offset from the centre line and its heading
// relative to the lane: the place constant velocity along the lane predicts.
#include <Eigen/Core>
#include <vector>

namespace pilqr::commonroad_import {

// pose = (x, y, heading); centre = the lane's centre line (>= 2 points, in the
// driving direction). The pose `distance` m further along the centre line
// (beyond its end: along its last segment).
Eigen::Vector3d alongCentre(const std::vector<Eigen::Vector2d>& centre, const Eigen::Vector3d& pose, double distance);

}  // namespace pilqr::commonroad_import
