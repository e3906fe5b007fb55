// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// A receding-horizon planner fed by measured state: the one replan that
// `pilqr mpc`, the Python `pilqr.Planner` and the ROS node all call.
//
// Each update() plans from the joint state it is given (a measurement that
// jumps away from the plan is planned from, not ignored), warm-started by the
// previous plan shifted by the whole plan steps elapsed since the last update.
// A solve that fails, runs out of its time budget without a feasible plan,
// or returns non-finite numbers falls back (fallback_plan.hpp): to the
// previous feasible plan shifted by the elapsed time while it lasts, else to
// a braking plan within the bounds; never to zero controls. Braking is
// decided per agent (the others keep the plan in use; agents a hard pair row
// ties together brake together). Plan::fallback says which (`braking` when
// any agent brakes), and plantReport() what the measured motion did.
//
// Thread-safety: a Planner is not synchronized. update(), setGoal() and
// setActive() must not overlap; call them from one thread, or serialize them
// with a lock of your own. The Plan returned by update() is the planner's own
// storage: read it before the next update(). Separate Planner objects share
// nothing mutable (each copies its game) and may run on separate threads.
//
// Memory: the constructor sizes everything; update(), setGoal() and
// setActive() do not touch the heap (they throw std::invalid_argument, which
// allocates, only on bad input). A decomposed replan (large unconstrained
// potential games) does not either while the partition is unchanged; a
// changed partition builds the new components' solvers (docs/mpc.md).
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "pilqr/game/game.hpp"
#include "pilqr/game/constraint_set.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/decomposition/decomposed_solve.hpp"
#include "pilqr/mpc/fallback_plan.hpp"
#include "pilqr/mpc/plant_report.hpp"
#include "pilqr/sensitivity/online_estimator.hpp"
#include "pilqr/mpc/topology_consistency.hpp"
#include "pilqr/solver/solver_types.hpp"

namespace pilqr {

struct PlannerOptions {
  int plan_horizon = 10;       // steps of the game's dt in each plan
  std::optional<double> rate;  // updates per second (default 1/dt): the period of nextState()
  // Shift the previous plan as each replan's initial guess (false: zero controls).
  bool warm_start = true;
  // solver.time_budget (s, 0: none) bounds each update, from its start to
  // its return (estimation, solve, topology alternatives and fallback);
  // pilqr mpc and the ROS node set it to the period unless told otherwise.
  SolverOptions solver;
  // The share of solver.time_budget the solves leave for what follows them
  // in the update (the plan's copy, the fallback) and for the scheduler: a
  // solve is preempted past any check on a shared machine (docs/mpc.md).
  double budget_reserve = 0.05;
  // The initial plan's budget (s; 0: none, only the iteration caps): see initialPlan().
  double initial_time_budget = 0.0;
  // The previous-plan fallback follows the kept plan from the measured state
  // by its feedback gains (PlanTracker) instead of flying it as solved. Off
  // by default: with noise it helps the doorway's quadrotors (fewer and
  // shallower cylinder penetrations) and hurts bottleneck4's constrained
  // unicycles (gains that ignore the active constraints; docs/mpc.md).
  bool follow_kept_plan = false;
  // A closed loop with noise (m, 0: none): every obstacle, wall (halfplane)
  // and pair distance (times sqrt 2) is planned this much tighter than the
  // scenario's, on top of the clearance between knots, so that a plan on
  // the boundary leaves room for the noise of one period; a road's or a
  // polygon obstacle's margin grows by it times its rows' gradient norm. A
  // replan stopped early (out of time, iterations or outer iterations)
  // whose plan cuts into what it plans by no more than this tightening,
  // and keeps every row of the scenario, is used. A fallback's command is
  // guarded to keep the bounds, and the constraints with this to spare, one
  // step ahead (StepGuard). pilqr mpc: 3 x --noise by default (docs/mpc.md, "Noise").
  double constraint_backoff = 0.0;
  // What plantReport() counts as a collision and a violation.
  PlantReportOptions plant;
  // An unconstrained potential game of at least decomposition.min_agents
  // agents is replanned by decomposition (DecomposedReplanner, docs/mpc.md):
  // false keeps the one dense joint solver.
  bool decompose = true;
  DecompositionOptions decomposition;
  // Plan::gains (dense, m x n per step) is filled by the decomposed replan
  // only up to this many bytes; Plan::gain() works at any size.
  double max_dense_gains_bytes = 4.0 * 1024 * 1024;
  // Online estimation (docs/inverse.md, "Online"): every update first
  // refits these parameters (typically the other agents' goals, speeds or
  // weights) to the window of the last measured states, then plans with the
  // estimates. The planner then replans the whole game jointly (no
  // decomposition), and update() allocates.
  std::optional<OnlineEstimationOptions> estimation;
  // Topology (docs/equilibria.md, "Receding horizon"): count the plans'
  // topology switches (a close pair whose passing order or side flips); with
  // consistency.alternatives > 0 also keep each pair's class across replans
  // unless another is better by consistency.switch_margin (potential games
  // replanned densely). Either makes update() allocate.
  bool track_topology = false;
  TopologyConsistencyOptions consistency;
};

// The plan in use after an update, in the game's joint layout.
struct Plan {
  // The update's t: states[0] is the state measured then (a decomposed
  // replan's previous-plan fallback: that plan's state at its last whole
  // step, less than dt before t).
  double time = 0.0;
  SolverStatus status = SolverStatus::kConverged;  // of this update's solve
  int iterations = 0;
  double solve_time_ms = 0.0;  // the whole update: solve and fallback
  // The CPU time of the updating thread over the same span (the decomposed
  // replan's pool threads not included): solve_time_ms - cpu_time_ms is how
  // long the thread waited, descheduled, on a loaded machine.
  double cpu_time_ms = 0.0;
  // false: the solve was unusable (or every agent had to brake) and `fallback` is in use; true with fallback
  // `braking`: the replan is flown by the agents that did not have to brake.
  bool replanned = false;
  PlanFallback fallback = PlanFallback::kNone;
  std::vector<Vector> states;    // plan_horizon + 1 joint states (n)
  std::vector<Vector> controls;  // plan_horizon joint controls (m)
  // plan_horizon feedback gains (m x n): u = u_k + K_k (x - x_k). A
  // decomposed replan fills them (block diagonal) only up to
  // PlannerOptions::max_dense_gains_bytes, else leaves them empty.
  std::vector<Matrix> gains;

  // Decomposed replans: the interaction graph's components of this update,
  // the largest one's agents, the component solvers built (0: the partition
  // was reused as it was), components merged after their solutions met, and
  // solve rounds. A dense replan reports one component of every agent.
  int components = 1;
  int largest_component = 0;
  int rebuilt_components = 0;
  int merges = 0;
  int rounds = 1;
  // Online estimation: whether this update refitted the parameters (the
  // window was long enough), whether the estimate changed, the refit's
  // time (not in solve_time_ms) and its observation rms.
  bool estimated = false;
  bool estimate_changed = false;
  double estimation_time_ms = 0.0;
  double estimation_rms = 0.0;
  // Decomposed replans: per component, its agents (ascending) and K_k over
  // their controls (rows) and states (columns), in that order.
  struct GainBlock {
    std::vector<int> agents;
    std::vector<Matrix> K;
  };
  std::vector<GainBlock> gain_blocks;
  std::vector<int> gain_block_of;  // per agent: its block, -1: zero gains (inactive)

  // With topology tracking (PlannerOptions::track_topology or consistency):
  // switches counted over all updates so far, this update's switched pairs,
  // the other classes it solved, and whether the plan is one of them
  // (false: the warm replan). solve_time_ms then covers all of this update's solves.
  int topology_switches = 0;
  int switched_pairs = 0;
  int alternatives = 0;
  bool alternative_chosen = false;

  // Per-agent views of one step.
  ConstVectorRef state(const Game& game, int agent, int k) const;
  ConstVectorRef control(const Game& game, int agent, int k) const;
  // Agent's rows of K_k (m_i x n: its controls respond to the joint state).
  // Without dense gains the rows are assembled from the agent's block into
  // the plan's scratch: the reference holds until the next gain() call.
  Eigen::Ref<const Matrix> gain(const Game& game, int agent, int k) const;
  // Agent's command for the next period: its first planned control.
  ConstVectorRef command(const Game& game, int agent) const { return control(game, agent, 0); }

 private:
  mutable Matrix gain_scratch_;
};

class PotentialIlqr;
class IlqGamesSolver;
class ConstrainedIlqr;
class DecomposedReplanner;

class Planner {
 public:
  // Potential iLQR for a potential game, open-loop iLQGames otherwise (an
  // unconstrained potential game of at least decomposition.min_agents agents:
  // by decomposition, one cached Potential iLQR per component); the
  // augmented-Lagrangian Potential iLQR (ConstrainedIlqr) for a constrained
  // potential game: every replan keeps the bounds and hard constraints, its
  // multipliers warm-started from the last replan's, shifted like the plan.
  // A replan that returns constraint_violation keeps the shifted plan, unless it is within the
  // back-off and keeps the scenario's constraints (PlannerOptions::constraint_backoff).
  // Throws std::invalid_argument for a non-positive plan horizon or rate, or
  // a constrained game that is not a potential game.
  Planner(const Game& game, const PlannerOptions& options = {});
  ~Planner();
  Planner(const Planner&) = delete;  // the solvers point into game_
  Planner& operator=(const Planner&) = delete;

  // One warm-started replan from the measured joint state (n entries, finite)
  // at time t (s, non-decreasing; the warm start shifts by floor((t - t_last) / dt)).
  const Plan& update(double t, const ConstVectorRef& measured_state);
  // The initial plan: one solve from `state` at t, before the robots move
  // (at rest, so there is no deadline to meet), with initial_time_budget in
  // place of solver.time_budget. It is the plan in use and the next update's
  // warm start: warm-started replans then take a few iterations where one
  // from zero controls may need hundreds (the doorway case: 166 iterations,
  // over half a second). The next update() at the same t from the same state
  // returns a converged initial plan as it is (0 iterations), so a run whose
  // first replan converges anyway replans exactly as without it. An unusable solve falls back like an update; the
  // plant report and fallbackCounts() do not count it. Optional: without
  // it the first update() plans from zero controls within the replan budget.
  const Plan& initialPlan(double t, const ConstVectorRef& state);

  // A new goal (the agent's full goal state, nx_i entries) for the following
  // updates; the warm start is kept.
  void setGoal(int agent, const ConstVectorRef& goal);
  // An inactive agent drops out of the game: no cost, no coupling to the
  // others, zero controls (its command is zero). It stays in the joint state.
  // Potential games only (throws std::invalid_argument otherwise).
  void setActive(int agent, bool active);
  bool active(int agent) const { return active_[agent]; }

  // The planned joint state `seconds` after the last update's time,
  // interpolated linearly between plan steps (clamped to the plan's end).
  void stateAhead(double seconds, VectorRef out) const;
  // stateAhead(1 / rate): where the plan puts each agent at the next update.
  void nextState(VectorRef out) const { stateAhead(period_, out); }

  const Game& game() const { return game_; }
  const PlannerOptions& options() const { return options_; }
  double period() const { return period_; }  // 1 / rate
  bool started() const { return started_; }
  const Plan& plan() const { return plan_; }
  // The measured states given to update(), against the scenario's hard
  // constraints and bounds (with the commands sent), swept between updates.
  const PlantReport& plantReport() const { return monitor_.report(); }
  // Updates by the fallback they used, indexed by PlanFallback.
  const std::array<int, 3>& fallbackCounts() const { return fallback_counts_; }
  // Online estimation: the parameters and their current values (null / empty without it).
  const OnlineEstimator* estimator() const { return estimator_.get(); }

 private:
  void shiftPlan(int steps);
  void applyActivity();
  // The estimator's values into game_, and the solvers told (objectives
  // re-read; a solver that caches what changed is rebuilt).
  void applyEstimates();
  void buildSolver();
  void commitTopology(double t);
  // The solvers' deadline (absolute, deadline.hpp) for an update that started at `start` (s).
  double solveDeadline(double start, double budget) const;
  const SolveResult& solve(const Vector& x0, double deadline);
  const Plan& replan(double t, const ConstVectorRef& measured_state, bool initial);
  // A replan's result usable as the plan: finite, a best iterate, and (constrained) feasible.
  bool usable(const SolveResult& result) const;
  // An infeasible best iterate within the back-off that keeps the scenario's rows (constraint_backoff).
  bool withinBackoff(const SolveResult& result) const;
  // After an unusable replan: the shifted previous plan while it lasts, else the braking plan.
  void fallBack();
  // follow_kept_plan: the kept plan from the measured state by its gains, where that keeps the scenario's rows.
  void followKeptPlan();

  Game game_;  // the solvers keep a pointer to it: a Planner never moves
  PlannerOptions options_;
  double period_ = 0.0;
  std::unique_ptr<PotentialIlqr> potential_;
  std::unique_ptr<IlqGamesSolver> game_solver_;
  std::unique_ptr<ConstrainedIlqr> constrained_;
  std::unique_ptr<DecomposedReplanner> decomposed_;
  std::unique_ptr<OnlineEstimator> estimator_;
  std::unique_ptr<TopologyConsistency> topology_;
  std::vector<bool> active_;
  Objective potential_objective_, active_objective_;  // the game's potential; with inactive agents zeroed
  std::vector<Vector> warm_;  // plan_horizon joint controls
  Vector x0_;
  Plan plan_;
  bool started_ = false;
  BrakingPlanner braking_;
  PlanTracker tracker_;
  // The last feasible plan, shifted like plan_ (its states and controls as solved): what the
  // previous-plan fallback follows from the measured state.
  std::vector<Vector> kept_states_, kept_controls_;
  // The controls of the last replan out of time without a feasible plan, solved at resume_start_:
  // the next replan's warm start (resume_valid_).
  std::vector<Vector> resume_;
  double resume_start_ = 0.0;
  bool resume_valid_ = false;
  // The last call was initialPlan() and it converged (the next update from the same state and time reuses it).
  bool initial_converged_ = false;
  // The scenario's hard constraints and bounds (without the planner's clearance): a kept plan
  // whose rollout from the measured state breaks one at a knot is not used.
  ConstraintSet scenario_constraints_;
  // A fallback's first control, from the measured state, kept from carrying the next state over a
  // scenario row (bounds exactly, the rest with the back-off to spare).
  StepGuard guard_;
  // The most the back-off tightened a constraint (its rows' units): how far a replan within it may cut in.
  double backoff_tightening_ = 0.0;
  // After an unusable replan: whether following the kept plan from the measured state keeps the scenario's rows.
  bool keptPlanHolds() const;
  // Marks in braking_agents_ each agent whose braking motion, after flying `first` (a joint control from
  // x0_) for a step, would stop less clear of the scenario's rows than braking now (for a replan's own plan,
  // `replanned`: by its own rows only), and every agent a hard pair row ties to a marked one; true when it
  // marked any.
  bool brakeInTime(const Vector& first, bool replanned);
  // Falls back on the braking plan from x0_, for every agent.
  void brake();
  // The braking plan for the agents in braking_agents_ (all of them: brake()); the others keep the plan in use.
  void brakeAgents();
  // The agents on the braking plan while the others fly a plan, until a replan is flown.
  std::vector<char> braking_agents_;
  std::vector<std::pair<int, int>> hard_pairs_;  // agents a hard pair row ties together (they brake together)
  Vector excess_now_, excess_later_;             // brakeInTime's, per agent
  std::vector<Vector> braking_states_, braking_controls_;  // brakeAgents' rollout
  PlantMonitor monitor_;
  // Whole steps the plan in use has been shifted since it was solved; -1: no feasible plan to shift.
  int plan_age_ = -1;
  // The time of the plan's first state (plan_.states[0]): the update that solved it, moved on by the
  // whole steps it has been shifted since; at most dt before the last update.
  double plan_start_ = 0.0;
  // The time of plan_.states[0]: the update's, or plan_start_ for a decomposed replan's kept plan.
  double states_start_ = 0.0;
  std::array<int, 3> fallback_counts_{};
};

}  // namespace pilqr
