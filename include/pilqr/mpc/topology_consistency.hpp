// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Keeps a Planner's plans in one topology class across replans
// (docs/equilibria.md, "Receding horizon"). After the warm-started replan,
// it classifies the plan (who passes whom first, on which side) against the
// classes committed to so far (TopologyMemory), and, with alternatives > 0,
// also solves the plan game from starts guided into other classes: the kept
// class (when the warm replan slid out of it) and the nearest others. The
// plan in use stays in the kept class unless another class's plan has a
// potential lower by switch_margin * max(1, |P|): hysteresis, so that noise
// never flips "I go first" to "you go first" and back. Safety comes first:
// a plan passing a pair inside its reach gives way to one that keeps a berth
// wider by safety_margin of the reach. Every plan's switches
// (pairs whose decided turn flips) are counted, with or without alternatives.
//
// Not allocation-free: classifying and the alternative solves allocate.
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "pilqr/equilibria/topology_memory.hpp"
#include "pilqr/equilibria/topology_seeds.hpp"
#include "pilqr/game/game.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/geometry/broad_phase.hpp"
#include "pilqr/solver/solver_types.hpp"

namespace pilqr {

class PotentialIlqr;
class ConstrainedPotentialIlqr;
class GuidedStartSolver;

struct TopologyConsistencyOptions {
  int alternatives = 0;         // other classes solved per replan (0: only count switches)
  int first_alternatives = 16;  // ... while nothing is committed yet (the first replans)
  double switch_margin = 0.05;  // relative potential improvement that justifies a switch
  // A plan that brings a pair closer than its reach (d_prox, hard distance) gives way to one whose closest pass,
  // as a fraction of the reach, is larger by this much, whatever the classes and the potentials.
  double safety_margin = 0.25;
  double forget_after = 2.0;    // s: a pair not decided for longer is forgotten
  // A plan is short: a pass is decided on a clear rotation.
  TopologyOptions topology = {1.25, 0.25, 0.5};
  GuideOptions guide = {1.5, 1000.0, 2};
  int guide_iterations = 2;
};

class TopologyConsistency {
 public:
  // `plan_game`: the Planner's game (its horizon is the plan's); kept by reference.
  // `plan_game` must outlive the tracker (it is kept by reference).
  TopologyConsistency(const Game& plan_game, const SolverOptions& solver, const TopologyConsistencyOptions& options);
  TopologyConsistency(Game&&, const SolverOptions&, const TopologyConsistencyOptions&) = delete;
  ~TopologyConsistency();

  // The plan to use after the warm replan `warm` (a usable solve, or null
  // when it failed) from x0 at time t: `warm` itself, or an alternative's
  // solve (then returned, owned by this object until the next call).
  // `warm_potential` is the potential of `warm`. `deadline` (absolute,
  // deadline.hpp; the solver options' own deadline and stop request count
  // too) is the replan's: no alternative starts once it has passed, and the
  // alternatives' solves stop at it (a solve cut short is not used).
  const SolveResult* choose(double t, const Vector& x0, const SolveResult* warm, double warm_potential,
                            double deadline = std::numeric_limits<double>::infinity());
  // Records the plan used at time t (its states) and counts its switches.
  int commit(double t, const std::vector<Vector>& states);

  // Mirrors the Planner's active agents (inactive: no cost, zero controls, frozen).
  void setActivity(const Objective& objective, const std::vector<bool>& active);
  // Under bounds and constraints: the chosen alternative's multipliers, for
  // the Planner's own solver to continue from (null: the warm plan was kept).
  const std::vector<Vector>* chosenMultipliers() const;

  int switches() const { return memory_.switches(); }
  int alternativesSolved() const { return alternatives_solved_; }  // in the last choose()
  bool choseAlternative() const { return chose_alternative_; }
  const Topology& lastTopology() const { return last_topology_; }

 private:
  double potentialOf(const SolveResult& result) const;
  const SolveResult& solveAlternative(const std::vector<Vector>& start);

  const Game& game_;
  TopologyConsistencyOptions options_;
  SolverOptions solver_options_;
  InteractionIndex index_;
  Game relaxed_;  // every agent alone: the free paths
  std::unique_ptr<PotentialIlqr> free_solver_;
  std::unique_ptr<GuidedStartSolver> guide_solver_;  // the short solves that put a start into a class
  std::unique_ptr<PotentialIlqr> plain_;
  std::unique_ptr<ConstrainedPotentialIlqr> constrained_;
  Objective objective_;
  std::vector<bool> active_;
  TopologyMemory memory_;
  std::vector<SolveResult> solved_;  // this replan's alternatives
  std::vector<std::vector<Vector>> multipliers_;  // constrained: each alternative's multipliers
  int chosen_ = -1;
  int alternatives_solved_ = 0;
  bool chose_alternative_ = false;
  Topology last_topology_;
};

}  // namespace pilqr
