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

LaneChoice laneChoiceFor(const std::vector<Eigen::Vector2d>& centre, const Eigen::Vector4d& x0) {
  LaneChoice c;
  c.nominal_speed = x0(3);
  try {
    // The lane term's own curve (the same smoothing), so that its lateral residual is 0 at the start.
    const PolylineProjection p = Polyline(centre).project(x0.head<2>());
    // Drivers do not sit on the centre line: pulling them there moved every one of them sideways.
    c.offset = p.lateral;
    // The lane term weighs the speed along the lane, v cos(heading error): its t0 value, not v, is what the
    // driver keeps (else a car at an angle to its lane speeds up).
    c.nominal_speed = x0(3) * std::cos(x0(2) - p.heading);
  } catch (const std::invalid_argument&) {
    // A centre line the loader refuses too: the import fails there with the loader's message.
  }
  return c;
}

}  // namespace pilqr::commonroad_import
