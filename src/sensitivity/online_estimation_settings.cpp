// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/sensitivity/online_estimation_settings.hpp"

#include <algorithm>
#include <stdexcept>

#include "pilqr/sensitivity/game_fit.hpp"
#include "pilqr/sensitivity/prior_width_flags.hpp"

namespace pilqr {

OnlineEstimationOptions onlineEstimationOptions(const Game& game, const OnlineEstimationSettings& settings,
                                                const SolverOptions& solver,
                                                const OnlineEstimationSettingNames& names) {
  OnlineEstimationOptions e;
  e.parameters = settings.estimate;
  e.window = settings.window;
  e.min_window = std::min(3, settings.window);
  e.solver = solver;
  e.observed_agents = settings.observed_agents;
  std::optional<ParameterSet> params;
  try {
    params.emplace(game, e.parameters);
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument(names.estimate + " " + error.what());
  }
  if (settings.prior == "none") {
    if (!settings.prior_widths.empty() || settings.noise)
      throw std::invalid_argument(names.prior_width + " and " + names.noise + " need a prior (not " + names.prior +
                                  " none)");
    e.prior.reset();
    return e;
  }
  try {
    e.prior->mean = onlinePriorMeanFromName(settings.prior);
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument(names.prior + ": " + error.what());
  }
  e.prior->width = defaultPriorWidths(game, *params);
  applyPriorWidthFlags(*params, settings.prior_widths, names.prior_width, names.estimate, e.prior->width);
  if (settings.noise) e.prior->noise = *settings.noise;
  return e;
}

}  // namespace pilqr
