// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The Planner's replan for a large unconstrained potential game: the
// interaction-graph decomposition of solveDecomposed (docs/scaling.md) redone
// at every update, with the component solvers kept between updates.
//
// Each update rolls the warm start out from the measured state, runs the
// broad phase on that rollout (the shifted plan's tail can create new
// contacts), partitions with hysteresis (agents solved together last update
// split only beyond d_prox + 2 margin), and solves every component by
// Potential iLQR on its sub-game, warm-started, on the project's pool. The
// combined plan is checked again: components whose solutions came within
// range are merged and re-solved, until the partition holds (the fixed point
// that makes the combined plan an equilibrium of the whole game).
//
// Reuse: a component solver (its sub-game and workspace) is cached under its
// agent list. A component that reappears is re-solved in its cached solver;
// only new agent lists build a solver, and lists no longer in the partition
// are freed at the end of the update. With an unchanged partition an update
// does not touch the heap (threads = 1; the pool's per-call thread starts
// allocate their thread state otherwise).
#include <memory>
#include <vector>

#include "pilqr/game/game.hpp"
#include "pilqr/game/agent_blocks.hpp"
#include "pilqr/geometry/broad_phase.hpp"
#include "pilqr/decomposition/decomposed_solve.hpp"
#include "pilqr/geometry/interaction_partition.hpp"
#include "pilqr/solver/solver_types.hpp"
#include "pilqr/game/trajectory.hpp"

namespace pilqr {

struct Plan;
class PotentialIlqr;

class DecomposedReplanner {
 public:
  // `game` must outlive the replanner (the index points into it). Builds the
  // solvers of the zero-control rollout's components from the game's x0.
  DecomposedReplanner(const Game& game, const SolverOptions& solver, const DecompositionOptions& decomposition,
                      double max_dense_gains_bytes);
  DecomposedReplanner(Game&&, const SolverOptions&, const DecompositionOptions&, double) = delete;
  ~DecomposedReplanner();
  DecomposedReplanner(const DecomposedReplanner&) = delete;
  DecomposedReplanner& operator=(const DecomposedReplanner&) = delete;

  // Plans from x0 warm-started by `warm` (the game's horizon of joint
  // controls; inactive agents' entries zero) and writes states, controls,
  // gains, status, iterations and the partition figures into `plan`. A
  // component whose solve is unusable keeps the warm start (rolled out) and
  // zero gains; plan.replanned is false then.
  void solve(const Vector& x0, const std::vector<Vector>& warm, const std::vector<bool>& active, Plan& plan);
  // The absolute deadline (deadline.hpp) of the next solves, shared by every
  // round and component, with the solver options' time_budget.
  void setDeadline(double at) { solver_.deadline = at; }
  // The game's goal changed: cached sub-games take it over.
  void goalChanged(int agent);

 private:
  struct Entry;
  int entryFor(const int* begin, const int* end);
  void build(Entry& e) const;
  void prepare();
  void solveEntry(Entry& e);
  void solveEntries(const std::vector<int>& ids);
  void writeBack(const Entry& e);
  // Where agent's block starts in the entry's sub-game layout (dims: nx_ or nu_).
  static int offsetInEntry(const Entry& e, int agent, const std::vector<int>& dims);
  void dropUnowned();

  const Game& game_;
  SolverOptions solver_;
  double deadline_ = 0.0;  // this update's (deadline.hpp), for every component solve
  DecompositionOptions decomposition_;
  double max_dense_gains_bytes_;
  int threads_;
  InteractionIndex index_;
  AgentBlocks blocks_;
  double margin_;
  JointDynamics dynamics_;
  std::vector<int> x_offset_, u_offset_, nx_, nu_;

  std::vector<std::unique_ptr<Entry>> entries_;
  std::vector<int> owner_;  // agent -> entry holding its current solution (-1: none)
  Trajectory combined_;
  std::vector<InteractingPair> pairs_;
  BroadPhaseScratch broad_;
  InteractionPartition partition_;
  PartitionScratch partition_scratch_;
  std::vector<int> dirty_, remap_;
  std::vector<bool> include_;
};

}  // namespace pilqr
