// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Derivatives of an equilibrium with respect to game parameters, by the
// implicit function theorem on its first-order conditions F(tau, theta) = 0:
//   d tau* / d theta = -(dF/dtau)^-1 dF/dtheta     (docs/inverse.md).
//
// - Potential game, unconstrained (or with controls clamped at their
//   bounds): dF/dtau is the potential's Hessian on the dynamics' tangent
//   space, factored by one backward Riccati pass with mu = 0 (RiccatiLq);
//   a parameter's derivative is one LQ solve (forward mode), a scalar loss's
//   gradient one LQ solve (adjoint mode).
// - Constrained potential game: the KKT system of the active set (the rows
//   within active_tolerance of zero, their multipliers), one sparse solve per
//   parameter or per loss (KktSystem).
// - Open-loop game (not a potential game, or open_loop_game): every player's
//   first-order conditions with its own costate, stacked (KktSystem).
//
// The trajectory given is first polished by Newton's method on the same
// conditions (the solvers stop at ||grad|| ~ 1e-8; the derivatives and a
// finite-difference check need the root to rounding). Where the derivative
// does not exist the report says so instead of returning garbage: a Hessian
// or KKT matrix that is singular or not positive definite (kDegenerate), a
// constraint or bound active with a zero multiplier, whose derivative is
// one-sided (kWeaklyActive), or a trajectory that is no equilibrium (kNotStationary).
#include <string>
#include <vector>

#include "pilqr/game/constraint_set.hpp"
#include "pilqr/sensitivity/equilibrium_solve.hpp"
#include "pilqr/sensitivity/kkt_system.hpp"
#include "pilqr/sensitivity/objective_derivatives.hpp"
#include "pilqr/sensitivity/parameter_set.hpp"
#include "pilqr/sensitivity/riccati_lq.hpp"
#include "pilqr/sensitivity/trajectory_dynamics.hpp"

namespace pilqr {

struct SensitivityOptions {
  // Use the players' stacked conditions even for a potential game (an iLQGames solution).
  bool open_loop_game = false;
  // Newton's method on the first-order conditions before differentiating.
  bool polish = true;
  int max_newton_iterations = 40;
  // A constraint row within this of zero (its own units) is active.
  double active_tolerance = 1e-6;
  // A multiplier (or a clamped control's gradient) at most this times the
  // largest one counts as zero: the constraint is weakly active.
  double weak_multiplier = 1e-7;
  // The polished trajectory is an equilibrium when every first-order
  // condition is at most this (relative to max(1, the largest gradient entry)).
  double stationarity_tolerance = 1e-7;
  bool condition_estimate = true;
};

enum class SensitivityStatus { kOk, kWeaklyActive, kDegenerate, kNotStationary };
std::string_view sensitivityStatusName(SensitivityStatus status);

struct SensitivityReport {
  SensitivityStatus status = SensitivityStatus::kOk;
  std::string message;  // empty when kOk
  EquilibriumKind kind = EquilibriumKind::kPotential;
  double residual_initial = 0.0;  // max |first-order condition| at the trajectory given
  double residual = 0.0;          // ... after polishing
  int newton_iterations = 0;
  double condition = 0.0;         // 1-norm condition estimate of the system (inf: singular; 0: not estimated)
  int active_rows = 0;            // constraint rows (knot, row) held active
  int dependent_rows = 0;         // active rows that the others (and the clamped controls) imply: left out
  int clamped_controls = 0;       // control entries held at a bound
  int weakly_active = 0;          // of those, with a zero multiplier
  // The derivatives exist (kOk or kWeaklyActive: one-sided where weak).
  bool usable() const { return status == SensitivityStatus::kOk || status == SensitivityStatus::kWeaklyActive; }
};

class EquilibriumSensitivity {
 public:
  // `solution`: K + 1 joint states (x[0] is the start) and K controls of an
  // equilibrium of `game`; `multipliers` (optional): a constrained solve's
  // row multipliers at knots 1..K (EquilibriumSolution::multipliers), which
  // pick the active rows together with their values. The game must outlive this object.
  EquilibriumSensitivity(const Game& game, const Trajectory& solution, const SensitivityOptions& options = {},
                         const std::vector<Vector>& multipliers = {});
  EquilibriumSensitivity(Game&&, const Trajectory&, const SensitivityOptions& = {}, const std::vector<Vector>& = {}) =
      delete;

  const SensitivityReport& report() const { return report_; }
  // The polished equilibrium (the states rolled out from its controls).
  const Trajectory& trajectory() const { return t_; }
  // The polished row multipliers at knots 1..K (zero where inactive).
  std::vector<Vector> multipliers() const;

  // Forward mode: d tau* / d theta, one column per entry of the parameters
  // (x[0] is zero). Throws std::logic_error when !report().usable().
  TrajectoryColumns jacobian(const ParameterSet& params) const;
  // Adjoint mode: d L(tau*(theta)) / d theta for a loss with gradient
  // `loss` (one column: dL/dx_k for k = 0..K, dL/du_k), one solve.
  Vector lossGradient(const TrajectoryColumns& loss, const ParameterSet& params) const;
  // The cross terms d(grad_tau F)/d theta that both use (per objective).
  std::vector<TrajectoryColumns> crossTermsOf(const ParameterSet& params) const;

 private:
  // Derivatives, costates and the residual at t_, with the Hessians'
  // ingredients and the dynamics' curvature unless kNone (the residual
  // alone); returns max |residual|.
  double linearize(TrajectoryDynamics::Curvature curvature);
  double gradientScale() const;  // 1 + the largest control gradient entry
  bool factorize();             // the system at the current linearization
  struct NewtonStep {
    std::vector<Vector> du;   // [k]
    std::vector<Vector> dmu;  // [k - 1]
  };
  NewtonStep newtonStep() const;
  void applyStep(const std::vector<Vector>& u, const std::vector<std::vector<double>>& mu, const NewtonStep& step,
                 double alpha);
  // Backtracking on the potential along the step from u; returns the new
  // residual (made to count as lower, since the potential fell), inf when no step lowers it.
  double potentialLineSearch(const std::vector<Vector>& u, const std::vector<Vector>& gradient, const NewtonStep& step,
                             double residual);
  void buildHessians();
  void classifyActivity();
  void pruneDependentRows();
  double conditionEstimate() const;

  const Game* game_;
  SensitivityOptions options_;
  SensitivityReport report_;
  std::vector<int> roles_;  // -1: the potential; i: agent i's J_i
  Trajectory t_;
  ConstraintSet set_;
  std::vector<std::vector<int>> active_;  // [k - 1]: active rows at knot k
  std::vector<std::vector<double>> mu_;   // [k - 1][a]
  std::vector<std::vector<char>> free_;   // [k][a]: control entry free (not at a bound)
  std::vector<std::vector<double>> bound_of_;  // [k][a]: the bound a clamped entry sits on
  TrajectoryDynamics dynamics_;
  std::vector<ObjectiveDerivatives> derivatives_;  // per role
  std::vector<std::vector<Vector>> costate_;       // [o][k], k = 0..K (0 unused)
  std::vector<Vector> control_residual_;           // [k]: the control rows' first-order conditions
  std::vector<Vector> row_residual_;               // [k - 1]: c_r(x_k) of the active rows
  bool prefer_riccati_ = true;  // a potential game without active rows
  bool riccati_ = true;         // the current factorization is the Riccati pass
  std::string riccati_failure_; // why the last Riccati pass failed (empty: it did not)
  LqModel lq_;
  RiccatiLq riccati_solver_;
  KktModel kkt_model_;
  KktSystem kkt_;
};

}  // namespace pilqr
