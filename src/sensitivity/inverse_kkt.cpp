// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/sensitivity/inverse_kkt.hpp"

#include <Eigen/QR>
#include <cmath>

#include "pilqr/game/constraint_set.hpp"
#include "pilqr/sensitivity/cross_terms.hpp"
#include "pilqr/sensitivity/equilibrium_solve.hpp"
#include "pilqr/sensitivity/objective_derivatives.hpp"
#include "pilqr/sensitivity/observation_guess.hpp"
#include "pilqr/sensitivity/partly_nonnegative_least_squares.hpp"
#include "pilqr/sensitivity/trajectory_dynamics.hpp"

namespace pilqr {
namespace {

// The observed joint states at every knot (duplicates averaged).
std::vector<Vector> observedStates(const Game& game, const ObservationSet& obs) {
  std::vector<Vector> x(game.horizon + 1, Vector::Zero(game.stateDim()));
  std::vector<Vector> count(game.horizon + 1, Vector::Zero(game.stateDim()));
  for (const auto& o : obs.items) {
    const int k = static_cast<int>(std::round(o.knot));
    if (std::abs(o.knot - k) > 1e-12) continue;
    for (std::size_t e = 0; e < o.entries.size(); ++e) {
      const int s = game.stateOffset(o.agent) + o.entries[e];
      x[k](s) += o.value(e);
      count[k](s) += 1.0;
    }
  }
  for (int k = 0; k <= game.horizon; ++k) x[k] = x[k].cwiseQuotient(count[k]);
  return x;
}

// The controls that best carry each observed state to the next (Gauss-Newton on F(x_k, u) = x_{k+1}, from the
// previous step's controls). A map that is periodic in u has other roots (a bicycle's tan(delta): delta + pi
// moves it the same), whose first-order conditions are not the observed equilibrium's, and a full step can
// jump to one: each step moves an entry by at most half of max(1, |u_a|) and is backtracked until it lowers
// the mismatch, so the root found is the one continuous with the start.
std::vector<Vector> recoveredControls(const Game& game, const std::vector<Vector>& x) {
  JointDynamics dynamics(game);
  std::vector<Vector> u(game.horizon, Vector::Zero(game.controlDim()));
  for (int i = 0; i < game.agentCount(); ++i) {
    const int nx = dynamics.stateDim(i), nu = dynamics.controlDim(i);
    const int ox = dynamics.stateOffset(i), ou = dynamics.controlOffset(i);
    DiscreteDynamics& F = dynamics.agent(i);
    Vector ui = Vector::Zero(nu), trial(nu), next(nx);
    Matrix A(nx, nx), B(nx, nu);
    for (int k = 0; k < game.horizon; ++k) {
      const Vector xi = x[k].segment(ox, nx), target = x[k + 1].segment(ox, nx);
      F.step(xi, ui, next);
      double mismatch = (target - next).norm();
      for (int iteration = 0; iteration < 60 && mismatch > 0.0; ++iteration) {
        F.linearize(xi, ui, A, B);
        Vector step = B.colPivHouseholderQr().solve(target - next);
        double longest = 0.0;
        for (int a = 0; a < nu; ++a) longest = std::max(longest, std::abs(step(a)) / (0.5 * std::max(1.0, std::abs(ui(a)))));
        if (longest > 1.0) step /= longest;
        double alpha = 1.0, tried = kInf;
        for (; alpha > 1e-6; alpha *= 0.5) {
          trial = ui + alpha * step;
          F.step(xi, trial, next);
          tried = (target - next).norm();
          if (tried < mismatch) break;
        }
        if (!(tried < mismatch)) break;  // rounding reached
        ui = trial;
        mismatch = tried;
        if ((alpha * step).cwiseAbs().maxCoeff() < 1e-13 * (1.0 + ui.cwiseAbs().maxCoeff())) break;
      }
      u[k].segment(ou, nu) = ui;
    }
  }
  return u;
}

// The control entries inside their bounds (k * m + c), after putting the recovered ones within rounding of a
// bound onto it (the solvers' box QP leaves a clamped control exactly there).
std::vector<char> freeControls(const Game& game, std::vector<Vector>& u) {
  const int m = game.controlDim();
  std::vector<char> free(u.size() * m, 1);
  for (int i = 0; i < game.agentCount(); ++i) {
    const Agent& a = game.agents[i];
    if (!a.hasControlBounds()) continue;
    const int ou = game.controlOffset(i);
    for (std::size_t k = 0; k < u.size(); ++k)
      for (int e = 0; e < a.dynamics->controlDim(); ++e) {
        double& v = u[k](ou + e);
        for (const double bound : {a.u_min.size() ? a.u_min(e) : -kInf, a.u_max.size() ? a.u_max(e) : kInf})
          if (std::isfinite(bound) && std::abs(v - bound) <= 1e-7 * (1.0 + std::abs(bound))) {
            v = bound;
            free[k * m + ou + e] = 0;
          }
      }
  }
  return free;
}

struct Conditions {
  Vector residual;      // each objective's gradient w.r.t. its own controls, stacked over the steps
  Matrix columns;       // d residual / d theta
  Matrix multipliers;   // d residual / d mu, one column per active constraint row (empty: none)
};

// A constraint row (ConstraintSet) at a knot k = 1..K.
struct ActiveRow {
  int row = 0, knot = 1;
};

// The rows within `tolerance` of zero or violated along the states: their
// multipliers are unknowns of the start (the stationarity conditions hold
// with them, whatever they are).
std::vector<ActiveRow> activeRows(const ConstraintSet& set, const std::vector<Vector>& x, double tolerance) {
  std::vector<ActiveRow> out;
  for (int k = 1; k < static_cast<int>(x.size()); ++k)
    for (int r = 0; r < set.rowCount(); ++r)
      if (set.value(r, k, x[k]) > -tolerance) out.push_back({r, k});
  return out;
}

// Rows of the agents in `rows_of` only (all when empty), and of the control entries `free` (k * m + c; all when
// empty): a control at its bound meets its condition with a multiplier, which is not observed.
//
// An active row's multiplier mu (>= 0) adds mu grad c_r(x_k) to the costate at
// knot k, and so B_j' A_{j+1}' ... A_{k-1}' mu grad c_r to the conditions of
// every step j < k: its column (a potential game's only; the fit refuses
// constrained open-loop games).
Conditions conditionsAt(const Game& game, const Trajectory& t, const ParameterSet& params, bool open_loop_game,
                        const std::vector<char>& rows_of, const std::vector<char>& free,
                        const ConstraintSet& set = {}, const std::vector<ActiveRow>& active = {}) {
  const int K = game.horizon, n = game.stateDim(), m = game.controlDim(), p = params.size();
  const bool game_kind = equilibriumKindOf(game, open_loop_game) == EquilibriumKind::kOpenLoopGame;
  std::vector<int> roles;
  if (game_kind) {
    for (int i = 0; i < game.agentCount(); ++i) roles.push_back(i);
  } else {
    roles.push_back(-1);
  }
  TrajectoryDynamics dynamics(game);
  dynamics.linearize(t, TrajectoryDynamics::Curvature::kNone);
  Conditions out;
  out.residual.setZero(K * m);
  out.columns.setZero(K * m, p);
  for (int role : roles) {
    ObjectiveDerivatives d(game, objectiveOfRole(game, role));
    d.evaluate(t, false);
    const TrajectoryColumns C = crossTerms(game, role, params, t);
    const int first = role < 0 ? 0 : game.controlOffset(role);
    const int count = role < 0 ? m : game.agents[role].dynamics->controlDim();
    Vector lambda = d.terminal().gx;
    Matrix w = C.x[K];
    for (int k = K - 1; k >= 0; --k) {
      const Vector g = d.stage(k).gu + dynamics.B(k).transpose() * lambda;
      const Matrix G = C.u[k] + dynamics.B(k).transpose() * w;
      out.residual.segment(k * m + first, count) = g.segment(first, count);
      out.columns.block(k * m + first, 0, count, p) = G.middleRows(first, count);
      lambda = d.stage(k).gx + dynamics.A(k).transpose() * lambda;
      w = C.x[k] + dynamics.A(k).transpose() * w;
    }
  }
  out.multipliers.setZero(K * m, static_cast<Eigen::Index>(active.size()));
  for (std::size_t a = 0; a < active.size(); ++a) {
    Vector w = Vector::Zero(n);
    set.addGradient(active[a].row, active[a].knot, t.x[active[a].knot], 1.0, w);
    for (int j = active[a].knot - 1; j >= 0; --j) {
      out.multipliers.col(a).segment(j * m, m) = dynamics.B(j).transpose() * w;
      w = dynamics.A(j).transpose() * w;
    }
  }
  if (rows_of.empty() && free.empty()) return out;
  std::vector<int> kept;
  for (int k = 0; k < K; ++k)
    for (int i = 0; i < game.agentCount(); ++i)
      if (rows_of.empty() || rows_of[i])
        for (int e = 0; e < game.agents[i].dynamics->controlDim(); ++e) {
          const int row = k * m + game.controlOffset(i) + e;
          if (free.empty() || free[row]) kept.push_back(row);
        }
  Conditions selected;
  selected.residual.resize(static_cast<Eigen::Index>(kept.size()));
  selected.columns.resize(static_cast<Eigen::Index>(kept.size()), p);
  selected.multipliers.resize(static_cast<Eigen::Index>(kept.size()), out.multipliers.cols());
  for (std::size_t r = 0; r < kept.size(); ++r) {
    selected.residual(r) = out.residual(kept[r]);
    selected.columns.row(r) = out.columns.row(kept[r]);
    selected.multipliers.row(r) = out.multipliers.row(kept[r]);
  }
  return selected;
}

// The conditions' residual with the best nonnegative multipliers of the active rows.
double stationarity(const Conditions& c) {
  if (c.multipliers.cols() == 0) return c.residual.norm();
  const PartlyNonnegativeSolution mu = partlyNonnegativeLeastSquares(c.multipliers, -c.residual, 0);
  return (c.residual + c.multipliers * mu.x).norm();
}

constexpr double kActiveTolerance = 1e-3;              // of observed states (a solver's constraint tolerance)
constexpr double kReconstructedActiveTolerance = 5e-2;  // of a reconstruction from noisy positions

}  // namespace

InverseKktResult inverseKktStart(const Game& game, const ObservationSet& obs, const ParameterSet& params,
                                 bool open_loop_game, const std::vector<Vector>& prior_controls, int rounds) {
  InverseKktResult out;
  out.theta = params.values(game);
  std::vector<char> rows_of;
  if (obs.complete(game)) {
    out.trajectory.x = observedStates(game, obs);
    out.trajectory.u = recoveredControls(game, out.trajectory.x);
  } else if (static_cast<int>(prior_controls.size()) == game.horizon) {
    out.reconstructed = true;
    out.trajectory.u = controlsThroughObservations(game, obs, prior_controls, 1e-3, 20);
    out.trajectory.x = rollout(game, out.trajectory.u);
    rows_of.assign(game.agentCount(), 0);
    for (const auto& o : obs.items) rows_of[o.agent] = 1;
  } else {
    out.why_not = "not every state entry of every agent is observed at every knot";
    return out;
  }
  // Controls at a bound: their rows are left out (a reconstruction's too: it keeps the controls within their
  // bounds).
  std::vector<char> free;
  if (game.constrained()) free = freeControls(game, out.trajectory.u);
  // State bounds and hard constraints: the rows active along the trajectory enter with unknown multipliers
  // (a reconstruction only approximates where they bind, hence the wider tolerance).
  const ConstraintSet set(game);
  const std::vector<ActiveRow> active =
      activeRows(set, out.trajectory.x, out.reconstructed ? kReconstructedActiveTolerance : kActiveTolerance);
  out.active_rows = static_cast<int>(active.size());
  const Vector mismatch = observationResidual(game, obs, out.trajectory);
  out.reconstruction_rms = mismatch.size() ? std::sqrt(mismatch.squaredNorm() / mismatch.size()) : 0.0;
  out.applicable = true;
  const Vector lower = params.lowerBounds();
  const Vector scale = params.scales(out.theta);
  const auto conditions = [&](const Vector& theta) {
    return conditionsAt(params.applied(game, theta), out.trajectory, params, open_loop_game, rows_of, free, set,
                        active);
  };
  for (int round = 0; round < rounds; ++round) {
    const Conditions c = conditions(out.theta);
    const double norm = stationarity(c);
    if (round == 0) out.residual_initial = norm;
    out.residual = norm;
    // Unknowns: the step of theta in units of its scale (ParameterSet::scales), then the multipliers in units of their
    // column's norm (>= 0).
    const int p = params.size(), r = static_cast<int>(c.multipliers.cols());
    Matrix system(c.columns.rows(), p + r);
    system.leftCols(p) = c.columns * scale.asDiagonal();
    for (int a = 0; a < r; ++a) {
      const double length = c.multipliers.col(a).norm();
      system.col(p + a) = length > 0.0 ? Vector(c.multipliers.col(a) / length) : Vector(c.multipliers.col(a));
    }
    if (!(system.cwiseAbs().maxCoeff() > 0.0)) break;
    const PartlyNonnegativeSolution solution = partlyNonnegativeLeastSquares(system, -c.residual, p);
    out.rank = std::max(0, solution.rank - solution.passive);
    Vector next = out.theta + scale.cwiseProduct(solution.x.head(p));
    for (int j = 0; j < next.size(); ++j) next(j) = std::max(next(j), lower(j) > -kInf ? lower(j) : next(j));
    const double moved = (next - out.theta).cwiseQuotient(scale).cwiseAbs().maxCoeff();
    out.theta = next;
    if (moved < 1e-12) break;
  }
  out.residual = stationarity(conditions(out.theta));
  return out;
}

}  // namespace pilqr
