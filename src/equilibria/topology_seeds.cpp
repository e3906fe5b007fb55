// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/equilibria/topology_seeds.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <set>

#include "pilqr/equilibria/position_guide.hpp"

namespace pilqr {
namespace {

// Crossing directions further apart than this (sine of the angle) make a conflict an order.
constexpr double kCrossingSine = 0.34;  // 20 degrees
// Above this many patterns of one kind, orders are sampled instead of listed.
constexpr int kMaxListedOrders = 5040;  // 7!

Eigen::Vector2d velocity(const Game& game, const std::vector<Vector>& states, int agent, int k) {
  const int last = static_cast<int>(states.size()) - 1;
  const int lo = std::max(k - 1, 0), hi = std::min(k + 1, last);
  if (hi == lo) return Eigen::Vector2d::Zero();
  return (planar(game, states[hi], agent) - planar(game, states[lo], agent)) / ((hi - lo) * game.dt);
}

int hamming(const TurnPattern& p, const TurnPattern& q) {
  if (q.empty()) return 0;
  int d = 0;
  for (size_t c = 0; c < p.size(); ++c) d += p[c] != q[c];
  return d;
}

// Every combination of the conflicts' choices (mixed radix, the first conflict fastest), up to `limit`.
std::vector<TurnPattern> allCombinations(const std::vector<std::vector<int>>& choices, size_t limit) {
  std::vector<TurnPattern> out;
  std::vector<size_t> digit(choices.size(), 0);
  while (out.size() < limit) {
    TurnPattern p(choices.size());
    for (size_t c = 0; c < choices.size(); ++c) p[c] = choices[c][digit[c]];
    out.push_back(std::move(p));
    size_t c = 0;
    while (c < choices.size() && ++digit[c] == choices[c].size()) digit[c++] = 0;
    if (c == choices.size()) break;
  }
  return out;
}

double combinationCount(const std::vector<std::vector<int>>& choices) {
  double n = 1.0;
  for (const auto& c : choices) n *= static_cast<double>(c.size());
  return n;
}

}  // namespace

std::vector<PairConflict> findConflicts(const InteractionIndex& index, const std::vector<Vector>& free_states,
                                        double close_factor) {
  const Game& game = index.game();
  std::vector<PairConflict> conflicts;
  if (free_states.size() < 2) return conflicts;
  for (const InteractingPair& pair : closePairs(index, free_states, close_factor)) {
    const PairTopology t = pairTopology(game, free_states, pair.first, pair.second, index.reach(pair.first, pair.second));
    if (t.closest_step == 0) continue;
    PairConflict c;
    c.a = pair.first;
    c.b = pair.second;
    c.step = t.closest_step;
    c.reach = t.reach;
    c.relative = planar(game, free_states[c.step], c.b) - planar(game, free_states[c.step], c.a);
    const Eigen::Vector2d va = velocity(game, free_states, c.a, c.step);
    const Eigen::Vector2d vb = velocity(game, free_states, c.b, c.step);
    c.relative_velocity = vb - va;
    if (c.relative_velocity.norm() < 1e-6) continue;
    const double sine = va.norm() > 1e-6 && vb.norm() > 1e-6
                            ? (va.x() * vb.y() - va.y() * vb.x()) / (va.norm() * vb.norm())
                            : 0.0;
    c.a_first_turn = sine > kCrossingSine ? -1 : (sine < -kCrossingSine ? 1 : 0);
    c.vertical = index.pairDim(c.a, c.b) == 3;
    conflicts.push_back(c);
  }
  return conflicts;
}

std::vector<int> turnChoices(const PairConflict& conflict) {
  if (conflict.vertical) return {1, -1, 2, -2};
  return {1, -1};
}

TurnPattern patternOf(const Topology& topology, const std::vector<PairConflict>& conflicts) {
  TurnPattern p(conflicts.size(), 0);
  for (size_t c = 0; c < conflicts.size(); ++c)
    if (const PairTopology* t = topology.find(conflicts[c].a, conflicts[c].b)) p[c] = t->turn;
  return p;
}

std::vector<TurnPattern> candidatePatterns(const std::vector<PairConflict>& conflicts, int max_patterns,
                                           const TurnPattern& first) {
  const int count = static_cast<int>(conflicts.size());
  std::vector<TurnPattern> out;
  if (max_patterns <= 0) return out;
  std::vector<std::vector<int>> choices;
  for (const PairConflict& c : conflicts) choices.push_back(turnChoices(c));
  TurnPattern start = first;
  if (static_cast<int>(start.size()) != count) start.clear();
  for (size_t c = 0; c < start.size(); ++c)
    if (std::find(choices[c].begin(), choices[c].end(), start[c]) == choices[c].end()) start[c] = choices[c][0];
  std::set<TurnPattern> seen;
  auto add = [&](const TurnPattern& p) {
    if (seen.insert(p).second) out.push_back(p);
  };
  if (combinationCount(choices) <= max_patterns) {
    for (const TurnPattern& p : allCombinations(choices, static_cast<size_t>(max_patterns))) add(p);
  } else {
    // Orders of the agents with crossing (planar) conflicts, each with the others' choices.
    std::vector<int> crossing, sides;
    std::set<int> agents;
    for (int c = 0; c < count; ++c) {
      if (conflicts[c].a_first_turn != 0 && !conflicts[c].vertical) {
        crossing.push_back(c);
        agents.insert(conflicts[c].a);
        agents.insert(conflicts[c].b);
      } else {
        sides.push_back(c);
      }
    }
    std::vector<int> order(agents.begin(), agents.end());
    std::vector<TurnPattern> orders;
    std::set<TurnPattern> seen_orders;
    auto addOrder = [&](const std::vector<int>& sequence) {
      std::vector<int> rank(1 + *std::max_element(sequence.begin(), sequence.end()), 0);
      for (size_t r = 0; r < sequence.size(); ++r) rank[sequence[r]] = static_cast<int>(r);
      TurnPattern p(crossing.size());
      for (size_t x = 0; x < crossing.size(); ++x) {
        const PairConflict& c = conflicts[crossing[x]];
        p[x] = rank[c.a] < rank[c.b] ? c.a_first_turn : -c.a_first_turn;
      }
      if (seen_orders.insert(p).second) orders.push_back(p);
    };
    double permutations = 1.0;
    for (size_t k = 2; k <= order.size(); ++k) permutations *= static_cast<double>(k);
    if (order.empty()) {
      orders.push_back({});
    } else if (permutations <= kMaxListedOrders) {
      do addOrder(order);
      while (std::next_permutation(order.begin(), order.end()));
    } else {
      // A fixed pseudo-random sample (the same every run).
      unsigned long long state = 0x9E3779B97F4A7C15ULL;
      for (int s = 0; s < kMaxListedOrders; ++s) {
        for (size_t k = order.size() - 1; k > 0; --k) {
          state ^= state << 13, state ^= state >> 7, state ^= state << 17;
          std::swap(order[k], order[state % (k + 1)]);
        }
        addOrder(order);
      }
    }
    std::vector<std::vector<int>> side_choices;
    for (int c : sides) side_choices.push_back(choices[c]);
    std::vector<TurnPattern> side_patterns;
    if (combinationCount(side_choices) <= 4096) {
      side_patterns = allCombinations(side_choices, 4096);
    } else {
      // The start's sides, and each one changed alone.
      TurnPattern own(sides.size());
      for (size_t y = 0; y < sides.size(); ++y) own[y] = start.empty() ? choices[sides[y]][0] : start[sides[y]];
      side_patterns.push_back(own);
      for (size_t y = 0; y < sides.size(); ++y)
        for (int choice : choices[sides[y]]) {
          if (choice == own[y]) continue;
          TurnPattern changed = own;
          changed[y] = choice;
          side_patterns.push_back(std::move(changed));
        }
    }
    for (const TurnPattern& o : orders)
      for (const TurnPattern& sp : side_patterns) {
        TurnPattern p(count);
        for (size_t x = 0; x < crossing.size(); ++x) p[crossing[x]] = o[x];
        for (size_t y = 0; y < sides.size(); ++y) p[sides[y]] = sp[y];
        add(p);
      }
  }
  // Nearest to the start first (a stable sort keeps the listing order among equals).
  std::stable_sort(out.begin(), out.end(),
                   [&](const TurnPattern& p, const TurnPattern& q) { return hamming(p, start) < hamming(q, start); });
  if (!start.empty() && (out.empty() || out.front() != start)) {
    out.erase(std::remove(out.begin(), out.end(), start), out.end());
    out.insert(out.begin(), start);
  }
  if (static_cast<int>(out.size()) > max_patterns) out.resize(max_patterns);
  return out;
}

std::vector<GuideTargets> guideTargets(const Game& game, const std::vector<Vector>& free_states,
                                       const std::vector<PairConflict>& conflicts, const TurnPattern& pattern,
                                       const GuideOptions& options) {
  const int K = game.horizon;
  const int N = game.agentCount();
  // Per agent and knot: total weight and weighted sum of targets.
  std::vector<std::vector<double>> weights(N, std::vector<double>(K + 1, 0.0));
  std::vector<std::vector<Vector>> sums(N);
  for (int i = 0; i < N; ++i)
    sums[i].assign(K + 1, Vector::Zero(game.agents[i].dynamics->positionDim()));
  std::vector<bool> guided(N, false);
  for (size_t c = 0; c < conflicts.size() && c < pattern.size(); ++c) {
    const PairConflict& conflict = conflicts[c];
    const int turn = pattern[c];
    if (turn == 0) continue;
    // Planar turns: r = p_b - p_a winds with sign(r x v), so r goes to the side of `normal`;
    // vertical ones: b goes above (+2) or below (-2) a, by the clearance.
    Eigen::Vector3d shift = Eigen::Vector3d::Zero();
    if (std::abs(turn) == 2) {
      const int oa = game.stateOffset(conflict.a), ob = game.stateOffset(conflict.b);
      const double dz = free_states[conflict.step](ob + 2) - free_states[conflict.step](oa + 2);
      const double sign = turn > 0 ? 1.0 : -1.0;
      shift.z() = sign * std::max(0.0, options.clearance * conflict.reach - sign * dz);
    } else {
      const Eigen::Vector2d v = conflict.relative_velocity.normalized();
      const Eigen::Vector2d normal = turn * Eigen::Vector2d(v.y(), -v.x());
      const double off = conflict.relative.dot(normal);
      shift.head<2>() = std::max(0.0, options.clearance * conflict.reach - off) * normal;
    }
    const int lo = std::max(1, conflict.step - options.half_width);
    const int hi = std::min(K - 1, conflict.step + options.half_width);
    for (int k = lo; k <= hi; ++k) {
      const double taper = 1.0 - std::abs(k - conflict.step) / (options.half_width + 1.0);
      for (int side = 0; side < 2; ++side) {
        const int agent = side == 0 ? conflict.a : conflict.b;
        const double sign = side == 0 ? -0.5 : 0.5;
        const int o = game.stateOffset(agent);
        const int dim = game.agents[agent].dynamics->positionDim();
        Vector target = free_states[k].segment(o, dim);
        target.head(dim) += sign * taper * shift.head(dim);
        const double w = options.weight * taper;
        weights[agent][k] += w;
        sums[agent][k] += w * target;
        guided[agent] = true;
      }
    }
  }
  std::vector<GuideTargets> out(N);
  for (int i = 0; i < N; ++i) {
    if (!guided[i]) continue;
    out[i].weights = std::move(weights[i]);
    out[i].targets.resize(K + 1);
    for (int k = 0; k <= K; ++k)
      out[i].targets[k] = out[i].weights[k] > 0.0 ? Vector(sums[i][k] / out[i].weights[k]) : Vector(sums[i][k]);
  }
  return out;
}

Game guidedGame(const Game& game, const std::vector<Vector>& free_states, const std::vector<PairConflict>& conflicts,
                const TurnPattern& pattern, const GuideOptions& options) {
  std::vector<GuideTargets> guides = guideTargets(game, free_states, conflicts, pattern, options);
  Game out = game;
  for (int i = 0; i < game.agentCount(); ++i)
    if (guides[i].guided())
      out.agents[i].costs.push_back(
          std::make_shared<PositionGuide>(std::move(guides[i].weights), std::move(guides[i].targets)));
  return out;
}

Game withoutInteraction(const Game& game) {
  Game out = withoutHardConstraints(game, /*keep_control_bounds=*/true);
  out.couplings.clear();
  return out;
}

}  // namespace pilqr
