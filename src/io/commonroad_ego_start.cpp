// SPDX-License-Identifier: BSD-3-Clause
#include "commonroad_ego_start.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace pilqr::commonroad_import {

Eigen::Vector3d alongCentre(const std::vector<Eigen::Vector2d>& centre, const Eigen::Vector3d& pose, double distance) {
  const Eigen::Vector2d p = pose.head<2>();
  // The closest point of the centre line: its segment, the arc length there and the signed offset (left positive).
  std::size_t segment = 0;
  double best = std::numeric_limits<double>::infinity(), s_start = 0.0, offset = 0.0, s = 0.0;
  for (std::size_t i = 0; i + 1 < centre.size(); ++i) {
    const Eigen::Vector2d d = centre[i + 1] - centre[i];
    const double length = d.norm();
    if (length <= 0.0) continue;
    const double t = std::clamp((p - centre[i]).dot(d) / (length * length), 0.0, 1.0);
    if (const double dist = (centre[i] + t * d - p).norm(); dist < best) {
      best = dist, segment = i, s_start = s + t * length;
      offset = (d.x() * (p - centre[i]).y() - d.y() * (p - centre[i]).x()) / length;
    }
    s += length;
  }
  const auto headingOf = [&](std::size_t i) {
    const Eigen::Vector2d d = centre[i + 1] - centre[i];
    return std::atan2(d.y(), d.x());
  };
  const double relative = std::remainder(pose.z() - headingOf(segment), 2.0 * std::numbers::pi);
  // Walk to s_start + distance.
  double target = s_start + distance, at = 0.0;
  std::size_t i = 0;
  for (; i + 2 < centre.size(); ++i) {
    const double length = (centre[i + 1] - centre[i]).norm();
    if (at + length >= target) break;
    at += length;
  }
  const Eigen::Vector2d d = centre[i + 1] - centre[i];
  const double length = d.norm();
  const Eigen::Vector2d along = length > 0.0 ? Eigen::Vector2d(d / length) : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d point = centre[i] + (target - at) * along + offset * Eigen::Vector2d(-along.y(), along.x());
  return {point.x(), point.y(), headingOf(i) + relative};
}

}  // namespace pilqr::commonroad_import
