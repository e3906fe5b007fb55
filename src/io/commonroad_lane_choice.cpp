// SPDX-License-Identifier: BSD-3-Clause
#include "commonroad_lane_choice.hpp"

#include <cmath>
#include <stdexcept>

#include "pilqr/shapes/polyline.hpp"

namespace pilqr::commonroad_import {

std::vector<Eigen::Vector2d> routeCentre(const std::vector<const std::vector<Eigen::Vector2d>*>& lanes) {
  constexpr double kSamePoint = 1e-3;  // the loader's
  std::vector<Eigen::Vector2d> out;
  for (const auto* lane : lanes) {
    std::size_t first = 0;
    if (!out.empty() && !lane->empty()) {
      out.back() = 0.5 * (out.back() + lane->front());
      first = 1;
    }
    for (std::size_t i = first; i < lane->size(); ++i)
      if (out.empty() || (out.back() - (*lane)[i]).norm() >= kSamePoint) out.push_back((*lane)[i]);
  }
  return out;
}

double lateralSpeedObserved(double offset_before, double offset_t0, double elapsed_s) {
  return elapsed_s > 0.0 ? (offset_t0 - offset_before) / elapsed_s : 0.0;
}

LaneChange laneChangeFrom(const LateralState& at_t0, bool has_left, bool has_right) {
  const double v = at_t0.lateral_speed;
  const double lookahead = at_t0.observed ? kLaneChangeLookaheadS : kHeadingOnlyLookaheadS;
  if (!at_t0.observed && std::abs(v) < kHeadingOnlyMinLateralSpeed) return LaneChange::kNone;
  if (v > 0.0 && has_left && at_t0.to_left < v * lookahead) return LaneChange::kLeft;
  if (v < 0.0 && has_right && at_t0.to_right < -v * lookahead) return LaneChange::kRight;
  return LaneChange::kNone;
}

bool laneUndecided(const LateralState& at_t0, bool has_left, bool has_right) {
  const double v = at_t0.lateral_speed;
  if (at_t0.observed || std::abs(v) < kUndecidedMinLateralSpeed) return false;
  if (v > 0.0) return has_left && at_t0.to_left < v * kUndecidedLookaheadS;
  return has_right && at_t0.to_right < -v * kUndecidedLookaheadS;
}

LaneChange detourSide(double lateral_speed, bool left_free, bool right_free) {
  if (lateral_speed > 0.0 && left_free) return LaneChange::kLeft;
  if (lateral_speed < 0.0 && right_free) return LaneChange::kRight;
  if (right_free) return LaneChange::kRight;
  return left_free ? LaneChange::kLeft : LaneChange::kNone;
}

LaneChoice laneChoiceFor(const std::vector<Eigen::Vector2d>& centre, const Eigen::Vector4d& x0, LaneIntent intent) {
  LaneChoice c;
  if (intent == LaneIntent::kChanging) {
    c.weight_lateral = kChangingWeightLateral;
    c.weight_heading = kChangingWeightHeading;
  } else if (intent == LaneIntent::kUndecided) {
    c.weight_lateral = kUndecidedWeightLateral;
    c.weight_heading = kUndecidedWeightHeading;
  }
  c.nominal_speed = x0(3);
  try {
    // The lane term's own curve (the same smoothing), so that its lateral residual is 0 at the start.
    const PolylineProjection p = Polyline(centre).project(x0.head<2>());
    // Drivers do not sit on the centre line: pulling them there moved every one of them sideways.
    c.offset = intent == LaneIntent::kKeep || intent == LaneIntent::kUndecided ? p.lateral : 0.0;
    // The lane term weighs the speed along the lane, v cos(heading error): its t0 value, not v, is what the
    // driver keeps (else a car at an angle to its lane speeds up).
    c.nominal_speed = x0(3) * std::cos(x0(2) - p.heading);
  } catch (const std::invalid_argument&) {
    // A centre line the loader refuses too: the import fails there with the loader's message.
  }
  return c;
}

}  // namespace pilqr::commonroad_import
