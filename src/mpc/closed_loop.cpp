// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/mpc/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "pilqr/geometry/culled_costs.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/mpc/noisy_plant.hpp"
#include "pilqr/mpc/planner.hpp"

namespace pilqr {
namespace {

bool isEgo(const MpcOptions& options, int i) {
  return std::find(options.ego.begin(), options.ego.end(), i) != options.ego.end();
}

// The distance to the goal over the position entries the goal weighs (Q or Qf): a zero weight is "don't care",
// so a goal can be a region (a line across a lane's end, a lane's centre line); an agent that weighs no position
// entry is always there.
double positionError(const Game& game, int i, const Vector& x) {
  const auto& a = game.agents[i];
  const int o = game.stateOffset(i), dim = a.dynamics->positionDim();
  double squared = 0.0;
  for (int d = 0; d < dim; ++d)
    if (a.tracking.Q(d, d) > 0.0 || a.tracking.Qf(d, d) > 0.0) squared += std::pow(x(o + d) - a.tracking.goal(d), 2);
  return std::sqrt(squared);
}

// The options' own contract, checked before any work (each message names its option); the Planner checks
// what it receives. A NaN fails every comparison, hence the negated tests.
void validate(const MpcOptions& o) {
  const auto require = [](bool holds, const char* message) {
    if (!holds) throw std::invalid_argument(message);
  };
  require(o.plan_horizon > 0, "plan_horizon must be a positive number of steps");
  require(std::isfinite(o.duration), "duration must be finite (s; <= 0: three times the scenario's horizon)");
  require(o.noise >= 0.0 && std::isfinite(o.noise), "noise must be a non-negative standard deviation");
  require(o.goal_tolerance > 0.0 && std::isfinite(o.goal_tolerance), "goal_tolerance must be a positive distance (m)");
  require(o.plant_time_scale > 0.0 && std::isfinite(o.plant_time_scale), "plant_time_scale must be positive");
  require(!o.constraint_backoff || (*o.constraint_backoff >= 0.0 && std::isfinite(*o.constraint_backoff)),
          "constraint_backoff must be a non-negative distance (m)");
}

}  // namespace

MpcRun runClosedLoop(const Game& game, const MpcOptions& options,
                     const std::function<void(const Waypoint&)>& on_waypoint,
                     const std::function<void(double, double)>& progress) {
  validate(options);
  const double rate = options.rate.value_or(1.0 / game.dt);
  if (!(rate > 0.0) || !std::isfinite(rate)) throw std::invalid_argument("rate must be positive");
  const double duration = options.duration > 0.0 ? options.duration : 3.0 * game.horizon * game.dt;

  MpcRun run;
  run.dt = game.dt;
  run.plant_dt = 1.0 / rate;
  run.plan_horizon = options.plan_horizon;
  const int H = options.plan_horizon;

  PlannerOptions planner_options;
  planner_options.plan_horizon = H;
  planner_options.rate = rate;
  planner_options.warm_start = options.warm_start;
  planner_options.solver = options.solver;
  planner_options.initial_time_budget = options.initial_time_budget;
  planner_options.follow_kept_plan = options.follow_kept_plan;
  Game plant_game = game;
  plant_game.dt = run.plant_dt * options.plant_time_scale;
  planner_options.constraint_backoff =
      options.constraint_backoff.value_or(defaultConstraintBackoff(plant_game, options.noise_model, options.noise));
  run.constraint_backoff = planner_options.constraint_backoff;
  run.noise = options.noise;
  run.noise_model = options.noise_model;
  run.time_budget = options.solver.time_budget;
  planner_options.plant = options.plant;
  planner_options.decompose = options.decompose;
  planner_options.decomposition = options.decomposition;
  // The hidden truth's agents plan by the truth game, without estimating.
  std::unique_ptr<Planner> truth_planner;
  if (options.truth) {
    if (options.truth->agentCount() != game.agentCount() || options.truth->stateDim() != game.stateDim() ||
        options.truth->controlDim() != game.controlDim())
      throw std::invalid_argument("the truth game must have the scenario's agents and dynamics");
    for (int i : options.ego)
      if (i < 0 || i >= game.agentCount()) throw std::invalid_argument("an ego agent is out of range");
    truth_planner = std::make_unique<Planner>(*options.truth, planner_options);
  }
  planner_options.estimation = options.estimation;
  planner_options.track_topology = options.track_topology;
  planner_options.consistency = options.consistency;
  Planner planner(game, planner_options);
  // Whose goal an agent heads for: the truth's for the agents it moves.
  const auto goalGame = [&](int i) -> const Game& { return truth_planner && !isEgo(options, i) ? *options.truth : game; };
  if (const OnlineEstimator* e = planner.estimator()) {
    for (int j = 0; j < e->parameters().size(); ++j) run.estimate_labels.push_back(e->parameters().label(j));
    if (options.truth) run.estimate_truth = e->parameters().values(*options.truth);
    run.estimate_window = e->options().window;
    run.estimate_prior = e->options().prior;
    if (run.estimate_prior) run.estimate_prior->width = e->priorWidth();
  }
  const bool tracking = options.track_topology || options.consistency.alternatives > 0;
  if (tracking) run.topology_switches = 0;
  run.topology_alternatives = std::max(0, options.consistency.alternatives);
  run.switch_margin = options.consistency.switch_margin;
  NoisyPlant plant(plant_game, options.noise_model, options.noise, options.seed);

  Vector x = game.jointInitialState();
  run.states.push_back(x);
  PlantMonitor monitor(game, run.plant_dt, options.plant);
  monitor.observe(x);
  const int max_steps = static_cast<int>(std::ceil(duration / run.plant_dt - 1e-9));
  Vector next(game.stateDim());

  const auto recordOf = [&](const Plan& plan, int step, double t) {
    MpcPlan record;
    record.step = step;
    record.time = t;
    record.status = plan.status;
    record.iterations = plan.iterations;
    record.solve_time_ms = plan.solve_time_ms;
    record.cpu_time_ms = plan.cpu_time_ms;
    record.fallback = plan.fallback;
    record.components = plan.components;
    record.largest_component = plan.largest_component;
    record.switched_pairs = plan.switched_pairs;
    record.alternative = plan.alternative_chosen;
    record.states = plan.states;
    return record;
  };
  if (options.initial_plan && max_steps > 0) {
    // At rest before the first step: the plan every replan then continues.
    run.initial_plan = recordOf(planner.initialPlan(0.0, x), 0, 0.0);
    if (truth_planner) truth_planner->initialPlan(0.0, x);
  }

  for (int step = 0; step < max_steps; ++step) {
    bool arrived = true;
    for (int i = 0; i < game.agentCount(); ++i)
      arrived = arrived && positionError(goalGame(i), i, x) <= options.goal_tolerance;
    if (arrived) break;

    const double t = step * run.plant_dt;
    const Plan& plan = planner.update(t, x);
    if (const OnlineEstimator* e = planner.estimator()) {
      run.estimates.push_back(e->theta());
      run.estimation_times_ms.push_back(plan.estimation_time_ms);
      run.estimation_ran.push_back(plan.estimated);
    }
    run.solve_times_ms.push_back(plan.solve_time_ms);
    run.iterations.push_back(plan.iterations);
    run.components.push_back(plan.components);
    run.largest_components.push_back(plan.largest_component);
    run.rebuilt_components.push_back(plan.rebuilt_components);
    if (plan.solve_time_ms > 1000.0 * run.plant_dt) ++run.over_budget_steps;
    const bool out_of_time = plan.status == SolverStatus::kTimeBudget;
    if (out_of_time) ++run.time_budget_steps;
    // Failed: the replan's plan was not flown. A best iterate that was (out of time, at the iteration cap,
    // feasible) is a plan, as a fixed iteration count per replan is in real-time MPC.
    if (plan.status != SolverStatus::kConverged && !plan.replanned) ++run.failed_steps;
    // A fallback was flown (one within the back-off is the replan's own plan).
    if (plan.status == SolverStatus::kConstraintViolation && !plan.replanned) ++run.infeasible_steps;
    ++run.fallbacks[static_cast<int>(plan.fallback)];
    if (tracking) {
      if (plan.switched_pairs > 0) run.switch_steps.push_back(step);
      run.topology_switches = plan.topology_switches;
      run.alternative_plans += plan.alternative_chosen ? 1 : 0;
    }
    if (options.record_plans) run.plans.push_back(recordOf(plan, step, t));
    if (on_waypoint) {
      const Vector& target = plan.states[std::min(1, H)];
      for (int i = 0; i < game.agentCount(); ++i) {
        const auto& model = *game.agents[i].dynamics;
        const int o = game.stateOffset(i);
        const auto xi = target.segment(o, model.stateDim());
        on_waypoint({t, i, xi(0), xi(1), model.positionDim() == 3 ? xi(2) : 0.0, model.yaw(xi)});
      }
    }

    Vector u = plan.controls[0];
    if (truth_planner) {
      const Plan& truth_plan = truth_planner->update(t, x);
      for (int i = 0; i < game.agentCount(); ++i)
        if (!isEgo(options, i))
          u.segment(game.controlOffset(i), game.agents[i].dynamics->controlDim()) =
              truth_plan.controls[0].segment(game.controlOffset(i), game.agents[i].dynamics->controlDim());
    }
    plant.step(x, u, next);
    x = next;
    monitor.observe(x, u);
    run.controls.push_back(u);
    run.states.push_back(x);
    ++run.steps;
    if (progress) progress(t + run.plant_dt, duration);
  }

  // Over the broad phase's near pairs (the same value as minPairDistance):
  // every coupling of a large field at every state is O(N^2 K).
  run.min_distance = minPairDistanceCulled(game, run.states);
  // minPairDistance skips the last state; include it for the executed run.
  run.min_distance = std::min(run.min_distance,
                              minPairDistanceCulled(game, std::vector<Vector>(2, run.states.back())));
  run.plant = monitor.report();
  for (int i = 0; i < game.agentCount(); ++i)
    run.reached_goal.push_back(positionError(goalGame(i), i, run.states.back()) <= options.goal_tolerance);
  return run;
}

}  // namespace pilqr
