// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The piece of a road edge an imported agent can reach within the horizon.
// A route's drivable edges run the whole length of its lanelets (US-101's:
// 175 m and more, a hundred vertices), while a car covers 30-40 m in 3 s; the
// road term and the road constraint project every footprint circle onto the
// edge at every knot, and the constraint searches the whole edge. Cut to the
// vertices around the agent's reach, the edges the agent can meet are the
// same segments (whole vertices are kept, so the smoothed curve between them
// is unchanged), and the scenario file is a fraction of the size.
#include <Eigen/Core>
#include <vector>

namespace pilqr::commonroad_import {

// The vertices of `edge` from the last one at least `behind` m of arc length
// before the point of the edge closest to `start` to the first one at least
// `ahead` m after it (the whole edge where it is shorter; at least 2 points).
std::vector<Eigen::Vector2d> edgeWindow(const std::vector<Eigen::Vector2d>& edge, const Eigen::Vector2d& start,
                                        double behind, double ahead);

}  // namespace pilqr::commonroad_import
