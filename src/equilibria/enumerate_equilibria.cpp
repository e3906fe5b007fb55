// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/equilibria/enumerate_equilibria.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>
#include <queue>
#include <random>
#include <set>
#include <stdexcept>

#include "pilqr/core/parallel_for.hpp"
#include "pilqr/equilibria/equilibrium_certificate.hpp"
#include "pilqr/equilibria/guided_start.hpp"
#include "pilqr/equilibria/obstacle_sides.hpp"
#include "pilqr/equilibria/position_guide.hpp"
#include "pilqr/game/agent_blocks.hpp"
#include "pilqr/geometry/culled_costs.hpp"
#include "pilqr/ilqr/constrained_ilqr.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/solver/solver_common.hpp"

namespace pilqr {
namespace {

// The seeding rounds around the best class so far (when not every class fits
// max_topology_seeds), and the classes listed for each (nearest first).
constexpr int kRefineRounds = 3;
constexpr int kNeighbourPatterns = 4096;

std::string patternText(const TurnPattern& pattern) {
  std::string text;
  for (int t : pattern) text += t > 0 ? '+' : (t < 0 ? '-' : '0');
  return text;
}


// The real solve of one start: Potential iLQR, or its augmented-Lagrangian
// form under bounds and hard constraints (as solveGame picks them).
class StartSolver {
 public:
  StartSolver(const Game& game, const SolverOptions& options) {
    if (game.constrained()) constrained_ = std::make_unique<ConstrainedPotentialIlqr>(game, options);
    else plain_ = std::make_unique<PotentialIlqr>(game, options);
  }
  // Constrained: whether a solve begins with the soft start (constrained_ilqr.hpp).
  void setSoftStart(bool soft) {
    if (constrained_) constrained_->setSoftStart(soft);
  }
  const SolveResult& solve(const std::vector<Vector>& u) {
    if (constrained_) return u.empty() ? constrained_->solve() : constrained_->solve(u);
    return u.empty() ? plain_->solve() : plain_->solve(u);
  }

 private:
  std::unique_ptr<PotentialIlqr> plain_;
  std::unique_ptr<ConstrainedPotentialIlqr> constrained_;
};

// Objects of one kind (solvers, certifiers) handed out to the tasks that run
// at a time: at most one per thread is built, and each is reused by later tasks.
template <class T>
class Pool {
 public:
  explicit Pool(std::function<std::unique_ptr<T>()> make) : make_(std::move(make)) {}
  std::unique_ptr<T> take() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!free_.empty()) {
        auto object = std::move(free_.back());
        free_.pop_back();
        return object;
      }
    }
    return make_();
  }
  void give(std::unique_ptr<T> object) {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(object));
  }

 private:
  std::function<std::unique_ptr<T>()> make_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<T>> free_;
};

FoundEquilibrium describe(const Game& game, const SolveResult& result, const InteractionIndex& pairs,
                          const TopologyOptions& topology, std::string origin) {
  FoundEquilibrium e;
  e.result = result;
  e.potential = potentialCostCulled(game, result.trajectory);
  e.costs = agentCostsCulled(game, result.trajectory);
  e.topology = classifyTopology(pairs, result.trajectory.x, topology);
  e.origin = std::move(origin);
  return e;
}

bool usable(const SolveResult& r) { return r.converged() && std::isfinite(r.cost); }

// Certifies in potential order until `count` pass; the failures are counted and dropped.
std::vector<FoundEquilibrium> keepCertified(const Game& game, std::vector<FoundEquilibrium> distinct,
                                            const EnumerationOptions& enumeration, int threads, EquilibriumSet& set) {
  const double start = detail::nowMs();
  std::vector<FoundEquilibrium> kept;
  SolverOptions certificate = verifyCertificateOptions();
  certificate.final_gains = false;  // the verdict needs the best responses' costs only, not their gains
  Pool<EquilibriumCertifier> certifiers([&] {
    return std::make_unique<EquilibriumCertifier>(game, certificate, enumeration.certificate_tolerance);
  });
  size_t next = 0;
  while (next < distinct.size() && static_cast<int>(kept.size()) < enumeration.count) {
    const size_t batch = std::min(distinct.size() - next,
                                  static_cast<size_t>(std::max(enumeration.count - static_cast<int>(kept.size()), threads)));
    parallelFor(static_cast<int>(batch), threads, [&](int b) {
      FoundEquilibrium& e = distinct[next + b];
      auto certifier = certifiers.take();
      const CertificateVerdict verdict = certifier->certify(e.result.trajectory);
      certifiers.give(std::move(certifier));
      e.certified = verdict.holds;
      e.max_gap = verdict.max_gap;
    });
    for (size_t b = 0; b < batch; ++b) {
      FoundEquilibrium& e = distinct[next + b];
      if (!e.certified) ++set.uncertified;
      else if (static_cast<int>(kept.size()) < enumeration.count) kept.push_back(std::move(e));
    }
    next += batch;
  }
  set.certify_time_ms += detail::nowMs() - start;
  return kept;
}

// The enumeration of one group solved jointly (the whole game, or one of its groups).
EquilibriumSet enumerateJoint(const Game& game, const SolverOptions& options, const EnumerationOptions& enumeration,
                              const std::vector<Vector>& initial_controls, bool certify) {
  EquilibriumSet set;
  const double start = detail::nowMs();
  const int threads = resolveThreads(enumeration.threads);
  set.threads = threads;
  const InteractionIndex pairs(game);
  const Game relaxed = withoutInteraction(game);
  Pool<StartSolver> pool([&] { return std::make_unique<StartSolver>(game, options); });

  // The default start and the free paths, side by side.
  SolveResult free_paths;
  parallelFor(2, threads, [&](int task) {
    if (task == 0) {
      auto solver = pool.take();
      set.default_result = solver->solve(initial_controls);
      pool.give(std::move(solver));
    } else {
      SolverOptions free_options = options;
      free_options.final_gains = false;
      PotentialIlqr free_solver(relaxed, free_options);
      free_paths = free_solver.solve();
    }
  });
  ++set.starts;
  std::vector<FoundEquilibrium> candidates;
  if (usable(set.default_result)) {
    ++set.converged;
    candidates.push_back(describe(game, set.default_result, pairs, enumeration.topology,
                                  initial_controls.empty() ? "zero controls" : "initial controls"));
  }

  // One start per topology class (the default's own class is already solved).
  const std::vector<PairConflict> conflicts =
      findConflicts(pairs, free_paths.trajectory.x, enumeration.topology.close_factor);
  const TurnPattern own = candidates.empty() ? TurnPattern{} : patternOf(candidates.front().topology, conflicts);
  std::vector<TurnPattern> patterns = candidatePatterns(conflicts, enumeration.max_topology_seeds, own);
  const bool own_decided = !own.empty() && std::find(own.begin(), own.end(), 0) == own.end();
  if (own_decided) patterns.erase(std::remove(patterns.begin(), patterns.end(), own), patterns.end());
  if (conflicts.empty()) patterns.clear();
  set.topology_classes = static_cast<int>(patterns.size());

  // Perturbed starts around the default solution (or zero controls when it failed).
  const std::vector<Vector>& base = set.default_result.trajectory.u;
  const int perturbed = base.empty() ? 0 : std::max(0, enumeration.perturbed_starts);
  Vector scale = Vector::Constant(game.controlDim(), 0.1);
  if (!base.empty()) {
    Vector sum = Vector::Zero(game.controlDim());
    for (const Vector& u : base) sum += u.cwiseAbs2();
    scale = (sum / static_cast<double>(base.size())).cwiseSqrt().cwiseMax(0.1);
  }

  SolverOptions guide_options = options;
  guide_options.max_iterations = std::max(1, enumeration.guide_iterations);
  guide_options.tolerance = 1e-3;
  guide_options.final_gains = false;
  Pool<GuidedStartSolver> guide_solvers([&] { return std::make_unique<GuidedStartSolver>(relaxed, guide_options); });
  // Solves the topology starts of `batch` and `perturbed_count` perturbed
  // starts (numbered from `perturbed_from`) side by side; converged ones join the candidates.
  auto solveStarts = [&](const std::vector<TurnPattern>& batch, int perturbed_from, int perturbed_count) {
    const int total = static_cast<int>(batch.size()) + perturbed_count;
    std::vector<std::optional<FoundEquilibrium>> found(total);
    parallelFor(total, threads, [&](int s) {
      std::vector<Vector> u;
      std::string origin;
      if (s < static_cast<int>(batch.size())) {
        auto guide_solver = guide_solvers.take();
        u = guide_solver->solve(free_paths.trajectory.x, free_paths.trajectory.u, conflicts, batch[s], enumeration.guide)
                .trajectory.u;
        guide_solvers.give(std::move(guide_solver));
        origin = "topology " + patternText(batch[s]);
      } else {
        const int p = perturbed_from + s - static_cast<int>(batch.size());
        std::mt19937 rng(enumeration.seed * 1000003u + static_cast<unsigned>(p));
        std::normal_distribution<double> noise(0.0, enumeration.perturbation);
        u = base;
        for (Vector& uk : u)
          for (int e = 0; e < uk.size(); ++e) uk(e) += noise(rng) * scale(e);
        origin = "perturbed " + std::to_string(p + 1);
      }
      auto solver = pool.take();
      const SolveResult& result = solver->solve(u);
      if (usable(result)) found[s] = describe(game, result, pairs, enumeration.topology, origin);
      pool.give(std::move(solver));
    });
    set.starts += total;
    for (auto& f : found)
      if (f) {
        ++set.converged;
        candidates.push_back(std::move(*f));
      }
  };
  std::set<TurnPattern> tried(patterns.begin(), patterns.end());
  if (own_decided) tried.insert(own);
  solveStarts(patterns, 0, perturbed);

  // More classes than were seeded: the classes nearest to the best
  // equilibrium so far (a pair or two flipped) are seeded next, round by
  // round while that improves the best potential. The default start's
  // neighbourhood need not hold the best class (a 5-agent crossing, docs/equilibria.md).
  const bool truncated = !conflicts.empty() && static_cast<int>(patterns.size()) >= enumeration.max_topology_seeds;
  const int per_round = std::max(1, enumeration.max_topology_seeds / 2);
  for (int round = 0; truncated && round < kRefineRounds && !candidates.empty(); ++round) {
    const auto best = std::min_element(candidates.begin(), candidates.end(),
                                       [](const auto& a, const auto& b) { return a.potential < b.potential; });
    const double best_potential = best->potential;
    const TurnPattern around = patternOf(best->topology, conflicts);
    std::vector<TurnPattern> next;
    for (const TurnPattern& p : candidatePatterns(conflicts, kNeighbourPatterns, around)) {
      if (static_cast<int>(next.size()) >= per_round) break;
      if (tried.insert(p).second) next.push_back(p);
    }
    if (next.empty()) break;
    set.topology_classes += static_cast<int>(next.size());
    solveStarts(next, 0, 0);
    const double now_best = std::min_element(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
                              return a.potential < b.potential;
                            })->potential;
    if (!(now_best < best_potential - 1e-9 * std::max(1.0, std::abs(best_potential)))) break;
  }
  // Round obstacles: each pass of the best equilibrium so far, flipped to the obstacle's other side by a short
  // solve with a guide (obstacle_sides.hpp: a class the pairs' topology does not see), round by round while
  // that improves the best potential.
  if (enumeration.obstacle_sides && !game.constraints.empty()) {
    // From a start on the other side, the constrained solve's soft start (the objective alone, no constraint)
    // slides the agent through the obstacle back to the side it came from (measured: both flips of the audit's
    // game 10 returned); the flipped start is outside the obstacles, so the constrained solve begins there.
    Pool<StartSolver> hard_pool([&] {
      auto solver = std::make_unique<StartSolver>(game, options);
      solver->setSoftStart(false);
      return solver;
    });
    // The guided solves: the interaction kept, the hard constraints and state bounds not.
    const Game unbound = withoutHardConstraints(game, /*keep_control_bounds=*/true);
    for (int round = 0; round < kRefineRounds && !candidates.empty(); ++round) {
      const FoundEquilibrium& best = *std::min_element(
          candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.potential < b.potential; });
      const double best_potential = best.potential;
      const std::vector<Vector> best_u = best.result.trajectory.u;
      const std::vector<Vector> best_x = best.result.trajectory.x;
      const std::vector<ObstaclePass> passes = obstaclePasses(game, best_x);
      if (passes.empty()) break;
      const int total = static_cast<int>(passes.size());
      std::vector<std::optional<FoundEquilibrium>> found(total);
      parallelFor(total, threads, [&](int s) {
        const ObstaclePass& pass = passes[s];
        GuideTargets guide = flippedPassGuide(game, best_x, pass, enumeration.guide);
        if (!guide.guided()) return;
        Game guided = unbound;
        guided.agents[pass.agent].costs.push_back(
            std::make_shared<PositionGuide>(std::move(guide.weights), std::move(guide.targets)));
        PotentialIlqr guide_solver(guided, guide_options);
        // Only the flipped agent moves: the others keep their feasible paths (unbound, they would cut the obstacles).
        std::vector<bool> moving(game.agentCount(), false);
        moving[pass.agent] = true;
        guide_solver.setControlledAgents(moving);
        const std::vector<Vector> u = guide_solver.solve(best_u).trajectory.u;
        auto solver = hard_pool.take();
        const SolveResult& result = solver->solve(u);
        if (usable(result))
          found[s] = describe(game, result, pairs, enumeration.topology,
                              "obstacle on " + game.agents[pass.agent].name + (pass.side >= 0 ? "'s right" : "'s left"));
        hard_pool.give(std::move(solver));
      });
      set.starts += total;
      for (auto& f : found)
        if (f) {
          ++set.converged;
          candidates.push_back(std::move(*f));
        }
      const double now_best = std::min_element(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
                                return a.potential < b.potential;
                              })->potential;
      if (!(now_best < best_potential - 1e-9 * std::max(1.0, std::abs(best_potential)))) break;
    }
  }
  std::vector<FoundEquilibrium> distinct = mergeDuplicates(game, std::move(candidates), enumeration.duplicates);
  set.duplicates = set.converged - static_cast<int>(distinct.size());
  set.solve_time_ms = detail::nowMs() - start;
  if (certify) {
    set.equilibria = keepCertified(game, std::move(distinct), enumeration, threads, set);
  } else {
    if (static_cast<int>(distinct.size()) > enumeration.count) distinct.resize(enumeration.count);
    set.equilibria = std::move(distinct);
  }
  return set;
}

// The combinations of one choice per group, the lowest sums of potentials first.
std::vector<std::vector<int>> bestCombinations(const std::vector<std::vector<double>>& potentials, int count) {
  using Entry = std::pair<double, std::vector<int>>;
  auto sum = [&](const std::vector<int>& c) {
    double s = 0.0;
    for (size_t g = 0; g < c.size(); ++g) s += potentials[g][c[g]];
    return s;
  };
  auto worse = [](const Entry& a, const Entry& b) { return a.first > b.first; };
  std::priority_queue<Entry, std::vector<Entry>, decltype(worse)> queue(worse);
  std::set<std::vector<int>> seen;
  const std::vector<int> first(potentials.size(), 0);
  queue.push({sum(first), first});
  seen.insert(first);
  std::vector<std::vector<int>> out;
  while (!queue.empty() && static_cast<int>(out.size()) < count) {
    Entry top = queue.top();
    queue.pop();
    out.push_back(top.second);
    for (size_t g = 0; g < top.second.size(); ++g) {
      std::vector<int> next = top.second;
      if (++next[g] >= static_cast<int>(potentials[g].size())) continue;
      if (seen.insert(next).second) queue.push({sum(next), next});
    }
  }
  return out;
}

}  // namespace

EquilibriumSet enumerateEquilibria(const Game& game, const SolverOptions& given_options,
                                   const EnumerationOptions& enumeration, const std::vector<Vector>& initial_controls) {
  const PotentialCheck check = checkPotential(game);
  if (!check.is_potential)
    throw std::invalid_argument("many equilibria need a potential game: " + check.violations.front() +
                                "; solve the symmetrized game (each pair's weights averaged) with --symmetrize");
  if (enumeration.count <= 0) throw std::invalid_argument("the number of equilibria must be positive");
  SolverOptions options = given_options;
  options.iteration_observer = nullptr;  // the solves run side by side

  const bool splits = enumeration.decompose && !game.constrained() &&
                      game.agentCount() >= std::max(2, enumeration.decomposition.min_agents);
  std::optional<DecomposedSolution> split;
  DecompositionOptions decomposition = enumeration.decomposition;
  decomposition.threads = enumeration.threads;
  if (splits) split = solveDecomposedIfSplit(game, options, decomposition, initial_controls);
  if (!split) {
    EquilibriumSet set = enumerateJoint(game, options, enumeration, initial_controls, enumeration.certify);
    set.requested = enumeration.count;
    return set;
  }

  // Group by group, then the groups' choices combined on the whole game.
  EquilibriumSet set;
  const double start = detail::nowMs();
  set.requested = enumeration.count;
  set.threads = resolveThreads(enumeration.threads);
  set.default_result = split->result;
  set.starts = 1;
  const InteractionIndex pairs(game);
  const std::vector<std::vector<int>> groups =
      interactionComponents(game, split->result.trajectory.x, decomposition.margin_fraction);
  std::vector<std::vector<int>> enumerated;
  const AgentBlocks blocks(game);
  std::vector<std::vector<Trajectory>> choices;  // per enumerated group: each equilibrium's sub-game controls (u only)
  std::vector<std::vector<double>> potentials;
  EnumerationOptions per_group = enumeration;
  per_group.decompose = false;
  per_group.count = std::max(enumeration.count, 2);
  for (const std::vector<int>& agents : groups) {
    if (agents.size() < 2 || static_cast<int>(agents.size()) > enumeration.max_group_agents) continue;
    const Game sub = subGame(game, agents);
    const EquilibriumSet group =
        enumerateJoint(sub, options, per_group, blocks.restrictedControls(agents, split->result.trajectory.u), false);
    set.starts += group.starts;
    set.topology_classes += group.topology_classes;
    if (group.equilibria.size() < 2) continue;  // nothing to choose
    std::vector<Trajectory> controls;
    std::vector<double> p;
    for (const FoundEquilibrium& e : group.equilibria) {
      controls.emplace_back().u = e.result.trajectory.u;
      p.push_back(e.potential);
    }
    enumerated.push_back(agents);
    choices.push_back(std::move(controls));
    potentials.push_back(std::move(p));
  }
  set.groups = static_cast<int>(enumerated.size());

  std::vector<FoundEquilibrium> candidates;
  if (usable(split->result)) {
    ++set.converged;
    candidates.push_back(describe(game, split->result, pairs, enumeration.topology,
                                  initial_controls.empty() ? "zero controls" : "initial controls"));
  }
  // Each combination solved warm on the whole game: the partition is checked
  // again, and groups whose new paths meet are merged and solved together.
  const std::vector<std::vector<int>> combinations =
      enumerated.empty() ? std::vector<std::vector<int>>{} : bestCombinations(potentials, 2 * enumeration.count);
  for (const std::vector<int>& combination : combinations) {
    Trajectory joint;  // controls only: the combination's start
    joint.u = split->result.trajectory.u;
    std::string origin = "groups";
    for (size_t g = 0; g < combination.size(); ++g) {
      blocks.writeBack(enumerated[g], choices[g][combination[g]], joint);
      origin += ' ';  // (not " " + ...: GCC 12's -Wrestrict false positive)
      origin += std::to_string(combination[g]);
    }
    const DecomposedSolution solved = solveDecomposed(game, options, decomposition, joint.u);
    ++set.starts;
    const SolveResult& result = solved.result;
    if (!usable(result)) continue;
    ++set.converged;
    candidates.push_back(describe(game, result, pairs, enumeration.topology, origin));
  }
  std::vector<FoundEquilibrium> distinct = mergeDuplicates(game, std::move(candidates), enumeration.duplicates);
  set.duplicates = set.converged - static_cast<int>(distinct.size());
  set.solve_time_ms = detail::nowMs() - start;
  if (enumeration.certify) {
    set.equilibria = keepCertified(game, std::move(distinct), enumeration, set.threads, set);
  } else {
    if (static_cast<int>(distinct.size()) > enumeration.count) distinct.resize(enumeration.count);
    set.equilibria = std::move(distinct);
  }
  return set;
}

}  // namespace pilqr
