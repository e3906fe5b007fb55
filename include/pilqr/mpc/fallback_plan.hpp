// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The plan a Planner falls back on when a replan fails, or runs out of time
// without a feasible plan (docs/mpc.md, "When a replan fails"): first the
// previous feasible plan, shifted by the time elapsed; once that is used up
// (or there is none), a braking plan from the measured state: every agent
// decelerates along its path to rest (DynamicsModel::brakingControl: a
// kinematic quadrotor holds its position) with controls inside its bounds; a
// car or unicycle steers along the last feasible plan's path while it brakes
// (path_pursuit.hpp). Never zero controls in place of a plan.
#include <string_view>
#include <vector>

#include "pilqr/game/constraint_set.hpp"
#include "pilqr/game/game.hpp"
#include "pilqr/game/trajectory.hpp"
#include "pilqr/mpc/path_pursuit.hpp"

namespace pilqr {

enum class PlanFallback {
  kNone,          // the replan's own plan
  kPreviousPlan,  // the previous feasible plan, shifted by the elapsed time
  kBraking,       // the braking plan from the measured state
};

// "none", "previous_plan", "braking".
std::string_view fallbackName(PlanFallback fallback);

class BrakingPlanner {
 public:
  // The game (which must outlive it) planned over `horizon` steps of its dt.
  BrakingPlanner(const Game& game, int horizon);  // `game` must outlive the planner
  BrakingPlanner(Game&&, int) = delete;
  // Rolls the braking controls out from x0 into states (horizon + 1) and
  // controls (horizon), both already sized. No heap use.
  void plan(const ConstVectorRef& x0, std::vector<Vector>& states, std::vector<Vector>& controls);
  // Agent i's braking control at x_i, scaled into its bounds (written into u_i), steering along its path.
  void brakingControl(int agent, const ConstVectorRef& x, VectorRef u) const;
  // The path to brake along: each agent's positions in a feasible plan's joint states (PathPursuit::setPath).
  // Without one, straight ahead. No heap use.
  void followPath(const std::vector<Vector>& states) { pursuit_.setPath(states); }
  // The largest excess over `rows` (knot 1's, 0 where every row holds) of the braking motion from x0, followed
  // for up to kStoppingSteps steps of dt or until it is at rest: whether braking from there still stops clear
  // of every hard constraint, by `margin` (the noise of one step) added up like a random walk over the steps
  // taken, and along the motion by the walk of the speed (a state bound's row: exactly). With `first` (a
  // joint control), one step of it comes before the braking: whether braking after one more step of a plan
  // still does. Without `pairs`, the rows of one agent only. With `per_agent` (agentCount() entries), also
  // each agent's largest excess: its own rows, and a pair's for both of its agents. No heap use.
  double brakingExcess(const ConstVectorRef& x0, const ConstraintSet& rows, const Vector* first = nullptr,
                       double margin = 0.0, bool pairs = true, Vector* per_agent = nullptr);
  static constexpr int kStoppingSteps = 200;

 private:
  const Game* game_;
  int horizon_;
  JointDynamics dynamics_;
  // How far one-agent row r lies ahead of its agent's motion over the step x_ -> next_, in [0, 1].
  double aheadOfMotion(const ConstraintSet& rows, int r);

  PathPursuit pursuit_;
  Vector x_, next_, u_, gradient_;  // brakingExcess's rollout
};

// The previous plan followed from the measured state by its own feedback:
// u_k = u_k^ref + K_k (x_k - x_k^ref), each agent's control clamped into its
// bounds, rolled out with the game's dynamics. Open loop (the plan's controls
// as they were), noise that moved the plant off the plan stays uncorrected
// for as long as the plan is kept: the doorway's quadrotors drifted 0.3 m
// into a cylinder over 40 kept steps.
class PlanTracker {
 public:
  PlanTracker(const Game& game, int horizon);  // `game` must outlive the tracker
  PlanTracker(Game&&, int) = delete;
  // `gains`: horizon m x n matrices, or empty (open loop). x0 is measured
  // `fraction` (in [0, 1]) of a step after the reference's first state: the
  // reference is read that far along (linear between its knots). Writes
  // states (horizon + 1, from x0) and controls (horizon), both already sized. No heap use.
  void track(const ConstVectorRef& x0, double fraction, const std::vector<Vector>& reference_states,
             const std::vector<Vector>& reference_controls, const std::vector<Matrix>& gains,
             std::vector<Vector>& states, std::vector<Vector>& controls);

 private:
  int horizon_;
  JointDynamics dynamics_;
  Vector lower_, upper_, dx_, reference_;
};

// A fallback's first control is flown from the measured state, which noise
// moved off the state the plan was solved from: from there the plan's control
// can carry the next state over a bound (bottleneck4's double integrators
// exceeded their speed bound by up to 0.027 m/s in kept-plan fallbacks, each
// agent's acceleration as solved for a lower speed). StepGuard changes the
// control as little as it can so that the state one step of dt ahead keeps
// every row: the state bounds exactly (the plant's noise does not carry an
// entry past a bound), the other hard constraints with `margin` to spare (the
// noise of one period). Row by row on the linearized step (the row that
// exceeds most first, a Newton step on it), within the control bounds; where
// one step cannot reach every row (a position row of a second-order model),
// the control that exceeds least: the bounds first (a car that cannot
// reverse is not made to, for a wider berth), then the other constraints.
class StepGuard {
 public:
  // `rows`: the scenario's (they must outlive the guard), evaluated at knot 1.
  StepGuard(const Game& game, const ConstraintSet& rows, double margin);
  StepGuard(Game&&, const ConstraintSet&, double) = delete;
  StepGuard(const Game&, ConstraintSet&&, double) = delete;
  // Moves u (the joint control from the joint state x) in place; agents with
  // `active` false keep theirs (empty: every agent may move). Returns the
  // largest excess left (0: every row kept). No heap use.
  double guard(const ConstVectorRef& x, VectorRef u, const std::vector<bool>& active = {});

 private:
  // How far the state one step ahead exceeds the limits: the bounds' and the constraints' largest excess,
  // and the row to correct first (a bound's before a constraint's; -1: every row kept).
  struct Excess {
    double bound = 0.0, other = 0.0;
    int row = -1;
    double row_excess = 0.0;
    bool betterThan(const Excess& o) const;  // the bounds first, then the constraints
  };
  // Also leaves the state after the step in next_.
  Excess excessOf(const ConstVectorRef& x, const ConstVectorRef& u);

  const ConstraintSet* rows_;
  double margin_;
  JointDynamics dynamics_;
  std::vector<Matrix> A_, B_;  // per agent: the step's Jacobian blocks
  Vector lower_, upper_, next_, gradient_, direction_, best_;
};

}  // namespace pilqr
