// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/decomposition/decentralized.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "pilqr/core/parallel_for.hpp"
#include "pilqr/game/agent_blocks.hpp"
#include "pilqr/geometry/broad_phase.hpp"
#include "pilqr/geometry/culled_costs.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/decomposition/decentralized_neighbours.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/solver/solver_common.hpp"
#include "pilqr/solver/solver_option_table.hpp"
#include "pilqr/game/trajectory.hpp"

namespace pilqr {
namespace {

using detail::nowMs;

int indexIn(const std::vector<int>& sorted, int value) {
  return static_cast<int>(std::lower_bound(sorted.begin(), sorted.end(), value) - sorted.begin());
}

// Agent i's own state trajectory out of the joint one.
std::vector<Vector> ownStates(const Game& game, int i, const std::vector<Vector>& x) {
  std::vector<Vector> out;
  out.reserve(x.size());
  const int o = game.stateOffset(i), n = game.agents[i].dynamics->stateDim();
  for (const auto& xk : x) out.push_back(xk.segment(o, n));
  return out;
}

// Smallest distance over the knots between agent i (own states xi) and the
// other agent of coupling c (from the joint states x).
double distanceTo(const Game& game, const Coupling& c, int i, const std::vector<Vector>& xi,
                  const std::vector<Vector>& x) {
  const int other = c.first == i ? c.second : c.first;
  const int o = game.stateOffset(other);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < x.size(); ++k) {
    double sq = 0.0;
    for (int a = 0; a < c.dim; ++a) {
      const double d = xi[k](a) - x[k](o + a);
      sq += d * d;
    }
    best = std::min(best, sq);
  }
  return std::sqrt(best);
}

// A decision maker: one agent, or a cluster of agents in contact that plan
// together. Its cost is every term that touches it: its agents' tracking
// costs and each pair with one of them, once (for one agent, exactly J_i).
// P minus that cost does not depend on the cluster's controls.
Objective decisionCost(const Game& sub, const std::vector<int>& local) {
  if (local.size() == 1) return Objective::agentCost(sub, local.front());
  Objective o;
  o.agent_scale.assign(sub.agents.size(), 0.0);
  std::vector<char> inside(sub.agents.size(), 0);
  for (int a : local) {
    o.agent_scale[a] = 1.0;
    inside[a] = 1;
  }
  for (const auto& c : sub.couplings)
    o.coupling_weight.push_back(inside[c.first] || inside[c.second] ? 0.5 * (c.weight_first + c.weight_second) : 0.0);
  return o;
}

std::vector<int> localIndices(const std::vector<int>& members, const std::vector<int>& cluster) {
  std::vector<int> local;
  for (int a : cluster) local.push_back(indexIn(members, a));
  return local;
}

// One decision maker's best response to the plans it heard.
struct Plan {
  std::vector<int> cluster;                 // its agents (ascending)
  std::vector<int> heard;                   // the sub-game's agents before any contact re-plan (ascending)
  std::vector<int> members;                 // the sub-game's agents (ascending)
  std::vector<std::vector<Vector>> u, x;    // per cluster agent: K rows of m_i, K + 1 rows of n_i
  std::vector<std::vector<Matrix>> gains;   // per cluster agent: K rows, m_i x (sub-game n)
  double claimed_improvement = 0.0;         // its cost before - after, on its sub-game
  SolverStatus status = SolverStatus::kConverged;
  int iterations = 0, backward_passes = 0, forward_passes = 0, contact_replans = 0;
  bool skipped = false;                     // nothing it heard changed since its last, settled, response
  std::vector<int> heard_versions;          // versions of `heard` when it planned
};

// Cluster agent s's plan as a one-agent trajectory (AgentBlocks writes it back).
Trajectory agentPlan(const Plan& plan, std::size_t s) {
  Trajectory own;
  own.x = plan.x[s];
  own.u = plan.u[s];
  return own;
}

struct Context {
  const Game& game;
  const InteractionIndex& index;  // the sub-games' couplings and the neighbour search, without O(N^2) scans
  const SolverOptions& inner;
  int max_contact_rounds;
  std::vector<std::vector<int>> couplings_of;  // per agent: indices into game.couplings
  AgentBlocks blocks;  // the sub-games' vectors out of the joint ones
};

void bestResponse(const Context& ctx, const Trajectory& plans, Plan& plan) {
  const Game& game = ctx.game;
  plan.members = plan.heard;
  for (int round = 0;; ++round) {
    const Game sub = interactionSubGame(ctx.index, plan.members);
    const std::vector<int> local = localIndices(plan.members, plan.cluster);
    IlqrSolver solver(sub, decisionCost(sub, local), ctx.inner);
    std::vector<bool> controlled(plan.members.size(), false);
    for (int l : local) controlled[l] = true;
    solver.setControlledAgents(controlled);
    const SolveResult& r = solver.solve(ctx.blocks.restrictedControls(plan.members, plans.u));
    plan.iterations += r.iterations;
    plan.backward_passes += r.backward_passes;
    plan.forward_passes += r.forward_passes;
    plan.status = r.status;
    plan.claimed_improvement = r.log.front().cost - r.cost;
    plan.u.assign(local.size(), {});
    plan.x.assign(local.size(), {});
    plan.gains.assign(local.size(), {});
    for (std::size_t s = 0; s < local.size(); ++s) {
      const int li = local[s];
      const int ou = sub.controlOffset(li), mi = sub.agents[li].dynamics->controlDim();
      const int ox = sub.stateOffset(li), ni = sub.agents[li].dynamics->stateDim();
      for (const auto& uk : r.trajectory.u) plan.u[s].push_back(uk.segment(ou, mi));
      for (const auto& xk : r.trajectory.x) plan.x[s].push_back(xk.segment(ox, ni));
      for (const auto& Kk : r.gains) plan.gains[s].push_back(Kk.middleRows(ou, mi));
    }
    if (round >= ctx.max_contact_rounds) break;
    // Agents the new plan meets (within d_prox) but that were not heard: plan again with them.
    std::vector<int> met;
    for (std::size_t s = 0; s < plan.cluster.size(); ++s) {
      const int i = plan.cluster[s];
      for (int c : ctx.couplings_of[i]) {
        const auto& coupling = game.couplings[c];
        const int other = coupling.first == i ? coupling.second : coupling.first;
        if (std::binary_search(plan.members.begin(), plan.members.end(), other)) continue;
        if (distanceTo(game, coupling, i, plan.x[s], plans.x) < coupling.reach()) met.push_back(other);
      }
    }
    if (met.empty()) break;
    ++plan.contact_replans;
    plan.members.insert(plan.members.end(), met.begin(), met.end());
    std::sort(plan.members.begin(), plan.members.end());
    plan.members.erase(std::unique(plan.members.begin(), plan.members.end()), plan.members.end());
  }
}

// The cluster and every agent its old or new plans come within d_prox of:
// beyond d_prox a proximity term is exactly zero, so its cost on that
// sub-game is its exact cost in the whole game.
std::vector<int> contactSet(const Context& ctx, const Trajectory& plans, const std::vector<int>& cluster,
                            const std::vector<std::vector<Vector>>* x_new) {
  std::vector<int> members = cluster;
  for (std::size_t s = 0; s < cluster.size(); ++s) {
    const int i = cluster[s];
    const std::vector<Vector> xi_old = ownStates(ctx.game, i, plans.x);
    for (int c : ctx.couplings_of[i]) {
      const auto& coupling = ctx.game.couplings[c];
      const int other = coupling.first == i ? coupling.second : coupling.first;
      const bool near = distanceTo(ctx.game, coupling, i, xi_old, plans.x) < coupling.reach() ||
                        (x_new && distanceTo(ctx.game, coupling, i, (*x_new)[s], plans.x) < coupling.reach());
      if (near) members.push_back(other);
    }
  }
  std::sort(members.begin(), members.end());
  members.erase(std::unique(members.begin(), members.end()), members.end());
  return members;
}

struct ExactCosts {
  double before = 0.0, after = 0.0;
  // min over the cluster's agents of max(1, |J_i|) before: a change of the
  // cluster's cost is at most that agent's gain, and relative to the
  // cluster's summed cost it would read up to cluster-size times smaller
  // (the joint solver's gapScale, for the same reason).
  double scale = 1.0;
};

// The decision maker's exact cost before and after replacing its plans.
ExactCosts exactCosts(const Context& ctx, const Trajectory& plans, const Plan& plan) {
  const std::vector<int> members = contactSet(ctx, plans, plan.cluster, &plan.x);
  const Game sub = interactionSubGame(ctx.index, members);
  const std::vector<int> local = localIndices(members, plan.cluster);
  const ObjectiveEvaluator evaluator(sub, decisionCost(sub, local));
  Trajectory local_plans;  // the sub-game's agents' current plans
  local_plans.x = ctx.blocks.restrictedStates(members, plans.x);
  local_plans.u = ctx.blocks.restrictedControls(members, plans.u);
  const std::vector<Vector>&x = local_plans.x, &u = local_plans.u;
  ExactCosts costs;
  costs.before = evaluator.total(x, u);
  costs.scale = std::numeric_limits<double>::infinity();
  for (int l : local)
    costs.scale = std::min(costs.scale,
                           std::max(1.0, std::abs(ObjectiveEvaluator(sub, Objective::agentCost(sub, l)).total(x, u))));
  if (!std::isfinite(costs.scale)) costs.scale = std::max(1.0, std::abs(costs.before));
  // The decision maker's new plans in place of its current ones.
  const AgentBlocks sub_blocks(sub);
  for (std::size_t s = 0; s < local.size(); ++s) sub_blocks.writeBack({local[s]}, agentPlan(plan, s), local_plans);
  costs.after = evaluator.total(x, u);
  return costs;
}

// Writes agent i's plan into the joint one; whether its controls changed.
bool commit(const AgentBlocks& blocks, Trajectory& plans, int i, const Trajectory& own) {
  const std::vector<int> agent{i};
  const bool changed = blocks.restrictedControls(agent, plans.u) != own.u;
  blocks.writeBack(agent, own, plans);
  return changed;
}

// 3 * (largest d_prox) plus the longest one-step move of any agent's plan.
double automaticRadius(const Game& game, const Trajectory& plans) {
  double d_prox = 0.0;
  for (const auto& c : game.couplings) d_prox = std::max(d_prox, c.reach());
  double step = 0.0;
  for (int i = 0; i < game.agentCount(); ++i) {
    const int o = game.stateOffset(i), p = game.agents[i].dynamics->positionDim();
    for (std::size_t k = 0; k + 1 < plans.x.size(); ++k)
      step = std::max(step, (plans.x[k + 1].segment(o, p) - plans.x[k].segment(o, p)).norm());
  }
  return 3.0 * d_prox + (std::isfinite(step) ? step : 0.0);
}

// Clusters of at most `cap` agents: connected pieces of the contact graph
// (pairs within d_prox on the current plans), grown breadth first from the
// lowest index.
std::vector<std::vector<int>> contactClusters(const InteractionIndex& index, const Trajectory& plans, int cap) {
  const Game& game = index.game();
  const int n = game.agentCount();
  std::vector<std::vector<int>> contact(n);
  if (cap > 1)
    for (int c : contactCouplings(index, plans.x)) {
      contact[game.couplings[c].first].push_back(game.couplings[c].second);
      contact[game.couplings[c].second].push_back(game.couplings[c].first);
    }
  std::vector<int> cluster_of(n, -1);
  std::vector<std::vector<int>> clusters;
  for (int seed = 0; seed < n; ++seed) {
    if (cluster_of[seed] >= 0) continue;
    std::vector<int> members{seed};
    cluster_of[seed] = static_cast<int>(clusters.size());
    for (std::size_t head = 0; head < members.size() && static_cast<int>(members.size()) < cap; ++head)
      for (int j : contact[members[head]])
        if (cluster_of[j] < 0 && static_cast<int>(members.size()) < cap) {
          cluster_of[j] = cluster_of[seed];
          members.push_back(j);
        }
    std::sort(members.begin(), members.end());
    clusters.push_back(std::move(members));
  }
  return clusters;
}

// ||grad_u P|| / max(1, |P|): grad_{u_i} P = grad_{u_i} J_i, each on i's contact sub-game.
double stationarity(const Context& ctx, const Trajectory& plans, double potential) {
  double sq = 0.0;
  for (int i = 0; i < ctx.game.agentCount(); ++i) {
    const std::vector<int> members = contactSet(ctx, plans, {i}, nullptr);
    const Game sub = interactionSubGame(ctx.index, members);
    Trajectory local;
    local.u = ctx.blocks.restrictedControls(members, plans.u);
    local.x = ctx.blocks.restrictedStates(members, plans.x);
    sq += ownCostGradient(sub, local, indexIn(members, i)).squaredNorm();
  }
  return std::sqrt(sq) / std::max(1.0, std::abs(potential));
}

bool normalStop(SolverStatus s) { return s == SolverStatus::kConverged || s == SolverStatus::kMaxIterations; }

// A decision maker's last settled response: skipped while nothing it heard changes.
struct Memo {
  std::vector<int> heard, versions;
};

}  // namespace

std::string decentralizedOptionProblem(const DecentralizedOptions& o) {
  std::ostringstream out;
  if (!std::isfinite(o.communication_radius) || o.communication_radius < 0.0)
    out << "communication_radius: expected a non-negative number (0: automatic), got " << o.communication_radius;
  else if (o.max_sweeps < 1)
    out << "max_sweeps: expected an integer >= 1, got " << o.max_sweeps;
  else if (o.max_contact_rounds < 0)
    out << "max_contact_rounds: expected an integer >= 0, got " << o.max_contact_rounds;
  else if (o.max_cluster_size < 1)
    out << "max_cluster_size: expected an integer >= 1, got " << o.max_cluster_size;
  return out.str();
}

DecentralizedResult solveDecentralized(const Game& game, const SolverOptions& options,
                                       const DecentralizedOptions& decentralized,
                                       const std::vector<Vector>& initial_controls) {
  if (const std::string problem = decentralizedOptionProblem(decentralized); !problem.empty())
    throw std::invalid_argument(problem);
  validateSolverOptions(options);
  const PotentialCheck check = checkPotential(game);
  if (!check.is_potential)
    throw std::invalid_argument("not a potential game: " + check.violations.front() +
                                ". The decentralized sweeps descend the potential, so they need every pair's "
                                "weights equal (--symmetrize solves the symmetrized game)");
  if (game.constrained())
    throw std::invalid_argument(
        "--mode decentralized: the game has bounds or hard constraints, which the decentralized sweeps do not "
        "handle yet; solve it centralized");
  const int K = game.horizon, N = game.agentCount();
  if (!initial_controls.empty() && static_cast<int>(initial_controls.size()) != K)
    throw std::invalid_argument("initial_controls: expected " + std::to_string(K) + " joint controls, got " +
                                std::to_string(initial_controls.size()));
  const double start = nowMs();
  int threads = decentralized.threads;
#ifdef PILQR_CHECK_NO_MALLOC
  threads = 1;  // Eigen's malloc switch is process-wide: one thread's guard would trip another's setup
#endif

  const InteractionIndex index(game);
  // One deadline for every sweep's responses (each response's solver shares it).
  Deadline deadline = Deadline::fromOptions(options);
  const SolverOptions inner = deadline.nested(options);
  bool stopped = false;  // out of time: the plans committed so far (each lowered the potential) are returned
  Context ctx{game, index, inner, decentralized.max_contact_rounds, std::vector<std::vector<int>>(N), AgentBlocks(game)};
  for (std::size_t c = 0; c < game.couplings.size(); ++c) {
    ctx.couplings_of[game.couplings[c].first].push_back(static_cast<int>(c));
    ctx.couplings_of[game.couplings[c].second].push_back(static_cast<int>(c));
  }

  DecentralizedResult out;
  SolveResult& result = out.result;
  Trajectory& plans = result.trajectory;
  plans.u = initial_controls.empty() ? Trajectory::zeros(game).u : initial_controls;
  plans.x = rollout(game, plans.u);
  double potential = potentialCostCulled(game, plans);
  result.log.push_back({0, potential, 0.0, 0.0, 0.0, nowMs() - start});
  // Each agent's gains from its latest committed response, over that response's sub-game.
  std::vector<std::vector<Matrix>> gains(N);
  std::vector<std::vector<int>> gains_members(N);
  std::vector<int> version(N, 0);  // bumped whenever an agent's committed controls change
  std::map<std::vector<int>, Memo> settled;

  result.status = SolverStatus::kMaxIterations;
  for (int sweep = 1; sweep <= decentralized.max_sweeps && !stopped; ++sweep) {
    SweepRecord record;
    record.sweep = sweep;
    const double radius = decentralized.communication_radius > 0.0 ? decentralized.communication_radius
                                                                  : automaticRadius(game, plans);
    out.communication_radius = radius;
    const auto adjacency = sweptNeighbours(index, plans.x, radius);
    const auto clusters = contactClusters(index, plans, decentralized.max_cluster_size);
    record.clusters = static_cast<int>(clusters.size());
    // The clusters' graph: two clusters are adjacent when an agent of one hears one of the other.
    std::vector<int> cluster_of(N);
    for (std::size_t c = 0; c < clusters.size(); ++c)
      for (int a : clusters[c]) cluster_of[a] = static_cast<int>(c);
    std::vector<std::vector<int>> cluster_adjacency(clusters.size()), heard(clusters.size());
    for (std::size_t c = 0; c < clusters.size(); ++c) {
      for (int a : clusters[c]) {
        heard[c].push_back(a);
        for (int j : adjacency[a]) {
          heard[c].push_back(j);
          if (cluster_of[j] != static_cast<int>(c)) cluster_adjacency[c].push_back(cluster_of[j]);
        }
      }
      std::sort(heard[c].begin(), heard[c].end());
      heard[c].erase(std::unique(heard[c].begin(), heard[c].end()), heard[c].end());
      std::sort(cluster_adjacency[c].begin(), cluster_adjacency[c].end());
      cluster_adjacency[c].erase(std::unique(cluster_adjacency[c].begin(), cluster_adjacency[c].end()),
                                 cluster_adjacency[c].end());
    }
    const auto classes = colourClasses(cluster_adjacency);
    record.colours = static_cast<int>(classes.size());
    bool all_converged = true;
    for (const auto& members : classes) {
      if (deadline.expired()) {
        stopped = true;
        break;
      }
      std::vector<Plan> responses(members.size());
      for (std::size_t t = 0; t < members.size(); ++t) {
        Plan& p = responses[t];
        p.cluster = clusters[members[t]];
        p.heard = heard[members[t]];
        for (int a : p.heard) p.heard_versions.push_back(version[a]);
        const auto memo = settled.find(p.cluster);
        p.skipped = memo != settled.end() && memo->second.heard == p.heard && memo->second.versions == p.heard_versions;
      }
      // One colour's decision makers hear none of each other: they plan side by side on the same plans.
      parallelFor(static_cast<int>(members.size()), threads, [&](int t) {
        if (!responses[t].skipped) bestResponse(ctx, plans, responses[t]);
      });
      // Committed one at a time against the plans as they stand, so each
      // exact cost change is the potential's change.
      for (Plan& plan : responses) {
        if (plan.skipped) {
          ++record.skipped;
          continue;
        }
        record.inner_iterations += plan.iterations;
        record.contact_replans += plan.contact_replans;
        record.largest_neighbourhood = std::max(record.largest_neighbourhood, static_cast<int>(plan.members.size()));
        result.backward_passes += plan.backward_passes;
        result.forward_passes += plan.forward_passes;
        // Convergence needs every response converged: one at its iteration cap
        // is no best response, only a better plan.
        all_converged = all_converged && plan.status == SolverStatus::kConverged;
        const auto [before, after, scale] = exactCosts(ctx, plans, plan);
        double change = 0.0;
        if (after <= before) {
          for (std::size_t s = 0; s < plan.cluster.size(); ++s) {
            const int i = plan.cluster[s];
            if (commit(ctx.blocks, plans, i, agentPlan(plan, s))) ++version[i];
            gains[i] = std::move(plan.gains[s]);
            gains_members[i] = plan.members;
          }
          change = (before - after) / scale;
        } else {
          // The plan met someone it did not hear (or diverged): keep the old one.
          ++record.rejected;
          change = std::max(0.0, plan.claimed_improvement) / scale;
        }
        record.max_change = std::max(record.max_change, change);
        const bool done = change <= options.tolerance && after <= before && normalStop(plan.status);
        if (done) {
          // Its own agents' versions as they now stand: its own commit does not make it plan again.
          Memo memo{plan.heard, plan.heard_versions};
          for (std::size_t h = 0; h < plan.heard.size(); ++h)
            if (std::binary_search(plan.cluster.begin(), plan.cluster.end(), plan.heard[h]))
              memo.versions[h] = version[plan.heard[h]];
          settled[plan.cluster] = std::move(memo);
        } else {
          settled.erase(plan.cluster);
        }
      }
    }
    const double next = potentialCostCulled(game, plans);
    if (!(next <= potential + 1e-10 * std::max(1.0, std::abs(potential)))) out.potential_monotone = false;
    potential = next;
    record.potential = potential;
    record.time_ms = nowMs() - start;
    out.sweeps.push_back(record);
    result.log.push_back({sweep, potential, 0.0, 1.0, 0.0, record.time_ms});
    result.iterations = sweep;
    if (!std::isfinite(potential)) {
      result.status = SolverStatus::kDiverged;
      break;
    }
    // Converged: no response moved the potential, every one converged, and
    // the joint first-order measure (every solver's) is within tolerance.
    if (!stopped && record.max_change <= options.tolerance && record.rejected == 0 && all_converged) {
      result.stationarity = stationarity(ctx, plans, potential);
      if (result.stationarity <= options.stationarity_tolerance) {
        result.status = SolverStatus::kConverged;
        break;
      }
    }
  }
  if (result.status == SolverStatus::kMaxIterations && (stopped || deadline.expired()))
    result.status = stoppedStatus(deadline);
  result.cost = potential;
  if (result.status != SolverStatus::kConverged)
    result.stationarity = std::isfinite(potential) ? stationarity(ctx, plans, potential)
                                                   : std::numeric_limits<double>::quiet_NaN();
  if (options.final_gains) {
    // Each agent's feedback on the states it planned with, from its latest committed response.
    result.gains.assign(K, Matrix::Zero(game.controlDim(), game.stateDim()));
    for (int i = 0; i < N; ++i) {
      if (static_cast<int>(gains[i].size()) != K) continue;
      const int row = game.controlOffset(i);
      for (int k = 0; k < K; ++k) {
        int col = 0;
        for (int a : gains_members[i]) {
          const int n = game.agents[a].dynamics->stateDim();
          result.gains[k].block(row, game.stateOffset(a), gains[i][k].rows(), n) = gains[i][k].middleCols(col, n);
          col += n;
        }
      }
    }
  }
  result.solve_time_ms = nowMs() - start;
  return out;
}

}  // namespace pilqr
