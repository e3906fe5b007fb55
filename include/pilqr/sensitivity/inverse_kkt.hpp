// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The inverse-KKT start of a fit: the parameters that make an observed
// trajectory closest to stationary. With every agent's whole state observed
// at every knot, the controls follow from the dynamics (Gauss-Newton per
// step), the costates from the adjoint recursion, and what remains of the
// first-order conditions, the gradient of each objective with respect to its
// own controls, is affine in each tracking and weight parameter: one linear
// least-squares solve (a few Gauss-Newton rounds where a goal and its
// weight are both fitted, whose product enters). Columns are scaled by
// max(1, |theta_j|), and the minimum-norm solution of the truncated SVD
// (singular values below 1e-9 of the largest left out) is the
// normalization: directions the conditions do not see, among them the
// scale of an objective whose every weight is fitted, keep the scenario's values.
//
// Control bounds: a control at its bound meets its condition with a
// multiplier that is not observed, so its rows are left out (the others hold
// with equality). State bounds and hard constraints: the rows active along
// the trajectory (within 1e-3 of zero, or violated; 5e-2 along a
// reconstruction) add their multipliers mu >= 0 to the unknowns, each one's
// column its gradient carried back through the adjoint, and the least squares
// is solved for theta and mu together (partly_nonnegative_least_squares.hpp).
//
// With partial observations (some agents, some knots, positions only), and
// `prior_controls` given (the scenario's equilibrium), the trajectory is
// first reconstructed: the controls that pass closest to the observations
// (controlsThroughObservations), the agents not observed near their prior
// controls; then only the observed agents' conditions are matched. A start,
// not an estimate: its error is that of the reconstruction.
#include <string>

#include "pilqr/sensitivity/observations.hpp"
#include "pilqr/sensitivity/parameter_set.hpp"

namespace pilqr {

struct InverseKktResult {
  bool applicable = false;
  bool reconstructed = false;  // from a reconstructed trajectory (partial observations)
  std::string why_not;       // when not applicable
  Vector theta;              // the start (the scenario's values when not applicable)
  double residual_initial = 0.0;  // ||first-order conditions|| at the scenario's values (best multipliers)
  double residual = 0.0;          // ... at theta
  int rank = 0;              // directions of theta the conditions determine
  int active_rows = 0;       // constraint rows (row, knot) whose multipliers were unknowns
  Trajectory trajectory;     // the observed states with the recovered controls
  // The observation residual (rms) of that trajectory: 0 for complete observations; for a reconstruction,
  // how near a trajectory under the dynamics passes to the observations (about their noise).
  double reconstruction_rms = 0.0;
};

InverseKktResult inverseKktStart(const Game& game, const ObservationSet& obs, const ParameterSet& params,
                                 bool open_loop_game = false, const std::vector<Vector>& prior_controls = {},
                                 int rounds = 3);

}  // namespace pilqr
