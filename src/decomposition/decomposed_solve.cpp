// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/decomposition/decomposed_solve.hpp"

#include "pilqr/decomposition/decomposition_option_table.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "pilqr/game/agent_blocks.hpp"
#include "pilqr/geometry/broad_phase.hpp"
#include "pilqr/geometry/agent_partitioner.hpp"
#include "pilqr/geometry/culled_costs.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/geometry/interaction_partition.hpp"
#include "pilqr/games/local_certificate.hpp"
#include "pilqr/core/parallel_for.hpp"
#include "pilqr/solver/solver_common.hpp"
#include "pilqr/solver/solver_option_table.hpp"

namespace pilqr {
namespace {

using detail::statusRank;
using detail::nowMs;

// One component solve: its agents (ascending) and the sub-game's result.
struct Record {
  std::vector<int> agents;
  SolveResult result;
  bool gauss_seidel = false;
  int sweeps = 0;
  std::vector<double> sweep_potentials;  // Gauss-Seidel: P at the start and after each sweep
  double max_gap = -1.0;                 // Gauss-Seidel: largest certificate gap of its agents
};

bool swept(std::size_t agents, const DecompositionOptions& d) {
  return d.max_component_agents > 0 && static_cast<int>(agents) > d.max_component_agents;
}

// One component's sub-game, warm-started from `warm`: jointly by Potential
// iLQR, or above the cap by Gauss-Seidel sweeps over its contact clusters
// (each agent then certified by a local best response).
void solveComponent(const Game& sub, const SolverOptions& options, const DecompositionOptions& d,
                    const std::vector<Vector>& warm, int threads, Record& record) {
  if (!swept(sub.agents.size(), d)) {
    PotentialIlqr solver(sub, options);
    record.result = solver.solve(warm);
    return;
  }
  DecentralizedOptions sweeps = d.gauss_seidel;
  sweeps.threads = std::max(1, threads);
  if (sweeps.communication_radius <= 0.0) {
    double d_prox = 0.0;
    for (const auto& c : sub.couplings) d_prox = std::max(d_prox, c.reach());
    sweeps.communication_radius = d.gauss_seidel_radius_factor * d_prox;
  }
  DecentralizedResult r = solveDecentralized(sub, options, sweeps, warm);
  record.gauss_seidel = true;
  record.sweeps = static_cast<int>(r.sweeps.size());
  for (const auto& entry : r.result.log) record.sweep_potentials.push_back(entry.cost);
  record.result = std::move(r.result);
  if (d.certify_gauss_seidel && std::isfinite(record.result.cost)) {
    SolverOptions certificate = options;
    certificate.tolerance = std::min(options.tolerance, 1e-9);
    certificate.final_gains = false;
    record.max_gap = certifyNashLocally(sub, record.result.trajectory, certificate).max_gap;
  }
}

// Connected components of the pairs within reach + margin; a pair whose two
// agents were solved together (same owner) stays joined up to reach + 2 margin
// (the planner's rule too: interaction_partition.hpp).
std::vector<std::vector<int>> components(const InteractionIndex& index, const std::vector<InteractingPair>& pairs,
                                         double margin, const std::vector<int>& owner) {
  InteractionPartition partition;
  PartitionScratch scratch;
  partitionInteractions(index, pairs, margin, owner, std::vector<bool>(index.game().agentCount(), true), partition,
                        scratch);
  std::vector<std::vector<int>> out(partition.count());
  for (int c = 0; c < partition.count(); ++c) out[c].assign(partition.begin(c), partition.end(c));
  return out;
}

// The joint step: the whole game's iLQR with the block-diagonal backward pass.
DecomposedSolution solveJointStep(const Game& game, const SolverOptions& options,
                                  const DecompositionOptions& decomposition,
                                  const std::vector<Vector>& initial_controls) {
  DecomposedSolution out;
  const InteractionIndex index(game);
  InteractionBlocks blocks(index, decomposition.margin_fraction);
  PotentialIlqr solver(game, options);
  solver.setAgentPartitioner(&blocks);
  out.result = initial_controls.empty() ? solver.solve() : solver.solve(initial_controls);
  DecompositionStats& stats = out.stats;
  stats.threads = 1;
  stats.rounds = 1;
  stats.component_solves = 1;
  stats.merges = blocks.changes();  // partition changes over the iterates
  const auto partition = interactionComponents(game, out.result.trajectory.x, decomposition.margin_fraction);
  stats.components = static_cast<int>(partition.size());
  for (const auto& c : partition) stats.largest_component = std::max<int>(stats.largest_component, c.size());
  return out;
}

}  // namespace

std::vector<std::vector<int>> interactionComponents(const Game& game, const std::vector<Vector>& x,
                                                    double margin_fraction) {
  if (!(std::isfinite(margin_fraction) && margin_fraction >= 0.0)) {
    std::ostringstream msg;
    msg << "interactionComponents: margin_fraction: expected a non-negative number, got " << margin_fraction;
    throw std::invalid_argument(msg.str());
  }
  const InteractionIndex index(game);
  const double margin = margin_fraction * index.maxReach();
  std::vector<InteractingPair> pairs;
  BroadPhaseScratch scratch;
  findInteractingPairs(index, x, margin, pairs, scratch);
  return components(index, pairs, margin, std::vector<int>(game.agentCount(), -1));
}

DecomposedSolution solveDecomposed(const Game& game, const SolverOptions& options,
                                   const DecompositionOptions& decomposition,
                                   const std::vector<Vector>& initial_controls) {
  validateSolverOptions(options);
  validateDecompositionOptions(decomposition);
  if (decomposition.joint_step) return solveJointStep(game, options, decomposition, initial_controls);
  const double start = nowMs();
  const int N = game.agentCount(), K = game.horizon;
  DecomposedSolution out;
  DecompositionStats& stats = out.stats;
  stats.threads = resolveThreads(decomposition.threads);
  stats.max_component_agents = std::max(0, decomposition.max_component_agents);
#ifdef PILQR_CHECK_NO_MALLOC
  // Eigen's malloc switch is one process-wide flag: a guarded solve on one
  // thread would trip a component's setup on another.
  stats.threads = 1;
#endif

  Trajectory combined;
  combined.u = initial_controls.empty() ? std::vector<Vector>(K, Vector::Zero(game.controlDim())) : initial_controls;
  combined.x = rollout(game, combined.u);
  const AgentBlocks blocks(game);
  const std::vector<int>&nx = blocks.stateDims(), &nu = blocks.controlDims();
  const double initial_cost = potentialCostCulled(game, combined);

  // One deadline for every round's component solves (each component's solver shares it).
  Deadline deadline = Deadline::fromOptions(options);
  const SolverOptions shared = deadline.nested(options);
  bool stopped = false;  // rounds left undone: the combined solutions so far are returned
  // Component gains are only worth their backward pass when the joint ones are assembled.
  SolverOptions component_options = shared;
  component_options.final_gains = options.final_gains && double(game.controlDim()) * game.stateDim() * K *
                                                             sizeof(double) <= decomposition.max_gains_bytes;
  const InteractionIndex index(game);
  const double margin = decomposition.margin_fraction * index.maxReach();
  std::vector<int> owner(N, -1);  // agent -> record that holds its current solution
  std::vector<Record> records;
  std::vector<InteractingPair> pairs;
  BroadPhaseScratch scratch;
  std::vector<std::vector<int>> partition;

  for (;;) {
    findInteractingPairs(index, combined.x, 2.0 * margin, pairs, scratch);
    partition = components(index, pairs, margin, owner);
    std::vector<std::vector<int>> dirty;
    for (const auto& c : partition) {
      bool solved = owner[c.front()] >= 0;
      for (int a : c) solved = solved && owner[a] == owner[c.front()];
      if (solved) continue;
      // A component spanning agents solved apart: their solutions met.
      std::vector<int> owners;
      for (int a : c)
        if (owner[a] >= 0) owners.push_back(owner[a]);
      std::sort(owners.begin(), owners.end());
      if (std::unique(owners.begin(), owners.end()) - owners.begin() > 1) ++stats.merges;
      dirty.push_back(c);
    }
    if (dirty.empty()) break;
    if (stats.rounds > 0 && deadline.expired()) {
      stopped = true;
      break;
    }
    if (stats.rounds >= decomposition.max_rounds) {
      stats.joint_fallback = true;
      break;
    }
    ++stats.rounds;
    // Largest first: the pool's threads then finish close together.
    std::sort(dirty.begin(), dirty.end(),
              [](const auto& a, const auto& b) { return a.size() != b.size() ? a.size() > b.size() : a < b; });
    std::vector<Record> solved(dirty.size());
    // A component solved alone gets every thread for its sweeps.
    const int inner_threads = dirty.size() == 1 ? stats.threads : 1;
    parallelFor(static_cast<int>(dirty.size()), stats.threads, [&](int t) {
      const std::vector<int>& agents = dirty[t];
      const Game sub = interactionSubGame(index, agents);
      const std::vector<Vector> warm = blocks.restrictedControls(agents, combined.u);
      solved[t].agents = agents;
      solveComponent(sub, component_options, decomposition, warm, inner_threads, solved[t]);
    });
    stats.component_solves += static_cast<int>(dirty.size());
    for (auto& record : solved) {
      if (record.gauss_seidel) out.sweep_potentials.push_back(record.sweep_potentials);
      const int id = static_cast<int>(records.size());
      const Trajectory& t = record.result.trajectory;
      for (int a : record.agents) owner[a] = id;
      blocks.writeBack(record.agents, t, combined);
      records.push_back(std::move(record));
    }
  }

  SolveResult& result = out.result;
  if (stats.joint_fallback) {
    // The whole game from the combined controls: jointly, or swept above the cap.
    Record whole;
    solveComponent(game, shared, decomposition, combined.u, stats.threads, whole);
    if (whole.gauss_seidel) {
      out.sweep_potentials.push_back(whole.sweep_potentials);
      stats.gauss_seidel_components = 1;
      stats.gauss_seidel_sweeps += whole.sweeps;
      stats.gauss_seidel_max_gap = whole.max_gap;
    }
    result = std::move(whole.result);
    partition = interactionComponents(game, result.trajectory.x, decomposition.margin_fraction);
  } else {
    std::vector<bool> live(records.size(), false);
    for (int a = 0; a < N; ++a) live[owner[a]] = true;
    result.status = SolverStatus::kConverged;
    result.iterations = 0;
    double weighted_sq = 0.0;
    bool finite = true;
    for (std::size_t r = 0; r < records.size(); ++r) {
      const SolveResult& rr = records[r].result;
      result.backward_passes += rr.backward_passes;
      result.forward_passes += rr.forward_passes;
      stats.gauss_seidel_sweeps += records[r].sweeps;
      if (!live[r]) continue;
      if (records[r].gauss_seidel) {
        ++stats.gauss_seidel_components;
        stats.gauss_seidel_max_gap = std::max(stats.gauss_seidel_max_gap, records[r].max_gap);
      }
      if (statusRank(rr.status) > statusRank(result.status)) result.status = rr.status;
      result.iterations = std::max(result.iterations, rr.iterations);
      const double g = rr.stationarity * std::max(1.0, std::abs(rr.cost));
      finite = finite && std::isfinite(g);
      weighted_sq += g * g;
    }
    result.trajectory = std::move(combined);
    result.cost = potentialCostCulled(game, result.trajectory);
    result.stationarity = finite ? std::sqrt(weighted_sq) / std::max(1.0, std::abs(result.cost))
                                 : std::numeric_limits<double>::quiet_NaN();
    if (!std::isfinite(result.cost) && result.status == SolverStatus::kConverged)
      result.status = SolverStatus::kDiverged;
    // The joint measure, as every solver's converged needs it.
    if (result.status == SolverStatus::kConverged && !(result.stationarity <= options.stationarity_tolerance))
      result.status = SolverStatus::kMaxIterations;
    // Out of time with components whose solutions met still unsolved together:
    // never converged, whatever the records say.
    if (stopped && result.status != SolverStatus::kDiverged) result.status = stoppedStatus(deadline);
    if (!stopped && result.status == SolverStatus::kMaxIterations && deadline.expired())
      result.status = stoppedStatus(deadline);
    const double m = game.controlDim(), n = game.stateDim();
    if (options.final_gains && m * n * K * sizeof(double) <= decomposition.max_gains_bytes) {
      // Block diagonal: an agent's gains are zero on the states of agents solved apart.
      result.gains.assign(K, Matrix::Zero(game.controlDim(), game.stateDim()));
      for (std::size_t r = 0; r < records.size(); ++r) {
        if (!live[r] || records[r].result.gains.empty()) continue;
        const auto& agents = records[r].agents;
        std::vector<int> lx(agents.size()), lu(agents.size());
        for (std::size_t s = 0, ox = 0, ou = 0; s < agents.size(); ++s) {
          lx[s] = static_cast<int>(ox);
          lu[s] = static_cast<int>(ou);
          ox += nx[agents[s]];
          ou += nu[agents[s]];
        }
        for (std::size_t a = 0; a < agents.size(); ++a) {
          if (owner[agents[a]] != static_cast<int>(r)) continue;
          for (std::size_t b = 0; b < agents.size(); ++b) {
            if (owner[agents[b]] != static_cast<int>(r)) continue;
            for (int k = 0; k < K; ++k)
              result.gains[k].block(blocks.controlOffset(agents[a]), blocks.stateOffset(agents[b]), nu[agents[a]],
                                    nx[agents[b]]) =
                  records[r].result.gains[k].block(lu[a], lx[b], nu[agents[a]], nx[agents[b]]);
          }
        }
      }
    }
  }
  result.solve_time_ms = nowMs() - start;
  result.log.clear();
  result.log.push_back({0, initial_cost, 0.0, 0.0, 0.0, 0.0});
  result.log.push_back({result.iterations, result.cost, 0.0, 1.0, 0.0, result.solve_time_ms});
  stats.components = static_cast<int>(partition.size());
  for (const auto& c : partition) stats.largest_component = std::max<int>(stats.largest_component, c.size());
  return out;
}

std::vector<int> largestInitialComponent(const Game& game, int max_component_agents) {
  if (game.agentCount() < 2 || game.horizon <= 0 || game.constrained() || !checkPotential(game).is_potential) return {};
  const auto parts = interactionComponents(
      game, rollout(game, std::vector<Vector>(game.horizon, Vector::Zero(game.controlDim()))));
  std::vector<int> largest = *std::max_element(parts.begin(), parts.end(),
                                               [](const auto& a, const auto& b) { return a.size() < b.size(); });
  DecompositionOptions d;
  d.max_component_agents = max_component_agents;
  if (parts.size() <= 1 && !swept(largest.size(), d)) return {};
  if (swept(largest.size(), d)) largest.resize(max_component_agents);
  return largest;
}

std::optional<DecomposedSolution> solveDecomposedIfSplit(const Game& game, const SolverOptions& options,
                                                         const DecompositionOptions& decomposition,
                                                         const std::vector<Vector>& initial_controls) {
  validateSolverOptions(options);
  validateDecompositionOptions(decomposition);
  if (game.agentCount() < std::max(2, decomposition.min_agents) || game.constrained() ||
      !checkPotential(game).is_potential)
    return std::nullopt;
  const std::vector<Vector> u =
      initial_controls.empty() ? std::vector<Vector>(game.horizon, Vector::Zero(game.controlDim())) : initial_controls;
  const auto parts = interactionComponents(game, rollout(game, u), decomposition.margin_fraction);
  if (parts.size() <= 1 && !swept(parts.front().size(), decomposition)) return std::nullopt;
  return solveDecomposed(game, options, decomposition, initial_controls);
}

}  // namespace pilqr
