// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/mpc/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "pilqr/solver/solver_option_table.hpp"
#include "pilqr/mpc/decomposed_replanner.hpp"
#include "pilqr/ilqr/constrained_ilqr.hpp"
#include "pilqr/games/ilqgames.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/core/no_malloc_guard.hpp"
#include "pilqr/game/speed_bound.hpp"
#include "pilqr/solver/solver_common.hpp"

namespace pilqr {
namespace {

using detail::allFinite;

void checkAgent(const Game& game, int agent) {
  if (agent < 0 || agent >= game.agentCount())
    throw std::invalid_argument("agent index " + std::to_string(agent) + " is out of range (the game has " +
                                std::to_string(game.agentCount()) + " agents)");
}

}  // namespace

ConstVectorRef Plan::state(const Game& game, int agent, int k) const {
  return states[k].segment(game.stateOffset(agent), game.agents[agent].dynamics->stateDim());
}

ConstVectorRef Plan::control(const Game& game, int agent, int k) const {
  return controls[k].segment(game.controlOffset(agent), game.agents[agent].dynamics->controlDim());
}

Eigen::Ref<const Matrix> Plan::gain(const Game& game, int agent, int k) const {
  const int nu = game.agents[agent].dynamics->controlDim();
  if (!gains.empty()) return gains[k].middleRows(game.controlOffset(agent), nu);
  // Decomposed: the agent's rows are zero outside its block's states.
  gain_scratch_.setZero(nu, game.stateDim());
  const int b = gain_block_of.empty() ? -1 : gain_block_of[agent];
  if (b < 0) return gain_scratch_;
  const GainBlock& block = gain_blocks[b];
  int row = 0;
  for (int a : block.agents) {
    if (a == agent) break;
    row += game.agents[a].dynamics->controlDim();
  }
  for (std::size_t q = 0, col = 0; q < block.agents.size(); ++q) {
    const int a = block.agents[q], nx = game.agents[a].dynamics->stateDim();
    gain_scratch_.middleCols(game.stateOffset(a), nx) = block.K[k].block(row, col, nu, nx);
    col += nx;
  }
  return gain_scratch_;
}

namespace {

double checkedPeriod(const Game& game, const PlannerOptions& options) {
  if (options.plan_horizon <= 0) throw std::invalid_argument("plan_horizon must be positive");
  validateSolverOptions(options.solver);
  if (options.decompose) validateDecompositionOptions(options.decomposition);
  if (!(options.budget_reserve >= 0.0 && options.budget_reserve < 1.0))
    throw std::invalid_argument("budget_reserve must be in [0, 1)");
  if (!(options.initial_time_budget >= 0.0) || !std::isfinite(options.initial_time_budget))
    throw std::invalid_argument("initial_time_budget must be a non-negative number of seconds");
  if (!(options.constraint_backoff >= 0.0) || !std::isfinite(options.constraint_backoff))
    throw std::invalid_argument("constraint_backoff must be a non-negative distance (m)");
  const double rate = options.rate.value_or(1.0 / game.dt);
  if (!(rate > 0.0) || !std::isfinite(rate)) throw std::invalid_argument("rate must be positive");
  return 1.0 / rate;
}

// The solvers' options: the planner gives them each update's deadline
// (setDeadline), so they have no budget of their own.
SolverOptions withoutBudget(SolverOptions options) {
  options.time_budget = 0.0;
  return options;
}

Game plannedGame(const Game& game, const PlannerOptions& options) {
  Game planned = game;
  planned.horizon = options.plan_horizon;
  return planned;
}

// Between two knots an agent moves up to s = speed x dt, and no constraint is
// checked there: the executed motion cut 4 cm into quad_swap_obstacle's
// cylinder with every knot outside it. Every point of a way of length s lies
// within s/2 of one of its ends, so an obstacle planned s/2 wider keeps the
// whole way out of the scenario's radius, straight or curved. A pair's
// relative way is at most s_a + s_b long: a min_distance is planned
// (s_a + s_b)/2 larger. The margin stops at the agents' starts and goals (a
// plan must begin and may end there). The plant report keeps checking the
// scenario's values.
//
// `backoff` (m, PlannerOptions::constraint_backoff) tightens them further
// for a closed loop with noise: obstacles and walls by `backoff`, a pair's
// distance by sqrt(2) backoff (the difference of two agents' independent
// noises), again stopping at the starts and goals. A constraint kept by a
// footprint's circles (road, polygon_obstacle) has its margin raised by the
// back-off times its rows' largest gradient norm over the whole state at the
// start: the noise moves every entry, and the heading turns the footprint's
// end circles (an obstacle's, a wall's row has gradient norm 1 and a pair's
// sqrt 2: the same rule). onramp_merge with noise 0.02 cut 3 cm over a road
// edge with the road planned as given. Returns the largest tightening by the
// back-off (of the rows' own units).
double addKnotClearance(Game& game, double backoff) {
  double largest = 0.0;
  const auto step = [&game](int i, int dims) { return positionSpeedBound(game.agents[i], dims) * game.dt; };
  const auto planar = [&game](int i) { return game.agents[i].dynamics->positionDim() == 3 ? 3 : 2; };
  for (auto& c : game.constraints) {
    const bool obstacle = c->type() == "obstacle", pair = c->type() == "min_distance";
    const bool wall = c->type() == "halfplane";
    const bool footprint = c->type() == "road" || c->type() == "polygon_obstacle";
    if (!obstacle && !pair && !((wall || footprint) && backoff > 0.0)) continue;
    TermArguments args = c->arguments();
    const std::vector<int>& agents = c->agents();
    double margin = 0.0, room = std::numeric_limits<double>::infinity();
    if (footprint) {
      double scale = 1.0;
      for (int j = 0; j < c->rowCount(); ++j) {
        const Agent& a = game.agents[c->rowAgents(j).a];
        const Vector none;
        Vector gradient = Vector::Zero(a.x0.size()), unused;
        RowGradient g{gradient, unused};
        c->addGradient(j, 1, a.x0, none, 1.0, g);
        scale = std::max(scale, gradient.norm());
        room = std::min(room, -c->value(j, 1, a.x0, none));
        // A goal off the road is a region's marker (a goal that weighs only y), not a place to reach.
        const double at_goal = a.tracking.goal.size() == a.x0.size() ? c->value(j, 1, a.tracking.goal, none) : 1.0;
        if (at_goal <= 0.0) room = std::min(room, -at_goal);
      }
      margin = std::max(0.0, std::min(backoff * scale, room));
      args.with("margin", args.number("margin", 0.0) + margin);
      largest = std::max(largest, margin);
    } else if (wall) {
      // normal . p >= offset: the offset moves inwards by the back-off (the normal has unit length).
      const Vector normal = args.vector("normal");
      const double offset = args.number("offset");
      margin = backoff;
      for (int i : agents) {
        const Agent& a = game.agents[i];
        const int dims = std::min(static_cast<int>(normal.size()), planar(i));
        for (const Vector* x : {&a.x0, &a.tracking.goal})
          if (x->size() >= dims) room = std::min(room, normal.head(dims).dot(x->head(dims)) - offset);
      }
      margin = std::max(0.0, std::min(margin, room));
      args.with("offset", offset + margin);
      largest = std::max(largest, margin);
    } else if (obstacle) {
      const Vector center = args.vector("center");
      const double radius = args.number("radius");
      for (int i : agents) {
        const Agent& a = game.agents[i];
        // The rows' dimension: xy for a 2-entry center or a planar agent.
        const int dims = std::min(static_cast<int>(center.size()), planar(i));
        margin = std::max(margin, 0.5 * step(i, dims) + backoff);
        for (const Vector* x : {&a.x0, &a.tracking.goal})
          if (x->size() >= dims) room = std::min(room, (x->head(dims) - center.head(dims)).norm() - radius);
      }
      margin = std::max(0.0, std::min(margin, room));
      args.with("radius", radius + margin);
      largest = std::max(largest, std::min(margin, backoff));
    } else {
      const double distance = args.number("distance");
      for (std::size_t p = 0; p < agents.size(); ++p)
        for (std::size_t q = p + 1; q < agents.size(); ++q) {
          const Agent &a = game.agents[agents[p]], &b = game.agents[agents[q]];
          const int dims = std::min(planar(agents[p]), planar(agents[q]));
          margin = std::max(margin, 0.5 * (step(agents[p], dims) + step(agents[q], dims)) + std::sqrt(2.0) * backoff);
          const auto gap = [&](const Vector& xa, const Vector& xb) {
            return xa.size() >= dims && xb.size() >= dims ? (xa.head(dims) - xb.head(dims)).norm() - distance
                                                          : std::numeric_limits<double>::infinity();
          };
          room = std::min({room, gap(a.x0, b.x0), gap(a.tracking.goal, b.tracking.goal)});
        }
      margin = std::max(0.0, std::min(margin, room));
      args.with("distance", distance + margin);
      largest = std::max(largest, std::min(margin, std::sqrt(2.0) * backoff));
    }
    if (margin > 0.0) c = makeConstraint(game, c->type(), args, agents);
  }
  return largest;
}

}  // namespace

Planner::Planner(const Game& game, const PlannerOptions& options)
    : game_(plannedGame(game, options)),
      options_(options),
      period_(checkedPeriod(game, options)),
      braking_(game_, options.plan_horizon),
      tracker_(game_, options.plan_horizon),
      scenario_constraints_(game_),
      guard_(game_, scenario_constraints_, options.constraint_backoff),
      monitor_(game_, period_, options.plant) {
  if (options_.estimation) {
    options_.decompose = false;  // the estimates change the game: one joint solver reads them
    // It models the other agents by the scenario's constraints, not the planner's clearance.
    estimator_ = std::make_unique<OnlineEstimator>(game_, *options_.estimation);
  }
  // After monitor_ (and the estimator) took the scenario's constraints: the
  // solvers plan with the clearance. Once: buildSolver() runs again on new estimates.
  if (game_.constrained()) backoff_tightening_ = addKnotClearance(game_, options_.constraint_backoff);
  buildSolver();
  if (options.consistency.alternatives > 0 && !potential_ && !constrained_)
    throw std::invalid_argument(
        decomposed_ ? "keeping the topology across replans needs the dense replan: set decompose to false"
                    : "keeping the topology across replans needs a potential game (this one is solved by iLQGames)");
  if (options.track_topology || options.consistency.alternatives > 0)
    topology_ = std::make_unique<TopologyConsistency>(game_, withoutBudget(options.solver), options.consistency);
  const int H = options.plan_horizon, n = game_.stateDim(), m = game_.controlDim();
  active_.assign(game_.agentCount(), true);
  warm_.assign(H, Vector::Zero(m));
  x0_ = game_.jointInitialState();
  plan_.states.assign(H + 1, x0_);
  plan_.controls.assign(H, Vector::Zero(m));
  kept_states_ = plan_.states;
  kept_controls_ = plan_.controls;
  resume_ = plan_.controls;
  braking_states_ = plan_.states;
  braking_controls_ = plan_.controls;
  braking_agents_.assign(game_.agentCount(), 0);
  excess_now_ = excess_later_ = Vector::Zero(game_.agentCount());
  for (int r = 0; r < scenario_constraints_.rowCount(); ++r) {
    const ConstraintRow& row = scenario_constraints_.row(r);
    const std::pair<int, int> pair(row.agent_a, row.agent_b);
    if (row.agent_b >= 0 && std::find(hard_pairs_.begin(), hard_pairs_.end(), pair) == hard_pairs_.end())
      hard_pairs_.push_back(pair);
  }
  const bool dense_gains = !decomposed_ || static_cast<double>(m) * n * H * sizeof(double) <= options.max_dense_gains_bytes;
  if (dense_gains) plan_.gains.assign(H, Matrix::Zero(m, n));
  plan_.largest_component = game_.agentCount();
}

void Planner::buildSolver() {
  const PotentialCheck check = checkPotential(game_);
  potential_.reset();
  constrained_.reset();
  game_solver_.reset();
  decomposed_.reset();
  if (game_.constrained()) {
    if (!check.is_potential)
      throw std::invalid_argument("constrained games need a potential game: " + check.violations.front() +
                                  "; plan the symmetrized game (each pair's weights averaged)");
    constrained_ = std::make_unique<ConstrainedPotentialIlqr>(game_, withoutBudget(options_.solver));
    // No soft start, even in the first replan: it guards a solve from agents
    // sharing a point, which measured states of a plant never do, and out of
    // a replan's budget it spent all of it (the doorway's soft solution, through
    // both cylinders, used 0.4 s before the first outer iteration).
    constrained_->setSoftStart(false);
    potential_objective_ = Objective::potential(game_);
    active_objective_ = potential_objective_;
  } else if (check.is_potential && options_.decompose &&
             game_.agentCount() >= std::max(2, options_.decomposition.min_agents)) {
    // Never the dense joint solver: its workspace is O(N^2 K).
    decomposed_ = std::make_unique<DecomposedReplanner>(game_, withoutBudget(options_.solver), options_.decomposition,
                                                        options_.max_dense_gains_bytes);
  } else if (check.is_potential) {
    potential_ = std::make_unique<PotentialIlqr>(game_, withoutBudget(options_.solver));
    potential_objective_ = Objective::potential(game_);
    active_objective_ = potential_objective_;
  } else {
    game_solver_ = std::make_unique<IlqGamesSolver>(game_, Equilibrium::kOpenLoop, withoutBudget(options_.solver));
  }
}

void Planner::applyEstimates() {
  const bool was_potential = checkPotential(game_).is_potential;
  estimator_->parameters().apply(game_, estimator_->theta());
  bool rebuild = !game_solver_ && !checkPotential(game_).is_potential;  // one agent's weight made it a game
  rebuild = rebuild || (game_solver_ && checkPotential(game_).is_potential != was_potential);
  for (const auto& p : estimator_->parameters().parameters()) {
    // The solvers keep pointers to an agent's cost terms, and iLQGames each agent's weights.
    if (p.target == ParameterTarget::kAgentTerm) rebuild = true;
    if (game_solver_ && p.target != ParameterTarget::kTracking) rebuild = true;
  }
  if (rebuild) {
    buildSolver();
    if (constrained_ || potential_) applyActivity();
    return;
  }
  if (potential_ || constrained_) {
    potential_objective_ = Objective::potential(game_);  // the weights, read once per objective
    applyActivity();
  }
}

Planner::~Planner() = default;

void Planner::shiftPlan(int steps) {
  // The plan moved `steps` steps into the past; its last entry repeats.
  if (steps <= 0) return;
  const int H = options_.plan_horizon;
  for (int k = 0; k < H; ++k) {
    const int from = std::min(k + steps, H - 1);
    plan_.controls[k] = plan_.controls[from];
    if (!plan_.gains.empty()) plan_.gains[k] = plan_.gains[from];
    for (auto& block : plan_.gain_blocks) block.K[k] = block.K[from];
  }
  for (int k = 0; k <= H; ++k) plan_.states[k] = plan_.states[std::min(k + steps, H)];
  for (int k = 0; k < H; ++k) kept_controls_[k] = kept_controls_[std::min(k + steps, H - 1)];
  for (int k = 0; k <= H; ++k) kept_states_[k] = kept_states_[std::min(k + steps, H)];
  if (constrained_) {
    // Multipliers of knots 1..H move with the plan; the last repeats.
    auto& lambda = constrained_->lagrangian().multipliers();
    for (int k = 0; k < H; ++k) lambda[k] = lambda[std::min(k + steps, H - 1)];
    // The penalty is kept one growth step lower: the shifted multipliers carry
    // most of what it enforced, and a rho the last replan drove high to polish
    // its violation makes the next inner solves stiff; starting afresh instead
    // spends the next replan's budget climbing back to it.
    const SolverOptions& o = constrained_->options();
    auto& lagrangian = constrained_->lagrangian();
    lagrangian.setPenalty(std::max(o.penalty_initial, lagrangian.penalty() / o.penalty_growth));
  }
}

double Planner::solveDeadline(double start, double budget) const {
  if (!(budget > 0.0)) return std::numeric_limits<double>::infinity();
  return start + budget * (1.0 - options_.budget_reserve);
}

const SolveResult& Planner::solve(const Vector& x0, double deadline) {
  if (constrained_) {
    constrained_->setDeadline(deadline);
    constrained_->setInitialState(x0);
    const SolveResult& result = constrained_->solve(warm_);
    // Later replans start from these multipliers (and penalty), shifted,
    // without the soft start; a failed solve's are not kept.
    constrained_->setKeepMultipliers(result.converged() || result.status == SolverStatus::kMaxIterations ||
                                     result.status == SolverStatus::kTimeBudget);
    return result;
  }
  if (potential_) {
    potential_->setDeadline(deadline);
    potential_->setInitialState(x0);
    return potential_->solve(warm_);
  }
  game_solver_->setDeadline(deadline);
  game_solver_->setInitialState(x0);
  return game_solver_->solve(warm_);
}

const Plan& Planner::update(double t, const ConstVectorRef& measured_state) {
  return replan(t, measured_state, false);
}

const Plan& Planner::initialPlan(double t, const ConstVectorRef& state) { return replan(t, state, true); }

const Plan& Planner::replan(double t, const ConstVectorRef& measured_state, bool initial) {
  // The whole update counts against the budget, estimation included.
  const double update_start = detail::nowMs();
  const double cpu_start = threadCpuSeconds();
  const double deadline =
      solveDeadline(1e-3 * update_start, initial ? options_.initial_time_budget : options_.solver.time_budget);
  if (!std::isfinite(t)) throw std::invalid_argument("update time is not finite");
  if (measured_state.size() != game_.stateDim())
    throw std::invalid_argument("measured state has " + std::to_string(measured_state.size()) +
                                " entries; the game's joint state has " + std::to_string(game_.stateDim()));
  for (int i = 0; i < game_.agentCount(); ++i) {
    const auto xi = measured_state.segment(game_.stateOffset(i), game_.agents[i].dynamics->stateDim());
    if (!xi.allFinite()) throw std::invalid_argument("measured state of agent '" + game_.agents[i].name + "' is not finite");
  }
  // Online estimation first: it refits to the window (allocating), and the
  // plan uses its estimates.
  plan_.estimated = plan_.estimate_changed = false;
  if (estimator_) {
    plan_.estimate_changed = estimator_->update(t, measured_state, game_);
    plan_.estimated = estimator_->refitted();
    plan_.estimation_time_ms = estimator_->lastTimeMs();
    plan_.estimation_rms = estimator_->lastRms();
    if (plan_.estimate_changed) applyEstimates();
  }
  // After the checks: their messages allocate. A decomposed replan builds the
  // solvers of new components, so it goes without the guard.
  std::optional<NoMallocGuard> no_malloc;
  if (!decomposed_ && !estimator_ && !topology_) no_malloc.emplace();
  // The measured motion, with the command sent after the last update (none before the initial plan).
  if (!initial) monitor_.observe(measured_state, plan_.controls[0]);
  // The first update from where and when a converged initial plan was made
  // is that plan: solving again from its own solution would only perturb it
  // (and through it, every later replan of a run that needed no initial plan).
  const bool same_as_initial = !initial && initial_converged_ && t == plan_.time && measured_state == x0_;
  initial_converged_ = false;
  if (same_as_initial) {
    plan_.iterations = 0;
    plan_.fallback = PlanFallback::kNone;
    ++fallback_counts_[static_cast<int>(plan_.fallback)];
    if (topology_) commitTopology(t);
    plan_.solve_time_ms = detail::nowMs() - update_start;
    plan_.cpu_time_ms = 1e3 * (threadCpuSeconds() - cpu_start);
    return plan_;
  }
  if (!started_) {
    // Until a solve succeeds, the plan holds the measured state.
    for (auto& x : plan_.states) x = measured_state;
    plan_start_ = states_start_ = t;
  } else {
    // Whole plan steps elapsed since the plan's first state (1e-9: t's
    // rounding). Counted from the plan's own start, not the last update: a
    // plan kept through fallbacks at a rate above 1/dt would otherwise never
    // shift (each update less than dt after the last) and repeat its first control.
    const double elapsed = (t - plan_start_) / game_.dt;
    const int steps = elapsed > 0.0 ? static_cast<int>(std::floor(elapsed + 1e-9)) : 0;
    shiftPlan(steps);
    plan_start_ += steps * game_.dt;
    states_start_ = plan_start_;
    if (plan_age_ >= 0) plan_age_ += steps;
  }
  started_ = true;
  plan_.time = t;
  x0_ = measured_state;

  // The warm start continues, in this order: the last replan if it ran out
  // of time before a feasible plan (its iterate is not flown, but the next
  // replan takes its work up: restarted from the braking or kept plan, the
  // doorway's replans never got further than the first), the kept feasible
  // plan, or the braking plan in use. Between whole steps (a rate above
  // 1/dt) each control blends into the next by the fraction of a step
  // elapsed: a replan half a step in does not start half a step stale.
  const int H = options_.plan_horizon;
  const std::vector<Vector>* source = &plan_.controls;
  double origin = plan_start_;
  if (resume_valid_) {
    source = &resume_;
    origin = resume_start_;
  } else if (plan_age_ >= 0) {
    source = &kept_controls_;
  }
  const double elapsed = std::max(0.0, (t - origin) / game_.dt);
  const int whole = static_cast<int>(std::floor(elapsed + 1e-9));
  const double fraction = std::clamp(elapsed - whole, 0.0, 1.0);
  for (int k = 0; k < H; ++k) {
    const Vector& u = (*source)[std::min(k + whole, H - 1)];
    if (!options_.warm_start) warm_[k].setZero();
    else if (fraction <= 1e-9) warm_[k] = u;
    else warm_[k] = (1.0 - fraction) * u + fraction * (*source)[std::min(k + whole + 1, H - 1)];
  }
  resume_valid_ = false;
  // An inactive agent keeps zero controls (the solver leaves them as given).
  for (int i = 0; i < game_.agentCount(); ++i) {
    if (active_[i]) continue;
    for (auto& u : warm_) u.segment(game_.controlOffset(i), game_.agents[i].dynamics->controlDim()).setZero();
  }

  if (decomposed_) {
    // It writes its plan in place, an unusable component's part being the
    // shifted previous plan rolled out: that fallback while it lasts, then braking.
    decomposed_->setDeadline(deadline);
    decomposed_->solve(x0_, warm_, active_, plan_);
    plan_.fallback = PlanFallback::kNone;
    if (plan_.replanned) {
      plan_age_ = 0;
      plan_start_ = states_start_ = t;
      for (int k = 0; k < options_.plan_horizon; ++k) kept_controls_[k] = plan_.controls[k];
      for (int k = 0; k <= options_.plan_horizon; ++k) kept_states_[k] = plan_.states[k];
      braking_.followPath(kept_states_);
      std::fill(braking_agents_.begin(), braking_agents_.end(), 0);
    } else {
      fallBack();
    }
    if (!initial) ++fallback_counts_[static_cast<int>(plan_.fallback)];
    if (topology_) commitTopology(t);
    plan_.solve_time_ms = detail::nowMs() - update_start;
    plan_.cpu_time_ms = 1e3 * (threadCpuSeconds() - cpu_start);
    return plan_;
  }
  const SolveResult& warm_result = solve(x0_, deadline);
  const SolveResult* chosen = &warm_result;
  if (topology_) {
    const bool warm_usable = usable(warm_result);
    if (const SolveResult* c =
            topology_->choose(t, x0_, warm_usable ? &warm_result : nullptr, warm_result.cost, deadline))
      chosen = c;
    // The next replan's multipliers continue the chosen plan's.
    if (constrained_)
      if (const std::vector<Vector>* lambda = topology_->chosenMultipliers()) {
        auto& own = constrained_->lagrangian().multipliers();
        for (size_t k = 0; k < own.size() && k < lambda->size(); ++k) own[k] = (*lambda)[k];
      }
  }
  const SolveResult& result = *chosen;
  plan_.status = result.status;
  plan_.iterations = result.iterations;
  plan_.replanned = usable(result);
  plan_.fallback = PlanFallback::kNone;
  if (!plan_.replanned) fallBack();
  if (!initial) ++fallback_counts_[static_cast<int>(plan_.fallback)];
  if (!plan_.replanned && result.status == SolverStatus::kTimeBudget && allFinite(result.trajectory.u)) {
    for (int k = 0; k < options_.plan_horizon; ++k) resume_[k] = result.trajectory.u[k];
    resume_start_ = t;
    resume_valid_ = true;
  }
  if (plan_.replanned) {
    plan_age_ = 0;
    plan_start_ = states_start_ = t;
    // Element-wise: the vectors keep their storage.
    for (int k = 0; k < options_.plan_horizon; ++k) kept_controls_[k] = plan_.controls[k] = result.trajectory.u[k];
    for (int k = 0; k <= options_.plan_horizon; ++k) kept_states_[k] = plan_.states[k] = result.trajectory.x[k];
    const bool gains_usable = static_cast<int>(result.gains.size()) == options_.plan_horizon && allFinite(result.gains);
    for (int k = 0; k < options_.plan_horizon; ++k) {
      if (gains_usable) plan_.gains[k] = result.gains[k];
      else plan_.gains[k].setZero();
    }
    braking_.followPath(kept_states_);  // what a later braking plan steers along
    std::fill(braking_agents_.begin(), braking_agents_.end(), 0);
    // Feasible over its horizon is not enough: from where it leads, braking may no longer stop in time.
    if (!initial && brakeInTime(plan_.controls[0], true)) {
      --fallback_counts_[static_cast<int>(PlanFallback::kNone)];
      // Every agent: the replan is not flown. Some: the others fly it.
      plan_.replanned = std::find(braking_agents_.begin(), braking_agents_.end(), 0) != braking_agents_.end();
      brakeAgents();
      ++fallback_counts_[static_cast<int>(plan_.fallback)];
    }
  }
  if (initial) initial_converged_ = plan_.replanned && plan_.status == SolverStatus::kConverged;
  if (topology_) commitTopology(t);
  plan_.solve_time_ms = detail::nowMs() - update_start;  // the whole replan, fallback and topology included
  plan_.cpu_time_ms = 1e3 * (threadCpuSeconds() - cpu_start);
  return plan_;
}

bool Planner::usable(const SolveResult& result) const {
  // The solver's best iterate: converged, at the iteration cap, or out of
  // time; constrained, it must also meet the constraints to tolerance.
  const SolverStatus s = result.status;
  const bool best_iterate = result.converged() || s == SolverStatus::kMaxIterations ||
                            s == SolverStatus::kTimeBudget || s == SolverStatus::kInterrupted;
  if (!allFinite(result.trajectory.u) || !allFinite(result.trajectory.x)) return false;
  // Out of outer iterations short of the tightened constraints: within the back-off it is a plan too.
  if (!best_iterate) return constrained_ && s == SolverStatus::kConstraintViolation && withinBackoff(result);
  if (!constrained_ || result.constraints.max_violation <= options_.solver.constraint_tolerance) return true;
  return withinBackoff(result);
}

bool Planner::withinBackoff(const SolveResult& result) const {
  // A replan stopped early (out of time, at its cap, out of outer
  // iterations) from a measured state that noise pushed into the back-off:
  // it cuts into what it plans by no more than the back-off tightened it (the
  // knot clearance kept) and keeps every row of the scenario (its bounds too)
  // at every knot. That plan starts where the robot is; the kept plan, flown
  // from where the robot no longer is, drifts further in (docs/mpc.md,
  // "Noise"). A road's first knot cannot always get back inside its raised
  // margin within one step: onramp_merge (noise 0.02, seed 3) came back
  // constraint_violation 28 times in a row and braked off the road.
  const double backoff = options_.constraint_backoff;
  if (!(backoff > 0.0) || result.converged() || !(result.constraints.max_violation <= backoff_tightening_))
    return false;
  const double tolerance = options_.plant.tolerance;
  for (int k = 1; k <= options_.plan_horizon; ++k)
    for (int r = 0; r < scenario_constraints_.rowCount(); ++r)
      if (scenario_constraints_.value(r, k, result.trajectory.x[k]) > tolerance) return false;
  for (const Vector& u : result.trajectory.u)
    for (int i = 0; i < game_.agentCount(); ++i) {
      const Agent& a = game_.agents[i];
      const auto ui = u.segment(game_.controlOffset(i), a.dynamics->controlDim());
      if (a.u_min.size() && (a.u_min - ui).maxCoeff() > tolerance) return false;
      if (a.u_max.size() && (ui - a.u_max).maxCoeff() > tolerance) return false;
    }
  return true;
}

bool Planner::keptPlanHolds() const {
  // The knots the kept plan still covers (its shifted tail repeats its last control: an extrapolation).
  const double tolerance = options_.plant.tolerance;
  for (int k = 1; k <= options_.plan_horizon - plan_age_; ++k)
    for (int r = 0; r < scenario_constraints_.rowCount(); ++r)
      if (scenario_constraints_.value(r, k, plan_.states[k]) > tolerance) return false;
  return true;
}

void Planner::fallBack() {
  // The previous feasible plan, already shifted to now, while it still
  // reaches ahead, followed from the measured state by its feedback gains
  // (the decomposed replan's plan is its own: it keeps the shifted plan of
  // an unusable component). Where that rollout breaks one of the scenario's
  // hard constraints at a knot the plan covers, or its feedback runs away
  // (a measurement far off the plan), the plan as it was solved, shifted.
  // Either way the command (the first control, flown from the measured state) is guarded
  // (StepGuard): a control solved for another state can carry the next one over a bound.
  if (plan_age_ >= 0 && plan_age_ < options_.plan_horizon) {
    plan_.fallback = PlanFallback::kPreviousPlan;
    if (!decomposed_) {
      // As solved (a guarded first control of an earlier update is not carried on).
      for (int k = 0; k < options_.plan_horizon; ++k) plan_.controls[k] = kept_controls_[k];
      if (options_.follow_kept_plan) followKeptPlan();
    }
    guard_.guard(x0_, plan_.controls[0], active_);
    // An agent braking keeps braking; the others fly the kept plan unless braking after it would stop less
    // clear (per agent: one car's doomed stop does not hold the others to a plan that leads past theirs).
    const bool braking = std::find(braking_agents_.begin(), braking_agents_.end(), 1) != braking_agents_.end();
    if (braking) brakeAgents();
    if (brakeInTime(plan_.controls[0], false)) brakeAgents();
    return;
  }
  brake();
}

bool Planner::brakeInTime(const Vector& first, bool replanned) {
  // A plan need not end at rest, nor clear of what lies beyond its horizon: brake now when braking one
  // step later would stop less clear of the scenario's constraints than braking now (a car 20 m/s fast
  // behind a stalled one, its plans solved over 3 s, ran into it braking at their end). Clear by the noise
  // the stop adds up (the back-off, grown over its steps). A replan's own plan is judged by each agent's
  // own rows: two agents crossing are kept apart by passing, not by both braking where they are.
  // Each agent by its own excess: a merge whose lead car could no longer stop before an obstacle kept all
  // three cars on their kept plans (the lead's excess shrank a little each step), and the merging car, which
  // could still stop, ran 0.22 m into it (tests/data/onramp_merge_blocked.yaml).
  if (decomposed_ || scenario_constraints_.rowCount() == 0) return false;
  const double margin = options_.constraint_backoff;
  const bool pairs = !replanned;
  braking_.brakingExcess(x0_, scenario_constraints_, nullptr, margin, pairs, &excess_now_);
  braking_.brakingExcess(x0_, scenario_constraints_, &first, margin, pairs, &excess_later_);
  bool marked = false;
  for (int i = 0; i < game_.agentCount(); ++i)
    if (!braking_agents_[i] && excess_later_(i) > std::max(excess_now_(i), options_.plant.tolerance)) {
      braking_agents_[i] = 1;
      marked = true;
    }
  // A pair kept apart by a hard row brakes together: one braking while the other flies on closes the pair.
  for (bool grew = marked; grew;) {
    grew = false;
    for (const auto& [a, b] : hard_pairs_)
      if (braking_agents_[a] != braking_agents_[b]) {
        braking_agents_[a] = braking_agents_[b] = 1;
        grew = true;
      }
  }
  return marked;
}

void Planner::brakeAgents() {
  if (std::find(braking_agents_.begin(), braking_agents_.end(), 0) == braking_agents_.end()) {
    brake();
    return;
  }
  // The braking rollout is per agent (the dynamics are), so its rows for the braking agents replace theirs. Its
  // states start at the update's time; the kept plan's may lie up to a step before it (a rate above 1/dt).
  plan_.fallback = PlanFallback::kBraking;
  braking_.plan(x0_, braking_states_, braking_controls_);
  const int H = options_.plan_horizon;
  for (int i = 0; i < game_.agentCount(); ++i) {
    if (!braking_agents_[i]) continue;
    const int o = game_.stateOffset(i), n = game_.agents[i].dynamics->stateDim();
    const int c = game_.controlOffset(i), m = game_.agents[i].dynamics->controlDim();
    for (int k = 0; k <= H; ++k) plan_.states[k].segment(o, n) = braking_states_[k].segment(o, n);
    for (int k = 0; k < H; ++k) {
      // The next replan's warm start, and the next fallback's start, for this agent: braking.
      plan_.controls[k].segment(c, m) = kept_controls_[k].segment(c, m) = braking_controls_[k].segment(c, m);
      if (!plan_.gains.empty()) plan_.gains[k].middleRows(c, m).setZero();
    }
  }
  guard_.guard(x0_, plan_.controls[0], active_);
}

void Planner::brake() {
  std::fill(braking_agents_.begin(), braking_agents_.end(), 1);
  plan_.fallback = PlanFallback::kBraking;
  plan_age_ = -1;
  plan_start_ = states_start_ = plan_.time;
  braking_.plan(x0_, plan_.states, plan_.controls);
  guard_.guard(x0_, plan_.controls[0], active_);
  for (auto& K : plan_.gains) K.setZero();
  for (auto& block : plan_.gain_blocks)
    for (auto& K : block.K) K.setZero();
}

void Planner::followKeptPlan() {
  const double fraction = (plan_.time - plan_start_) / game_.dt;
  tracker_.track(x0_, fraction, kept_states_, kept_controls_, plan_.gains, plan_.states, plan_.controls);
  states_start_ = plan_.time;
  bool tame = true;
  for (const Vector& u : plan_.controls) tame = tame && detail::withinLimits(u, options_.solver);
  for (const Vector& x : plan_.states) tame = tame && detail::withinLimits(x, options_.solver);
  if (tame && keptPlanHolds()) return;
  for (int k = 0; k < options_.plan_horizon; ++k) plan_.controls[k] = kept_controls_[k];
  for (int k = 0; k <= options_.plan_horizon; ++k) plan_.states[k] = kept_states_[k];
  states_start_ = plan_start_;
}

void Planner::commitTopology(double t) {
  plan_.switched_pairs = topology_->commit(t, plan_.states);
  plan_.topology_switches = topology_->switches();
  plan_.alternatives = topology_->alternativesSolved();
  plan_.alternative_chosen = topology_->choseAlternative();
}

void Planner::setGoal(int agent, const ConstVectorRef& goal) {
  checkAgent(game_, agent);
  auto& tracking = game_.agents[agent].tracking;
  if (goal.size() != tracking.goal.size())
    throw std::invalid_argument("goal of agent '" + game_.agents[agent].name + "' needs " +
                                std::to_string(tracking.goal.size()) + " entries, got " + std::to_string(goal.size()));
  if (!goal.allFinite()) throw std::invalid_argument("goal of agent '" + game_.agents[agent].name + "' is not finite");
  [[maybe_unused]] const NoMallocGuard no_malloc;
  tracking.goal = goal;  // the solvers read the goal from game_ at each evaluation
  if (decomposed_) decomposed_->goalChanged(agent);  // and from their sub-games
}

void Planner::setActive(int agent, bool active) {
  checkAgent(game_, agent);
  if (!potential_ && !constrained_ && !decomposed_)
    throw std::invalid_argument("setActive needs a potential game (this one is solved by iLQGames)");
  active_[agent] = active;
  // Decomposed: an inactive agent joins no component (zero controls, no
  // couplings), which the next update's partition takes into account.
  if (!decomposed_) applyActivity();
}

void Planner::applyActivity() {
  for (int i = 0; i < game_.agentCount(); ++i)
    active_objective_.agent_scale[i] = active_[i] ? potential_objective_.agent_scale[i] : 0.0;
  for (size_t c = 0; c < game_.couplings.size(); ++c) {
    const auto& pair = game_.couplings[c];
    const bool on = active_[pair.first] && active_[pair.second];
    active_objective_.coupling_weight[c] = on ? potential_objective_.coupling_weight[c] : 0.0;
  }
  if (constrained_) {
    constrained_->setObjective(active_objective_);
    constrained_->setControlledAgents(active_);
    if (topology_) topology_->setActivity(active_objective_, active_);
    return;
  }
  potential_->setObjective(active_objective_);
  potential_->setControlledAgents(active_);
  if (topology_) topology_->setActivity(active_objective_, active_);
}

void Planner::stateAhead(double seconds, VectorRef out) const {
  const int H = options_.plan_horizon;
  // From the plan's first state, which a kept plan has less than dt before the last update.
  const double s = std::clamp((seconds + plan_.time - states_start_) / game_.dt, 0.0, static_cast<double>(H));
  const int k = std::min(static_cast<int>(std::floor(s)), H - 1);
  const double a = s - k;
  out = (1.0 - a) * plan_.states[k] + a * plan_.states[k + 1];
}

}  // namespace pilqr
