// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Online estimation's options from a front end's settings (`pilqr mpc
// --estimate ...`, pilqr_ros's estimate parameters): one reading, so that
// every front end builds and checks them alike. Errors
// (std::invalid_argument) name each setting as the front end calls it.
#include <optional>
#include <string>
#include <vector>

#include "pilqr/sensitivity/online_estimator.hpp"

namespace pilqr {

struct OnlineEstimationSettings {
  std::vector<std::string> estimate;      // parameter paths
  std::vector<int> observed_agents;       // the front end resolves its agents' names
  int window = 10;
  std::string prior = "scenario";         // the prior's mean: scenario, previous; or none
  std::vector<std::string> prior_widths;  // PATH=W[,W...] (prior_width_flags.hpp)
  std::optional<double> noise;            // the residuals' deviation the prior is weighed against
};

// What a front end calls each setting, for its errors.
struct OnlineEstimationSettingNames {
  std::string estimate = "--estimate", prior = "--estimate-prior", prior_width = "--estimate-prior-width",
              noise = "--estimate-noise";
};

OnlineEstimationOptions onlineEstimationOptions(const Game& game, const OnlineEstimationSettings& settings,
                                                const SolverOptions& solver,
                                                const OnlineEstimationSettingNames& names = {});

}  // namespace pilqr
