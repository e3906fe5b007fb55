// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The lane term an imported road user gets (docs/commonroad.md, "The lane
// term's values" and "Lane changes, detours and the ego's start"): its
// parameters chosen from the recorded state at t0 so that an agent nobody
// interacts with keeps doing what it does (the constant-velocity prediction,
// along its lane), and the equilibrium departs from that only where the
// others make it.
#include <Eigen/Core>
#include <numbers>
#include <vector>

namespace pilqr::commonroad_import {

// Why a road user's route starts in the lane it does (docs/commonroad.md, "Lane changes, detours and the ego's
// start").
enum class LaneIntent {
  kKeep,      // the lane it is in
  kChanging,  // the neighbour its t0 lateral speed carries it into (laneChangeFrom)
  kDetour,    // the neighbour it leaves its blocked lane to (detourSide)
  kUndecided, // its own, but its t0 state does not say whether it keeps it (laneUndecided, a fork)
};

// The lane term's weights of a car changing lanes: no pull to a centre line, so that the lane change is its own
// lateral motion (any pull there slowed it where NGSIM's cars go on), and a heading weight that turns it along
// the new lane, so that it does not drive on across it at its t0 heading (docs/commonroad.md measures both).
constexpr double kChangingWeightLateral = 0.0, kChangingWeightHeading = 2.0;

// The lane term's weights of a road user whose t0 state does not tell whether it keeps its lane: no pull to the
// centre line nor to the lane's heading, so that it goes on along its own heading (the constant-velocity
// prediction the equilibrium is measured against), at its speed along the lane.
constexpr double kUndecidedWeightLateral = 0.0, kUndecidedWeightHeading = 0.0;

struct LaneChoice {
  double nominal_speed = 0.0;  // m/s along the lane
  double offset = 0.0;         // m, left of the centre line positive
  double weight_lateral = 1.0, weight_heading = 4.0, weight_speed = 1.0;
};

// x0 = (px, py, heading, speed); centre = the route's centre line as the
// scenario's loader joins it (routeCentre). Keeping its lane: its t0 offset
// and speed along the lane, so that alone it goes on as it does. Changing
// lanes: its speed along the new lane and a pull to its heading only
// (kChangingWeightLateral, kChangingWeightHeading), so that its t0 lateral
// motion carries it over and the new lane then turns it along. Detouring:
// the new lane's centre line. Undecided: its speed along the lane only
// (kUndecidedWeightLateral, kUndecidedWeightHeading). Without a usable
// centre line: the speed as nominal speed, offset 0.
LaneChoice laneChoiceFor(const std::vector<Eigen::Vector2d>& centre, const Eigen::Vector4d& x0,
                         LaneIntent intent = LaneIntent::kKeep);

// The centre lines of a route's lanes joined as the loader joins them (each
// joint the midpoint of the two ends), so the offset is measured from the
// line the lane term follows.
std::vector<Eigen::Vector2d> routeCentre(const std::vector<const std::vector<Eigen::Vector2d>*>& lanes);

// Where a road user is across its lane at t0: the room to each of its lane's lines (m from its centre point,
// > 0 inside) and its lateral speed (m/s, left positive). `observed`: the lateral speed is the change of its
// offset over the recorded states before t0 (lateralSpeedObserved); else v sin(heading - lane heading) of the
// one state at t0.
struct LateralState {
  double to_left = 0.0, to_right = 0.0;
  double lateral_speed = 0.0;
  bool observed = false;
};

enum class LaneChange { kNone, kLeft, kRight };

// NGSIM's recorded headings scatter by 3-5 degrees about the direction the positions move in, so a car that keeps
// its lane can point at its line 1.4-2.3 s ahead, while its positions over the last half second reach the line
// later, and those of a car changing lanes sooner. With the positions: a crossing within 1.5 s. With the heading
// alone (a scene's first step): only a clear signal, a lateral speed of at least 0.5 m/s that crosses within 1 s.
constexpr double kLaneChangeLookaheadS = 1.5;
constexpr double kHeadingOnlyLookaheadS = 1.0, kHeadingOnlyMinLateralSpeed = 0.5;
constexpr double kLateralSpeedWindowS = 0.5;  // s of recorded states before t0 the lateral speed is taken over

// The lateral speed from the offsets (m, left positive) at a state `elapsed_s` before t0 and at t0.
double lateralSpeedObserved(double offset_before, double offset_t0, double elapsed_s);

// The neighbour lane a road user is moving into: its lateral speed carries its centre over a line soon enough
// (the constants above, by at_t0.observed) into a neighbour of the same direction (has_left / has_right); else
// none.
LaneChange laneChangeFrom(const LateralState& at_t0, bool has_left, bool has_right);

// At a scene's first step a heading that carries a road user over its lane's line within 3 s, but is no
// clear signal (laneChangeFrom), fits a car that keeps its lane and one that leaves it alike: on US-101 at t0 = 0,
// car_363 (0.61 m/s sideways, its line 1.8 s ahead) keeps its lane and car_394 (0.54 m/s, 2.2 s) changes lanes.
// Such a road user is undecided: lateral speeds below kUndecidedMinLateralSpeed are NGSIM's heading scatter about
// the lane's own heading. With the positions before t0 the lateral speed is steady enough to decide, and this rule
// does not apply.
constexpr double kUndecidedLookaheadS = 3.0, kUndecidedMinLateralSpeed = 0.3;
bool laneUndecided(const LateralState& at_t0, bool has_left, bool has_right);

// A road user inside two overlapping lanelets (a fork whose branches have not parted yet) whose heading is as
// close to the one as to the other, within this: its heading cannot tell which it follows, and it is undecided.
// FRA Anglet's car_313, 1.4 m past a fork, points 1.08 degrees from the straight lanelet and 1.09 from the left
// turn, and turns left.
constexpr double kAlikeMisalignmentRad = std::numbers::pi / 180.0;  // 1 degree

// The side a road user whose lane is blocked ahead (a parked car) leaves it to: the free neighbour its lateral
// speed points to, else the right one where it is free (drivers keep right), else the left, else none.
LaneChange detourSide(double lateral_speed, bool left_free, bool right_free);

}  // namespace pilqr::commonroad_import
