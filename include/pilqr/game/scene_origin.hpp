// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Where a scenario came from, when it is a recorded scene: the scenario's
// optional `commonroad:` block (written by `pilqr import commonroad`, format in
// docs/commonroad.md), which every result of the game carries, so that an
// evaluation or an export knows the recording's step t0, the planning problem
// and the vehicles' sizes without being told again.
#include <optional>
#include <string>
#include <vector>

namespace pilqr {

struct SceneOriginAgent {
  std::string name;                     // the scenario agent's name
  std::optional<int> obstacle_id;       // the CommonRoad obstacle it stands for
  std::optional<int> planning_problem;  // the planning problem whose initial state it starts from (the ego)
  std::string type;                     // the obstacle's type (car, truck, ...); empty when not said
  std::optional<double> length, width;  // m: its rectangle
};

struct SceneOrigin {
  std::string benchmark_id;             // the CommonRoad scenario id
  std::string file, version;            // the XML imported and its format version (2018b, 2020a); may be empty
  std::string others;                   // "interactive" or "recorded"; may be empty
  std::optional<int> planning_problem;  // id
  int t0 = 0;                           // the recording's step of knot 0
  double t0_s = 0.0;                    // the same in s: t0 times dt
  double dt = 0.0;                      // the recording's time step, s
  std::vector<SceneOriginAgent> agents;
};

}  // namespace pilqr
