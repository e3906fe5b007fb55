// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Receding-horizon planning in closed loop (the paper's Section VI/VII use):
// each replan shifts the previous plan as the warm start, solves from the
// current joint state, applies the first control (or emits the next
// waypoint) to the plant, and records the executed trajectory and every plan.
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pilqr/decomposition/decomposed_solve.hpp"
#include "pilqr/mpc/fallback_plan.hpp"
#include "pilqr/mpc/plant_report.hpp"
#include "pilqr/game/game.hpp"
#include "pilqr/sensitivity/online_estimator.hpp"
#include "pilqr/mpc/topology_consistency.hpp"
#include "pilqr/solver/solver_types.hpp"

namespace pilqr {

struct MpcOptions {
  int plan_horizon = 10;             // steps of dt in each plan
  double duration = 0.0;             // s of simulated time; <= 0: three times the scenario's horizon time
  std::optional<double> rate;        // replans per second; default 1/dt
  double noise = 0.0;                // std. dev. of the plant's Gaussian noise per plant step (units: noise_model's)
  NoiseModel noise_model = NoiseModel::kState;  // on every state entry (m, rad, m/s) or every control entry
  unsigned seed = 1;
  double goal_tolerance = 0.1;       // m: stop when every agent is this close to its goal position
  bool record_plans = true;
  // Shift the previous plan as each replan's initial guess (false: zero controls).
  bool warm_start = true;
  // Model mismatch: the plant's dt is scaled by this (1 = the planner's own model).
  double plant_time_scale = 1.0;
  // solver.time_budget bounds each replan (pilqr mpc: the period unless given).
  SolverOptions solver;
  // Plan once from x0 before the plant moves (Planner::initialPlan), with
  // initial_time_budget (s; 0: none) in place of the replan budget; the
  // first replan then warm-starts from that plan instead of zero controls.
  bool initial_plan = true;
  double initial_time_budget = 0.0;
  bool follow_kept_plan = false;  // PlannerOptions::follow_kept_plan
  // PlannerOptions::constraint_backoff (m); unset: defaultConstraintBackoff (none without noise).
  std::optional<double> constraint_backoff;
  // What the plant report counts as a collision and a violation.
  PlantReportOptions plant;
  // Large unconstrained potential games replan by decomposition (PlannerOptions).
  bool decompose = true;
  DecompositionOptions decomposition;
  // Online estimation (docs/inverse.md, "Online"): the planner refits these
  // parameters to the last measured states at every replan.
  std::optional<OnlineEstimationOptions> estimation;
  // Hidden truth: the plant's agents other than `ego` act by this game (the
  // scenario with other parameters; same agents and dynamics): every replan
  // they take the first controls of its own plan from the same measured
  // state, while the ego agents take the planner's. Their goals are the
  // truth's too. Unset: every agent follows the planner.
  std::optional<Game> truth;
  std::vector<int> ego;
  // Count the plans' topology switches (PlannerOptions::track_topology); with
  // consistency.alternatives > 0 the planner keeps each pair's class (docs/equilibria.md).
  bool track_topology = true;
  TopologyConsistencyOptions consistency;
};

struct MpcPlan {
  int step = 0;
  double time = 0.0;
  SolverStatus status = SolverStatus::kConverged;
  int iterations = 0;
  double solve_time_ms = 0.0;  // the whole replan, fallback included
  double cpu_time_ms = 0.0;    // the replanning thread's CPU time over it (Plan::cpu_time_ms)
  PlanFallback fallback = PlanFallback::kNone;
  int components = 1;          // of the replan's interaction graph (1: dense joint replan)
  int largest_component = 0;
  int switched_pairs = 0;      // pairs whose passing order or side this plan flipped (topology tracking)
  bool alternative = false;    // the plan came from another class's start, not the warm replan
  std::vector<Vector> states;  // joint, plan_horizon + 1 rows
};

// One waypoint of one agent at one replan: the first planned state after the
// current one (what a position-controlled vehicle is sent).
struct Waypoint {
  double time = 0.0;
  int agent = 0;
  double x = 0.0, y = 0.0, z = 0.0, yaw = 0.0;
};

struct MpcRun {
  double dt = 0.0;          // the planner's model step
  double plant_dt = 0.0;    // 1 / rate
  int plan_horizon = 0;
  int steps = 0;            // plant steps executed
  std::vector<Vector> states;    // steps + 1 joint states
  std::vector<Vector> controls;  // steps joint controls
  std::vector<MpcPlan> plans;    // empty unless record_plans
  double time_budget = 0.0;      // s per replan (solver.time_budget; 0: none)
  double constraint_backoff = 0.0;  // m: the hard constraints' tightening for noise (PlannerOptions)
  double noise = 0.0;               // the plant's noise (MpcOptions::noise, noise_model)
  NoiseModel noise_model = NoiseModel::kState;
  // The initial plan (MpcOptions::initial_plan), before the plant's first
  // step; not a replan (not in plans, solve_times_ms or the fallback counts).
  std::optional<MpcPlan> initial_plan;
  std::vector<double> solve_times_ms;  // one per replan
  std::vector<int> iterations;         // one per replan
  std::vector<int> components;         // one per replan: components of its interaction graph
  std::vector<int> largest_components; // one per replan: agents in its largest component
  std::vector<int> rebuilt_components; // one per replan: component solvers built (0: partition reused)
  int over_budget_steps = 0;           // replans whose solve took longer than the period (1 / rate)
  int failed_steps = 0;                // replans whose plan was not flown (a fallback was; see Planner)
  int time_budget_steps = 0;           // replans stopped by solver.time_budget
  int infeasible_steps = 0;            // replans that came back constraint_violation and fell back
  // Topology tracking: switches over the run (pairs whose passing order or
  // side a plan flipped against the one committed to; the first replan only
  // commits), the plant steps where one happened, and replans that took
  // another class's plan. -1: not tracked.
  int topology_switches = -1;
  std::vector<int> switch_steps;
  int alternative_plans = 0;
  int topology_alternatives = 0;  // MpcOptions::consistency: other classes solved per replan
  double switch_margin = 0.0;
  double min_distance = 0.0;           // over executed states, among coupled pairs
  std::array<int, 3> fallbacks{};      // replans by the plan they used, indexed by PlanFallback
  PlantReport plant;                   // the executed states against every hard constraint, swept
  std::vector<bool> reached_goal;      // per agent, at the end
  // Online estimation: the parameters' labels, their values in the truth
  // game (when given), and per replan the estimate after it (rows of the
  // labels' order), the refit's time and whether it ran (the window was long enough).
  std::vector<std::string> estimate_labels;
  Vector estimate_truth;
  // The estimator's settings that shape its estimates: its window and its prior (none: plain least squares).
  int estimate_window = 0;
  std::optional<OnlineEstimationPrior> estimate_prior;  // with the widths it used

  std::vector<Vector> estimates;
  std::vector<double> estimation_times_ms;
  std::vector<char> estimation_ran;
};

// Runs the closed loop. `on_waypoint`, when given, receives every waypoint as
// soon as it is planned (for streaming to a vehicle bridge); `progress` gets
// (simulated time, duration) after each replan.
MpcRun runClosedLoop(const Game& game, const MpcOptions& options,
                     const std::function<void(const Waypoint&)>& on_waypoint = {},
                     const std::function<void(double, double)>& progress = {});

}  // namespace pilqr
