// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/mpc/topology_consistency.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pilqr/equilibria/guided_start.hpp"
#include "pilqr/ilqr/constrained_ilqr.hpp"
#include "pilqr/ilqr/ilqr.hpp"

namespace pilqr {
namespace {

bool usable(const SolveResult& r) {
  return (r.converged() || r.status == SolverStatus::kMaxIterations) && std::isfinite(r.cost);
}

// The plan's closest pass as a fraction of the pair's reach (its coupling's d_prox or hard distance), over its close
// pairs: below 1 a pair comes closer than the game wants it to; +inf when no pair comes near.
double clearanceOf(const Topology& topology) {
  double clearance = std::numeric_limits<double>::infinity();
  for (const PairTopology& p : topology.pairs)
    if (p.reach > 0.0) clearance = std::min(clearance, p.closest_distance / p.reach);
  return clearance;
}

}  // namespace

TopologyConsistency::TopologyConsistency(const Game& plan_game, const SolverOptions& solver,
                                         const TopologyConsistencyOptions& options)
    : game_(plan_game),
      options_(options),
      solver_options_(solver),
      index_(plan_game),
      relaxed_(withoutInteraction(plan_game)),
      memory_(options.forget_after) {
  solver_options_.iteration_observer = nullptr;
  active_.assign(game_.agentCount(), true);
  if (options_.alternatives <= 0) return;
  free_solver_ = std::make_unique<PotentialIlqr>(relaxed_, solver_options_);
  SolverOptions guide_options = solver_options_;
  guide_options.max_iterations = std::max(1, options_.guide_iterations);
  guide_options.tolerance = 1e-3;
  guide_options.final_gains = false;
  guide_solver_ = std::make_unique<GuidedStartSolver>(relaxed_, guide_options);
  if (game_.constrained()) constrained_ = std::make_unique<ConstrainedPotentialIlqr>(game_, solver_options_);
  else plain_ = std::make_unique<PotentialIlqr>(game_, solver_options_);
  objective_ = Objective::potential(game_);
}

TopologyConsistency::~TopologyConsistency() = default;

void TopologyConsistency::setActivity(const Objective& objective, const std::vector<bool>& active) {
  active_ = active;
  objective_ = objective;
  if (plain_) {
    plain_->setObjective(objective);
    plain_->setControlledAgents(active);
  }
  if (constrained_) {
    constrained_->setObjective(objective);
    constrained_->setControlledAgents(active);
  }
  if (free_solver_) free_solver_->setControlledAgents(active);
  if (guide_solver_) guide_solver_->setControlledAgents(active);
}

const SolveResult& TopologyConsistency::solveAlternative(const std::vector<Vector>& start) {
  if (constrained_) return constrained_->solve(start);
  return plain_->solve(start);
}

const SolveResult* TopologyConsistency::choose(double t, const Vector& x0, const SolveResult* warm,
                                              double warm_potential, double deadline) {
  (void)t;
  chosen_ = -1;
  chose_alternative_ = false;
  alternatives_solved_ = 0;
  solved_.clear();
  multipliers_.clear();
  if (options_.alternatives <= 0) return warm;

  // The replan's deadline (the options' own and their stop request too), shared by every solve below.
  SolverOptions limit = solver_options_;
  limit.time_budget = 0.0;
  limit.deadline = std::min(limit.deadline, deadline);
  Deadline replan = Deadline::fromOptions(limit);
  if (replan.expired()) return warm;
  free_solver_->setDeadline(limit.deadline);
  guide_solver_->setDeadline(limit.deadline);
  if (plain_) plain_->setDeadline(limit.deadline);
  if (constrained_) {
    SolverOptions constrained = solver_options_;
    constrained.deadline = limit.deadline;
    constrained_->setOptions(constrained);
  }
  free_solver_->setInitialState(x0);
  const SolveResult free_paths = free_solver_->solve();
  const std::vector<PairConflict> conflicts =
      findConflicts(index_, free_paths.trajectory.x, options_.topology.close_factor);
  if (conflicts.empty()) return warm;

  TurnPattern warm_pattern;
  if (warm) warm_pattern = patternOf(classifyTopology(index_, warm->trajectory.x, options_.topology), conflicts);
  const TurnPattern kept = memory_.pattern(conflicts, warm_pattern);
  // Before anything is committed, a wider look: the plan chosen then is kept.
  const int budget = memory_.empty() ? std::max(options_.alternatives, options_.first_alternatives) : options_.alternatives;
  const std::vector<TurnPattern> patterns = candidatePatterns(conflicts, budget + 1, kept);

  if (plain_) plain_->setInitialState(x0);
  if (constrained_) constrained_->setInitialState(x0);
  guide_solver_->setInitialState(x0);
  for (const TurnPattern& pattern : patterns) {
    if (warm && pattern == warm_pattern) continue;  // the warm replan is this class's plan
    if (replan.expired()) break;  // the replan's budget is spent: the alternatives solved so far
    std::vector<Vector> start =
        guide_solver_->solve(free_paths.trajectory.x, free_paths.trajectory.u, conflicts, pattern, options_.guide)
            .trajectory.u;
    for (int i = 0; i < game_.agentCount(); ++i)
      if (!active_[i])
        for (Vector& u : start) u.segment(game_.controlOffset(i), game_.agents[i].dynamics->controlDim()).setZero();
    const SolveResult& result = solveAlternative(start);
    ++alternatives_solved_;
    if (!usable(result)) continue;
    solved_.push_back(result);
    if (constrained_) multipliers_.push_back(constrained_->lagrangian().multipliers());
  }

  // The kept class's best plan, and the best of all. Nothing committed yet
  // (the first replans): the best plan outright, the warm one on a tie.
  struct Candidate {
    const SolveResult* result;
    double potential;
    int index;  // into solved_, -1: the warm replan
    bool kept;
    double clearance;  // clearanceOf its topology
  };
  const bool committed = !memory_.empty();
  std::vector<Candidate> candidates;
  auto candidate = [&](const SolveResult& r, double potential, int index) {
    const Topology topology = classifyTopology(index_, r.trajectory.x, options_.topology);
    return Candidate{&r, potential, index, committed && memory_.differences(topology) == 0, clearanceOf(topology)};
  };
  if (warm) candidates.push_back(candidate(*warm, warm_potential, -1));
  for (size_t s = 0; s < solved_.size(); ++s)
    candidates.push_back(candidate(solved_[s], potentialOf(solved_[s]), static_cast<int>(s)));
  if (candidates.empty()) return warm;
  const Candidate* best = nullptr;
  const Candidate* best_kept = nullptr;
  auto lower = [](const Candidate& c, const Candidate* than) {
    return !than || c.potential < than->potential - 1e-6 * std::max(1.0, std::abs(than->potential));
  };
  for (const Candidate& c : candidates) {
    if (lower(c, best)) best = &c;
    if (c.kept && lower(c, best_kept)) best_kept = &c;
  }
  // No plan of the kept class (its equilibrium is gone): the warm replan, unless another is better by the margin.
  const Candidate* baseline = best_kept ? best_kept : (committed && warm ? &candidates.front() : best);
  const Candidate* pick = baseline;
  if (best != baseline && best->potential < baseline->potential -
                                                options_.switch_margin * std::max(1.0, std::abs(baseline->potential)))
    pick = best;
  // Safety before consistency: a pick that brings a pair inside its reach yields to the best plan that keeps a
  // berth wider by safety_margin (of the reach), whatever its class and potential. The first knot is the
  // measured state, the same in every plan, so it never makes one plan safer than another.
  if (pick->clearance < 1.0) {
    const Candidate* safer = nullptr;
    for (const Candidate& c : candidates)
      if (c.clearance >= pick->clearance + options_.safety_margin && lower(c, safer)) safer = &c;
    if (safer) pick = safer;
  }
  chosen_ = pick->index;
  chose_alternative_ = pick->index >= 0;
  return pick->result;
}

double TopologyConsistency::potentialOf(const SolveResult& result) const { return result.cost; }

const std::vector<Vector>* TopologyConsistency::chosenMultipliers() const {
  if (!constrained_ || chosen_ < 0 || chosen_ >= static_cast<int>(multipliers_.size())) return nullptr;
  return &multipliers_[chosen_];
}

int TopologyConsistency::commit(double t, const std::vector<Vector>& states) {
  last_topology_ = classifyTopology(index_, states, options_.topology);
  return memory_.commit(last_topology_, t);
}

}  // namespace pilqr
