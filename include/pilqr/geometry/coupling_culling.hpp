// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Which couplings can be active along one trajectory, for the game solvers
// that evaluate each agent's own pairs (iLQGames): coupling c is kept at knot
// k when its agents are within d_prox_c + margin there. A pair cost and its
// derivatives are exactly zero beyond d_prox, so evaluating only the kept
// couplings changes no value, gradient or Hessian.
//
// Unlike findInteractingPairs (broad_phase.hpp), whose grid buffers grow with
// the layout, this is allocation-free once constructed: swept xy boxes over
// the knots (O(N K)), one box test per coupling (O(1) each: a few thousand
// for the N <= 100 games an O(N^3) game solver handles), then the knot-by-knot
// distance only for the couplings whose boxes overlap.
#include <vector>

#include "pilqr/game/game.hpp"

namespace pilqr {

class CouplingCuller {
 public:
  explicit CouplingCuller(const Game& game, double margin = 0.0);  // `game` must outlive the culler
  explicit CouplingCuller(Game&&, double = 0.0) = delete;

  // Sweeps the boxes of the knots x[0..knots-1] (the knots with a stage cost).
  void sweep(const std::vector<Vector>& x, int knots);
  // Whether coupling c's swept boxes overlap (a necessary condition for any
  // knot within d_prox + margin). After sweep().
  bool boxesOverlap(int c) const;
  // Whether coupling c is within d_prox + margin at knot x (a hair of slack
  // for rounding, so no active pair is ever culled; non-finite distances are kept).
  bool near(int c, const ConstVectorRef& x) const;
  double margin() const { return margin_; }

 private:
  const Game* game_;
  double margin_;
  std::vector<int> x_offset_;
  std::vector<double> limit_squared_;  // per coupling
  std::vector<double> box_;            // 4 per agent: xmin, ymin, xmax, ymax
};

}  // namespace pilqr
