// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// A CommonRoad scene as a pilqr scenario (`pilqr import commonroad`,
// docs/commonroad.md "Importing a scene"): the lanelets become the map's
// lanes; every dynamic obstacle recorded at step t0 (within `radius` of the
// ego) an agent named `<type>_<id>` (unicycle, x0 = recorded px, py,
// orientation, speed) with a route from the lanelet it is in along its
// straightest successors, a lane term at its recorded speed, the soft road
// term on its rectangle and soft acceleration limits, and a hard road
// constraint over the drivable area along its route (the outermost
// same-direction neighbours' bounds; the margin its start allows, none for a
// start across an edge, with a warning); footprint proximity
// couplings between the pairs that can meet within the horizon; the planning
// problem's initial state the agent `ego` with a route to its goal. With
// `others_recorded` the recorded road users stay as they were recorded
// (moving_obstacle terms of the ego, which is then the only agent).
//
// The output is YAML text of an ordinary scenario; InputError for a scene it
// cannot import (no planning problem of the given id, a step t0 nobody is
// recorded at).
#include <optional>
#include <string>
#include <vector>

#include "pilqr/io/commonroad.hpp"

namespace pilqr {

struct CommonRoadImportOptions {
  double horizon_s = 3.0;
  int t0 = 0;
  std::optional<double> radius;          // m around the ego; none: everyone
  std::optional<int> planning_problem;   // id; none: the first (no ego when the file has none)
  bool others_recorded = false;
  // A road user whose t0 state does not tell whether it keeps its lane (docs/commonroad.md, "Undecided") goes on
  // along its own heading; false: it is held in its lane like the others (pilqr import --undecided lane: for a
  // fit of the lane term's parameters to what it did, as scripts/fit_commonroad.py imports its observations).
  bool undecided_follow_heading = true;
};

struct CommonRoadImport {
  std::string yaml;
  int agents = 0, couplings = 0, recorded_obstacles = 0;
  std::vector<std::string> warnings;
};

CommonRoadImport importCommonRoad(const CommonRoadScenario& scenario, const CommonRoadImportOptions& options);

}  // namespace pilqr
