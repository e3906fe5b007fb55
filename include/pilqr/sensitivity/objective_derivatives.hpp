// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// First and exact second derivatives of one objective (the potential, or
// one agent's J_i) at every knot of a trajectory, in dense joint blocks:
// the proximity Hessian without its curvature floor, every term's exact
// Hessian (not the Gauss-Newton model). No dynamics curvature and no
// constraint terms: the KKT systems add those.
#include <vector>

#include "pilqr/game/objective.hpp"

namespace pilqr {

struct KnotDerivatives {
  Vector gx, gu;        // n, m (dt included)
  Matrix Hxx, Hux, Huu; // n x n, m x n, m x m
};

class ObjectiveDerivatives {
 public:
  ObjectiveDerivatives(const Game& game, Objective objective);  // `game` must outlive it
  ObjectiveDerivatives(Game&&, Objective) = delete;

  void evaluate(const Trajectory& t, bool hessians = true);
  // Stage k < K; terminal(): gx and Hxx of the terminal knot (gu, Huu empty).
  const KnotDerivatives& stage(int k) const { return stage_[k]; }
  const KnotDerivatives& terminal() const { return terminal_; }
  const Objective& objective() const { return evaluator_.objective(); }
  // The objective's value along t.
  double value(const Trajectory& t) const { return evaluator_.total(t.x, t.u); }

 private:
  const Game* game_;
  ObjectiveEvaluator evaluator_;
  StageDerivatives scratch_;
  std::vector<KnotDerivatives> stage_;
  KnotDerivatives terminal_;
};

}  // namespace pilqr
