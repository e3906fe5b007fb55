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

// Why a road user's route starts in the lane it does (docs/commonroad.md, "Lane changes, detours and the ego's
// start").
enum class LaneIntent {
  kKeep,      // the lane it is in
  kChanging,  // the neighbour its t0 lateral speed carries it into (laneChangeFrom)
  kDetour,    // the neighbour it leaves its blocked lane to (detourSide)
};

struct LaneChoice {
  double nominal_speed = 0.0;  // m/s along the lane
  double offset = 0.0;         // m, left of the centre line positive
  double weight_lateral = 1.0, weight_heading = 4.0, weight_speed = 1.0;
};

// x0 = (px, py, heading, speed); centre = the route's centre line as the
// scenario's loader joins it (routeCentre). Keeping its lane: its t0 offset
// and speed along the lane, so that alone it goes on as it does. Changing
// lanes: its speed along the new lane, no lateral or heading weight (its
// lateral motion is its t0 one, as constant velocity has it; the road keeps it
// on the road). Detouring: the new lane's centre line. Without a usable centre
// line: the speed as nominal speed, offset 0.
LaneChoice laneChoiceFor(const std::vector<Eigen::Vector2d>& centre, const Eigen::Vector4d& x0,
                         LaneIntent intent = LaneIntent::kKeep);

// The centre lines of a route's lanes joined as the loader joins them (each
// joint the midpoint of the two ends), so the offset is measured from the
// line the lane term follows.
std::vector<Eigen::Vector2d> routeCentre(const std::vector<const std::vector<Eigen::Vector2d>*>& lanes);

// Where a road user is across its lane at t0: the room to each of its lane's lines (m from its centre point,
// > 0 inside) and its lateral speed (m/s, left positive: v sin(heading - lane heading)).
struct LateralState {
  double to_left = 0.0, to_right = 0.0;
  double lateral_speed = 0.0;
};

enum class LaneChange { kNone, kLeft, kRight };

// s: how soon the centre must cross a line at its t0 lateral speed for a lane change. NGSIM's headings scatter by
// 3-5 degrees: cars that keep their lane cross within 1.4-2.3 s at their t0 heading (US-101: car_405 at t0 = 5,
// car_363 at 0, car_408 at 10), the one in a lane change within 0.2-0.6 s (car_394 at t0 = 5 and 15).
constexpr double kLaneChangeLookaheadS = 1.5;

// The neighbour lane a road user is moving into: its t0 lateral speed carries its centre over a line within
// `lookahead_s` into a neighbour of the same direction (has_left / has_right); else none.
LaneChange laneChangeFrom(const LateralState& at_t0, double lookahead_s, bool has_left, bool has_right);

// The side a road user whose lane is blocked ahead (a parked car) leaves it to: the free neighbour its lateral
// speed points to, else the right one where it is free (drivers keep right), else the left, else none.
LaneChange detourSide(double lateral_speed, bool left_free, bool right_free);

}  // namespace pilqr::commonroad_import
