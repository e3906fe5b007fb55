#include "pilqr/solvers/decentralized_neighbours.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

#include "pilqr/objective.hpp"

namespace pilqr {

double sweptPairDistance(const Game& game, const ProximityCoupling& c, const std::vector<Vector>& x) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& xk : x) best = std::min(best, couplingDistance(game, c, xk));
  return best;
}

std::vector<std::vector<int>> sweptNeighboursBruteForce(const Game& game, const std::vector<Vector>& x,
                                                         double radius) {
  std::vector<std::vector<int>> adjacency(game.agentCount());
  for (const auto& c : game.couplings) {
    if (sweptPairDistance(game, c, x) > radius) continue;
    adjacency[c.first].push_back(c.second);
    adjacency[c.second].push_back(c.first);
  }
  for (auto& list : adjacency) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return adjacency;
}

std::vector<std::vector<int>> colourClasses(const std::vector<std::vector<int>>& adjacency) {
  const int n = static_cast<int>(adjacency.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return adjacency[a].size() > adjacency[b].size(); });
  std::vector<int> colour(n, -1);
  std::vector<char> used;
  int colours = 0;
  for (int i : order) {
    used.assign(colours + 1, 0);
    for (int j : adjacency[i])
      if (colour[j] >= 0) used[colour[j]] = 1;
    int c = 0;
    while (used[c]) ++c;
    colour[i] = c;
    colours = std::max(colours, c + 1);
  }
  std::vector<std::vector<int>> classes(colours);
  for (int i = 0; i < n; ++i) classes[colour[i]].push_back(i);
  return classes;
}

}  // namespace pilqr
