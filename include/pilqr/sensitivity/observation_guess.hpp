// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Controls whose trajectory passes through the observations, for starting a
// fit's solves on the observed equilibrium's branch: a game has several
// equilibria (who passes first), and a fit that starts on another branch
// follows it to a local minimum of the observation error.
//   min_u 1/2 sum (S x_k(u) - y)^2 + 1/2 eps ||u - u_prior||^2
// by Gauss-Newton, each step one Riccati solve (RiccatiLq); agents or knots
// not observed stay near the prior controls. Observations between knots count
// at the nearest knot. Controls stay within the agents' bounds (projected
// steps): a reconstruction clamped afterwards would drift away from the
// observations, and the inverse-KKT start read wrong conditions off it.
#include <vector>

#include "pilqr/sensitivity/observations.hpp"

namespace pilqr {

std::vector<Vector> controlsThroughObservations(const Game& game, const ObservationSet& obs,
                                                const std::vector<Vector>& prior, double regularization = 1e-2,
                                                int iterations = 8);

}  // namespace pilqr
