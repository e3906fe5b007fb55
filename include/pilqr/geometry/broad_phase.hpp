// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Broad phase over a game's trajectories: which pairs of agents can interact.
// A pair interacts when it shares a coupling or a constraint's pair row (a
// min_distance); its reach is the largest coupling reach (d_prox) or row
// active distance (Constraint::activeDistance) among those. The
// broad phase sweeps each agent's positions over the horizon into a bounding
// box, hashes the boxes (inflated by half the largest reach plus the margin)
// into a uniform grid, and checks the pairs sharing a cell knot by knot.
// Cost: O(N K + candidate pairs * K) instead of O(N^2 K).
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "pilqr/game/game.hpp"

namespace pilqr {

// Which pairs interact, and how far their interaction reaches. Built once per
// game in O(N + couplings + constraint pairs).
class InteractionIndex {
 public:
  explicit InteractionIndex(const Game& game);  // `game` must outlive the index
  explicit InteractionIndex(Game&&) = delete;

  const Game& game() const { return *game_; }
  // The largest reach of any pair (0 when nothing interacts).
  double maxReach() const { return max_reach_; }
  // The pair's reach (i != j), 0 when it shares no coupling or constraint pair row.
  double reach(int i, int j) const;
  // Appends the pair's coupling indices into game.couplings (ascending) to `out`.
  void appendCouplings(int i, int j, std::vector<int>& out) const;
  // The smallest d_prox of any coupling (infinity without couplings).
  double minCouplingReach() const { return min_coupling_reach_; }
  // The position dimension a pair is measured in (xyz for two 3D agents, else xy).
  int pairDim(int i, int j) const;
  int stateOffset(int agent) const { return x_offset_[agent]; }

 private:
  struct Neighbour {
    int other;
    int coupling;  // -1: a constraint's pair row only
    double reach;
  };
  const Neighbour* find(int i, int j) const;  // first entry of (i, j), i < j, or null

  const Game* game_;
  std::vector<int> x_offset_, position_dim_;
  // Per agent i, its pairs (i, j > i) sorted by (j, coupling).
  std::vector<std::vector<Neighbour>> neighbours_;
  double max_reach_ = 0.0;
  double min_coupling_reach_ = std::numeric_limits<double>::infinity();
};

struct InteractingPair {
  int first = 0;          // first < second
  int second = 0;
  double distance = 0.0;  // smallest distance over the knots checked
};

// Reusable buffers of the broad phase (one per thread).
struct BroadPhaseScratch {
  std::vector<double> box;  // 4 per agent: xmin, ymin, xmax, ymax
  std::vector<std::pair<std::int64_t, int>> cells;
  std::vector<std::pair<int, int>> candidates;
};

// Pairs whose distance at some knot k = 0..K is at most reach(i, j) + margin,
// with that smallest distance, sorted by (first, second). `x` is the joint
// state trajectory. With `restrict_to` non-empty, only pairs with an agent
// for which restrict_to[agent] is true are reported.
void findInteractingPairs(const InteractionIndex& index, const std::vector<Vector>& x, double margin,
                          std::vector<InteractingPair>& out, BroadPhaseScratch& scratch,
                          const std::vector<bool>& restrict_to = {});
std::vector<InteractingPair> findInteractingPairs(const InteractionIndex& index, const std::vector<Vector>& x,
                                                  double margin);

// The same pairs by checking every pair of agents (O(N^2 K)): the reference
// the broad phase is tested against.
std::vector<InteractingPair> findInteractingPairsBruteForce(const InteractionIndex& index,
                                                            const std::vector<Vector>& x, double margin);

// The game restricted to `agents` (ascending), exactly as subGame builds it
// (sub_game.hpp), the couplings among the agents looked up in the index in
// O(agents^2) instead of a scan of every coupling.
Game interactionSubGame(const InteractionIndex& index, const std::vector<int>& agents);

}  // namespace pilqr
