// SPDX-License-Identifier: BSD-3-Clause
#include "commonroad_edge_window.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pilqr::commonroad_import {

std::vector<Eigen::Vector2d> edgeWindow(const std::vector<Eigen::Vector2d>& edge, const Eigen::Vector2d& start,
                                        double behind, double ahead) {
  if (edge.size() < 3) return edge;
  // Arc length of every vertex, and of the closest point of the raw polyline to the start.
  std::vector<double> s(edge.size(), 0.0);
  double best = std::numeric_limits<double>::infinity(), s_start = 0.0;
  for (std::size_t i = 0; i + 1 < edge.size(); ++i) {
    const Eigen::Vector2d d = edge[i + 1] - edge[i];
    const double length = d.norm();
    s[i + 1] = s[i] + length;
    const double t = length > 0.0 ? std::clamp((start - edge[i]).dot(d) / (length * length), 0.0, 1.0) : 0.0;
    if (const double dist = (edge[i] + t * d - start).norm(); dist < best) best = dist, s_start = s[i] + t * length;
  }
  std::size_t first = 0, last = edge.size() - 1;
  while (first + 1 < edge.size() && s[first + 1] <= s_start - behind) ++first;
  while (last > 0 && s[last - 1] >= s_start + ahead) --last;
  if (last < first + 1) return edge;  // cannot happen for behind, ahead >= 0; kept whole rather than cut wrong
  return {edge.begin() + static_cast<std::ptrdiff_t>(first), edge.begin() + static_cast<std::ptrdiff_t>(last) + 1};
}

}  // namespace pilqr::commonroad_import
