#pragma once
// The neighbour graph of the decentralized sweeps and its colouring.
//
// sweptNeighboursBruteForce is the simple O(N^2 K) search: every coupled pair,
// every knot. A broad phase (grid or spatial hash) can replace it behind the
// same signature; the sweeps need only the adjacency lists it returns.
#include <vector>

#include "pilqr/game.hpp"

namespace pilqr {

// adjacency[i]: the agents coupled to i whose planned position comes within
// `radius` of i's at some common knot k = 0..K (ascending, i excluded).
std::vector<std::vector<int>> sweptNeighboursBruteForce(const Game& game, const std::vector<Vector>& x,
                                                         double radius);

// Smallest distance over knots 0..K between the two agents of a coupling.
double sweptPairDistance(const Game& game, const ProximityCoupling& c, const std::vector<Vector>& x);

// Greedy colouring, largest degree first (ties: lower index): colour[i] in
// 0..colours-1, no two adjacent agents share a colour. Returns the classes,
// each ascending.
std::vector<std::vector<int>> colourClasses(const std::vector<std::vector<int>>& adjacency);

}  // namespace pilqr
