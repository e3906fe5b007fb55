// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/sensitivity/equilibrium_sensitivity.hpp"

#include <cmath>
#include <stdexcept>

#include "pilqr/sensitivity/condition_estimate.hpp"
#include "pilqr/sensitivity/cross_terms.hpp"
#include "pilqr/sensitivity/message_number.hpp"

namespace pilqr {
namespace {

using detail::messageNumber;

bool atBound(double u, double bound) { return std::isfinite(bound) && std::abs(u - bound) <= 1e-9 * (1.0 + std::abs(bound)); }

double innerProduct(const TrajectoryColumns& a, const TrajectoryColumns& b, int column, int from_knot = 0) {
  double sum = 0.0;
  for (std::size_t k = from_knot; k < a.x.size(); ++k) sum += a.x[k].col(0).dot(b.x[k].col(column));
  for (std::size_t k = 0; k < a.u.size(); ++k) sum += a.u[k].col(0).dot(b.u[k].col(column));
  return sum;
}

}  // namespace

std::string_view sensitivityStatusName(SensitivityStatus status) {
  switch (status) {
    case SensitivityStatus::kOk: return "ok";
    case SensitivityStatus::kWeaklyActive: return "weakly_active";
    case SensitivityStatus::kDegenerate: return "degenerate";
    case SensitivityStatus::kNotStationary: return "not_stationary";
  }
  return "?";
}

EquilibriumSensitivity::EquilibriumSensitivity(const Game& game, const Trajectory& solution,
                                               const SensitivityOptions& options,
                                               const std::vector<Vector>& multipliers)
    : game_(&game), options_(options), set_(game), dynamics_(game) {
  const int K = game.horizon, m = game.controlDim();
  if (static_cast<int>(solution.u.size()) != K || solution.x.empty())
    throw std::invalid_argument("the trajectory has " + std::to_string(solution.u.size()) +
                                " controls; the game's horizon is " + std::to_string(K));
  report_.kind = equilibriumKindOf(game, options.open_loop_game);
  if (report_.kind == EquilibriumKind::kOpenLoopGame) {
    for (int i = 0; i < game.agentCount(); ++i) roles_.push_back(i);
  } else {
    roles_.push_back(-1);
  }
  for (int role : roles_) derivatives_.emplace_back(game, objectiveOfRole(game, role));
  t_.u = solution.u;
  t_.x.assign(1, solution.x.front());

  // Controls at their bounds stay there (a box-QP solve leaves them exactly on it).
  free_.assign(K, std::vector<char>(m, 1));
  bound_of_.assign(K, std::vector<double>(m, 0.0));
  for (int i = 0; i < game.agentCount(); ++i) {
    const Agent& a = game.agents[i];
    if (!a.hasControlBounds()) continue;
    const int ou = game.controlOffset(i);
    for (int k = 0; k < K; ++k)
      for (int e = 0; e < a.dynamics->controlDim(); ++e) {
        const double u = t_.u[k](ou + e);
        const double lo = a.u_min.size() ? a.u_min(e) : -kInf, hi = a.u_max.size() ? a.u_max(e) : kInf;
        if (atBound(u, lo) || atBound(u, hi)) {
          free_[k][ou + e] = 0;
          bound_of_[k][ou + e] = atBound(u, lo) ? lo : hi;
          t_.u[k](ou + e) = bound_of_[k][ou + e];
          ++report_.clamped_controls;
        }
      }
  }
  // Rows within active_tolerance of zero, or with a positive multiplier, are active.
  const Trajectory rolled{rollout(game, t_.x.front(), t_.u), t_.u};
  active_.assign(K, {});
  mu_.assign(K, {});
  for (int k = 1; k <= K; ++k)
    for (int r = 0; r < set_.rowCount(); ++r) {
      const double lambda = multipliers.size() == static_cast<std::size_t>(K) ? multipliers[k - 1](r) : 0.0;
      if (set_.value(r, k, rolled.x[k]) > -options.active_tolerance || lambda > 0.0) {
        active_[k - 1].push_back(r);
        mu_[k - 1].push_back(lambda);
        ++report_.active_rows;
      }
    }
  using Curvature = TrajectoryDynamics::Curvature;
  double residual = linearize(Curvature::kExact);
  if (report_.active_rows > 0) {
    pruneDependentRows();
    residual = linearize(Curvature::kExact);
  }
  prefer_riccati_ = report_.kind != EquilibriumKind::kOpenLoopGame && report_.active_rows == 0;
  report_.residual_initial = residual;
  bool linearized_here = true;  // the last linearization is the exact one at t_
  if (options.polish) {
    // Newton's method with a backtracking line search on the largest
    // residual, until rounding: no step lowers it, or it is below 1e-10 of
    // its scale and a step no longer divides it by 4 (the quadratic phase is
    // over; further steps only trade rounding). The steps take the exact
    // curvature: its linearization costs a dozen of the plain one, but the
    // Euler curvature's steps converge linearly (about a digit per step on
    // RK4 games), three times as many.
    for (int iteration = 0; iteration < options.max_newton_iterations && residual > 0.0; ++iteration) {
      if (!factorize()) break;
      const std::vector<Vector> u = t_.u;
      const auto mu = mu_;
      const NewtonStep step = newtonStep();
      const std::vector<Vector> gradient = control_residual_;
      applyStep(u, mu, step, 1.0);
      linearized_here = false;
      double next = linearize(Curvature::kNone);
      const bool at_rounding = residual <= 1e-10 * gradientScale();
      if (!(next < residual) && !at_rounding) {
        // A full step that does not lower the residual: far from the root
        // (a flat valley the solver stopped in). A minimizer's Newton step
        // is a descent direction of the potential: backtrack on it (Armijo).
        if (riccati_) next = potentialLineSearch(u, gradient, step, residual);
        else
          for (double alpha = 0.5; alpha > 1e-3 && !(next < (1.0 - 1e-4 * alpha) * residual); alpha *= 0.5) {
            applyStep(u, mu, step, alpha);
            next = linearize(Curvature::kNone);
          }
      }
      if (!(next < residual)) {  // rounding reached (or no descent): keep the best point
        t_.u = u;
        mu_ = mu;
        break;
      }
      ++report_.newton_iterations;
      const double before = residual;
      residual = linearize(Curvature::kExact);
      linearized_here = true;
      if (at_rounding && !(residual < 0.25 * before)) break;
    }
  }
  if (!linearized_here) residual = linearize(Curvature::kExact);
  report_.residual = residual;
  const bool factored = factorize();
  const double scale = gradientScale();
  if (residual > options.stationarity_tolerance * scale) {
    report_.status = SensitivityStatus::kNotStationary;
    report_.message = "not an equilibrium: a first-order condition is " + messageNumber(residual) +
                      (options.polish ? " after polishing" : "") + " (tolerance " +
                      messageNumber(options.stationarity_tolerance * scale) + ")";
    if (!factored) report_.message += "; " + kkt_.failure();
    return;
  }
  if (!factored || !riccati_failure_.empty()) {
    report_.status = SensitivityStatus::kDegenerate;
    report_.message = !riccati_failure_.empty()
                          ? "not a strict local minimizer of the potential: " + riccati_failure_
                          : kkt_.failure();
    report_.condition = kInf;
    return;
  }
  if (options.condition_estimate) report_.condition = conditionEstimate();
  if (!std::isfinite(report_.condition) || report_.condition > 1e14) {
    report_.status = SensitivityStatus::kDegenerate;
    report_.message = "the linearized equilibrium conditions are singular to working precision (condition estimate " +
                      messageNumber(report_.condition) + ")";
    return;
  }
  classifyActivity();
}

double EquilibriumSensitivity::gradientScale() const {
  double scale = 1.0;
  for (const auto& d : derivatives_)
    for (int k = 0; k < game_->horizon; ++k) scale = std::max(scale, 1.0 + d.stage(k).gu.cwiseAbs().maxCoeff());
  return scale;
}

double EquilibriumSensitivity::linearize(TrajectoryDynamics::Curvature curvature) {
  const Game& game = *game_;
  const int K = game.horizon, n = game.stateDim(), m = game.controlDim();
  t_.x = rollout(game, t_.x.front(), t_.u);
  dynamics_.linearize(t_, curvature);
  for (auto& d : derivatives_) d.evaluate(t_, curvature != TrajectoryDynamics::Curvature::kNone);
  const bool potential = report_.kind != EquilibriumKind::kOpenLoopGame;
  costate_.assign(roles_.size(), std::vector<Vector>(K + 1, Vector::Zero(n)));
  for (std::size_t o = 0; o < roles_.size(); ++o) {
    auto& lambda = costate_[o];
    lambda[K] = derivatives_[o].terminal().gx;
    for (int k = K; k >= 1; --k) {
      if (k < K) lambda[k] = derivatives_[o].stage(k).gx + dynamics_.A(k).transpose() * lambda[k + 1];
      if (potential)
        for (std::size_t a = 0; a < active_[k - 1].size(); ++a)
          set_.addGradient(active_[k - 1][a], k, t_.x[k], mu_[k - 1][a], lambda[k]);
    }
  }
  double residual = 0.0;
  control_residual_.assign(K, Vector::Zero(m));
  for (int k = 0; k < K; ++k) {
    for (std::size_t o = 0; o < roles_.size(); ++o) {
      const Vector g = derivatives_[o].stage(k).gu + dynamics_.B(k).transpose() * costate_[o][k + 1];
      const int role = roles_[o];
      const int first = role < 0 ? 0 : game.controlOffset(role);
      const int count = role < 0 ? m : game.agents[role].dynamics->controlDim();
      control_residual_[k].segment(first, count) = g.segment(first, count);
    }
    for (int a = 0; a < m; ++a) {
      if (free_[k][a]) residual = std::max(residual, std::abs(control_residual_[k](a)));
      else control_residual_[k](a) = 0.0;  // its row is du = 0
    }
  }
  row_residual_.assign(K, Vector());
  for (int k = 1; k <= K; ++k) {
    Vector& c = row_residual_[k - 1];
    c.resize(static_cast<Eigen::Index>(active_[k - 1].size()));
    for (std::size_t a = 0; a < active_[k - 1].size(); ++a) {
      c(a) = set_.value(active_[k - 1][a], k, t_.x[k]);
      residual = std::max(residual, std::abs(c(a)));
    }
  }
  return residual;
}

void EquilibriumSensitivity::pruneDependentRows() {
  const Game& game = *game_;
  const int K = game.horizon, n = game.stateDim(), m = game.controlDim();
  // Each row's gradient with respect to the free controls (by the adjoint of
  // the linearized dynamics), kept when it is independent of the rows kept
  // before it (modified Gram-Schmidt): a row that the clamped controls or
  // other rows already imply holds to first order without its own multiplier.
  std::vector<Vector> kept;
  std::vector<std::vector<int>> active(K);
  std::vector<std::vector<double>> mu(K);
  for (int k = 1; k <= K; ++k)
    for (std::size_t a = 0; a < active_[k - 1].size(); ++a) {
      Vector w = Vector::Zero(n);
      set_.addGradient(active_[k - 1][a], k, t_.x[k], 1.0, w);
      Vector reduced = Vector::Zero(K * m);
      for (int j = k - 1; j >= 0; --j) {
        const Vector gu = dynamics_.B(j).transpose() * w;
        for (int c = 0; c < m; ++c)
          if (free_[j][c]) reduced(j * m + c) = gu(c);
        w = dynamics_.A(j).transpose() * w;
      }
      const double norm = reduced.norm();
      for (const Vector& q : kept) reduced -= q.dot(reduced) * q;
      if (!(reduced.norm() > 1e-9 * norm)) {
        ++report_.dependent_rows;
        --report_.active_rows;
        continue;
      }
      kept.push_back(reduced / reduced.norm());
      active[k - 1].push_back(active_[k - 1][a]);
      mu[k - 1].push_back(mu_[k - 1][a]);
    }
  active_ = std::move(active);
  mu_ = std::move(mu);
}

void EquilibriumSensitivity::buildHessians() {
  const Game& game = *game_;
  const int K = game.horizon, n = game.stateDim();
  const bool potential = report_.kind != EquilibriumKind::kOpenLoopGame;
  const int O = static_cast<int>(roles_.size());
  // Into the model's own matrices: after the first pass every assignment keeps its size (no allocation).
  auto fill = [&](int o, std::vector<Matrix>& Hxx, std::vector<Matrix>& Hux, std::vector<Matrix>& Huu, Matrix& HK) {
    Hxx.resize(K);
    Hux.resize(K);
    Huu.resize(K);
    for (int k = 0; k < K; ++k) {
      const KnotDerivatives& d = derivatives_[o].stage(k);
      Hxx[k] = d.Hxx;
      Hux[k] = d.Hux;
      Huu[k] = d.Huu;
      dynamics_.addCurvature(k, costate_[o][k + 1], Hxx[k], Hux[k], Huu[k]);
      if (potential && k >= 1)
        for (std::size_t a = 0; a < active_[k - 1].size(); ++a)
          set_.addHessian(active_[k - 1][a], k, t_.x[k], mu_[k - 1][a], Hxx[k]);
    }
    HK = derivatives_[o].terminal().Hxx;
    if (potential)
      for (std::size_t a = 0; a < active_[K - 1].size(); ++a)
        set_.addHessian(active_[K - 1][a], K, t_.x[K], mu_[K - 1][a], HK);
  };
  auto copyDynamics = [&](std::vector<Matrix>& A, std::vector<Matrix>& B) {
    A.resize(K);
    B.resize(K);
    for (int k = 0; k < K; ++k) {
      A[k] = dynamics_.A(k);
      B[k] = dynamics_.B(k);
    }
  };
  if (riccati_) {
    fill(0, lq_.Hxx, lq_.Hux, lq_.Huu, lq_.HK);
    copyDynamics(lq_.A, lq_.B);
    lq_.free = free_;
    lq_.blocks.clear();
    for (int i = 0; i < game.agentCount(); ++i)
      lq_.blocks.push_back({game.stateOffset(i), game.agents[i].dynamics->stateDim(), game.controlOffset(i),
                            game.agents[i].dynamics->controlDim()});
    return;
  }
  kkt_model_.objectives = O;
  kkt_model_.control_objective.assign(game.controlDim(), 0);
  if (!potential)
    for (int i = 0; i < game.agentCount(); ++i)
      for (int e = 0; e < game.agents[i].dynamics->controlDim(); ++e)
        kkt_model_.control_objective[game.controlOffset(i) + e] = i;
  kkt_model_.Hxx.resize(O);
  kkt_model_.Hux.resize(O);
  kkt_model_.Huu.resize(O);
  kkt_model_.HK.resize(O);
  for (int o = 0; o < O; ++o) fill(o, kkt_model_.Hxx[o], kkt_model_.Hux[o], kkt_model_.Huu[o], kkt_model_.HK[o]);
  copyDynamics(kkt_model_.A, kkt_model_.B);
  kkt_model_.free = free_;
  kkt_model_.row_gradients.assign(K, {});
  for (int k = 1; k <= K; ++k)
    for (int r : active_[k - 1]) {
      Vector g = Vector::Zero(n);
      set_.addGradient(r, k, t_.x[k], 1.0, g);
      kkt_model_.row_gradients[k - 1].push_back(std::move(g));
    }
}

bool EquilibriumSensitivity::factorize() {
  // The Riccati pass where it applies; where it finds the Hessian not
  // positive definite, the KKT system still gives Newton steps to the
  // stationary point, which is then reported as no minimizer.
  riccati_ = prefer_riccati_;
  buildHessians();
  if (riccati_) {
    if (riccati_solver_.factorize(lq_)) {
      riccati_failure_.clear();
      return true;
    }
    riccati_failure_ = riccati_solver_.failure();
    riccati_ = false;
    buildHessians();
  }
  return kkt_.factorize(kkt_model_);
}

EquilibriumSensitivity::NewtonStep EquilibriumSensitivity::newtonStep() const {
  const Game& game = *game_;
  const int K = game.horizon, n = game.stateDim(), m = game.controlDim();
  NewtonStep out;
  out.du.assign(K, Vector::Zero(m));
  out.dmu.assign(K, Vector());
  if (riccati_) {
    TrajectoryColumns q = TrajectoryColumns::zeros(K, n, m, 1);
    for (int k = 0; k < K; ++k) q.u[k].col(0) = control_residual_[k];
    const TrajectoryColumns step = riccati_solver_.solve(q);
    for (int k = 0; k < K; ++k) out.du[k] = step.u[k].col(0);
    return out;
  }
  KktVectors rhs;
  rhs.objective.assign(roles_.size(), TrajectoryColumns::zeros(K, n, m, 1));
  for (auto& o : rhs.objective)
    for (int k = 0; k < K; ++k) o.u[k].col(0) = -control_residual_[k];
  rhs.rows.resize(K);
  for (int k = 0; k < K; ++k) rhs.rows[k] = -row_residual_[k];
  const KktVectors step = kkt_.solve(rhs);
  for (int k = 0; k < K; ++k) {
    for (int a = 0; a < m; ++a)
      if (free_[k][a]) out.du[k](a) = step.objective[0].u[k](a, 0);
    out.dmu[k] = step.rows[k].col(0);
  }
  return out;
}

double EquilibriumSensitivity::potentialLineSearch(const std::vector<Vector>& u, const std::vector<Vector>& gradient,
                                                   const NewtonStep& step, double residual) {
  // P at u and its slope along the step (gradient: the reduced gradient at u).
  t_.u = u;
  t_.x = rollout(*game_, t_.x.front(), t_.u);
  const double value = derivatives_.front().value(t_);
  double slope = 0.0;
  for (std::size_t k = 0; k < u.size(); ++k) slope += gradient[k].dot(step.du[k]);
  if (!(slope < 0.0)) return kInf;
  for (double alpha = 1.0; alpha > 1e-6; alpha *= 0.5) {
    for (std::size_t k = 0; k < u.size(); ++k) t_.u[k] = u[k] + alpha * step.du[k];
    t_.x = rollout(*game_, t_.x.front(), t_.u);
    if (derivatives_.front().value(t_) <= value + 1e-4 * alpha * slope) {
      const double next = linearize(TrajectoryDynamics::Curvature::kNone);
      // Accept a lower potential even where the residual rises: the next
      // steps are taken from nearer the minimizer.
      return std::isfinite(next) ? std::min(next, std::nextafter(residual, 0.0)) : kInf;
    }
  }
  return kInf;
}

void EquilibriumSensitivity::applyStep(const std::vector<Vector>& u, const std::vector<std::vector<double>>& mu,
                                       const NewtonStep& step, double alpha) {
  for (std::size_t k = 0; k < u.size(); ++k) t_.u[k] = u[k] + alpha * step.du[k];
  for (std::size_t k = 0; k < mu.size(); ++k)
    for (std::size_t a = 0; a < mu[k].size(); ++a) mu_[k][a] = mu[k][a] + alpha * step.dmu[k](a);
}

void EquilibriumSensitivity::classifyActivity() {
  const Game& game = *game_;
  const int K = game.horizon, m = game.controlDim();
  double scale = 1.0;
  for (const auto& d : derivatives_)
    for (int k = 0; k < K; ++k) scale = std::max(scale, d.stage(k).gu.cwiseAbs().maxCoeff());
  std::string why;
  auto note = [&](const std::string& what) {
    ++report_.weakly_active;
    if (why.empty()) why = what;
  };
  // A clamped control's multiplier is its gradient: >= 0 at a lower bound, <= 0 at an upper one.
  for (int i = 0; i < game.agentCount(); ++i) {
    const Agent& a = game.agents[i];
    if (!a.hasControlBounds()) continue;
    const int ou = game.controlOffset(i);
    for (int k = 0; k < K; ++k)
      for (int e = 0; e < a.dynamics->controlDim(); ++e) {
        const int c = ou + e;
        const double lo = a.u_min.size() ? a.u_min(e) : -kInf, hi = a.u_max.size() ? a.u_max(e) : kInf;
        const std::string where = "agent '" + a.name + "' control " + std::to_string(e) + " at step " + std::to_string(k);
        if (free_[k][c]) {
          if (t_.u[k](c) < lo - 1e-9 * (1.0 + std::abs(lo)) || t_.u[k](c) > hi + 1e-9 * (1.0 + std::abs(hi)))
            note(where + " leaves its bounds when polished (the active set changes)");
          continue;
        }
        // The residual is not kept for clamped entries: recompute the gradient.
        double g = 0.0;
        for (std::size_t o = 0; o < roles_.size(); ++o) {
          if (roles_[o] >= 0 && roles_[o] != i) continue;
          g = derivatives_[o].stage(k).gu(c) + dynamics_.B(k).col(c).dot(costate_[o][k + 1]);
        }
        const double multiplier = bound_of_[k][c] == lo ? g : -g;
        if (!(multiplier > options_.weak_multiplier * scale))
          note(where + " is at its bound with a multiplier of " + messageNumber(multiplier));
      }
  }
  double largest = 0.0;
  for (const auto& row : mu_)
    for (double v : row) largest = std::max(largest, v);
  for (int k = 1; k <= K; ++k) {
    for (std::size_t a = 0; a < active_[k - 1].size(); ++a)
      if (!(mu_[k - 1][a] > options_.weak_multiplier * std::max(1.0, largest)))
        note(set_.typeName(active_[k - 1][a]) + " row " + std::to_string(active_[k - 1][a]) + " at knot " +
             std::to_string(k) + " is active with a multiplier of " + messageNumber(mu_[k - 1][a]));
    for (int r = 0; r < set_.rowCount(); ++r) {
      if (std::find(active_[k - 1].begin(), active_[k - 1].end(), r) != active_[k - 1].end()) continue;
      if (set_.value(r, k, t_.x[k]) > 10.0 * options_.active_tolerance)
        note(set_.typeName(r) + " row " + std::to_string(r) + " at knot " + std::to_string(k) +
             " is violated when polished (the active set changes)");
    }
  }
  (void)m;
  if (report_.weakly_active > 0) {
    report_.status = SensitivityStatus::kWeaklyActive;
    report_.message = std::to_string(report_.weakly_active) +
                      " constraints are weakly active, where the derivative is one-sided; e.g. " + why;
  }
}

double EquilibriumSensitivity::conditionEstimate() const {
  if (!riccati_) return kkt_.conditionEstimate();
  const Game& game = *game_;
  const int K = game.horizon, n = game.stateDim(), m = game.controlDim();
  auto toColumns = [&](const Vector& v) {
    TrajectoryColumns c = TrajectoryColumns::zeros(K, n, m, 1);
    for (int k = 0; k < K; ++k) c.u[k].col(0) = v.segment(k * m, m);
    return c;
  };
  // The reduced Hessian on the free controls, the identity on the clamped ones.
  auto fromColumns = [&](const TrajectoryColumns& c, const Vector& v) {
    Vector out(K * m);
    for (int k = 0; k < K; ++k)
      for (int a = 0; a < m; ++a) out(k * m + a) = free_[k][a] ? c.u[k](a, 0) : v(k * m + a);
    return out;
  };
  const auto product = [&](const Vector& v) -> Vector { return fromColumns(riccati_solver_.reducedProduct(toColumns(v)), v); };
  const auto inverse = [&](const Vector& v) -> Vector {
    TrajectoryColumns q = toColumns(-v);
    return fromColumns(riccati_solver_.solve(q), v);
  };
  return estimateOneNorm(K * m, product, product) * estimateOneNorm(K * m, inverse, inverse);
}

std::vector<Vector> EquilibriumSensitivity::multipliers() const {
  std::vector<Vector> out(game_->horizon, Vector::Zero(set_.rowCount()));
  for (std::size_t k = 0; k < mu_.size(); ++k)
    for (std::size_t a = 0; a < mu_[k].size(); ++a) out[k](active_[k][a]) = mu_[k][a];
  return out;
}

std::vector<TrajectoryColumns> EquilibriumSensitivity::crossTermsOf(const ParameterSet& params) const {
  std::vector<TrajectoryColumns> out;
  for (int role : roles_) {
    TrajectoryColumns c = crossTerms(*game_, role, params, t_);
    for (std::size_t k = 0; k < c.u.size(); ++k)
      for (std::size_t a = 0; a < free_[k].size(); ++a)
        if (!free_[k][a]) c.u[k].row(a).setZero();  // a clamped control's row is du = 0
    out.push_back(std::move(c));
  }
  return out;
}

TrajectoryColumns EquilibriumSensitivity::jacobian(const ParameterSet& params) const {
  if (!report_.usable()) throw std::logic_error("no derivative: " + report_.message);
  const std::vector<TrajectoryColumns> cross = crossTermsOf(params);
  if (riccati_) return riccati_solver_.solve(cross.front());
  KktVectors rhs;
  rhs.objective = cross;
  for (auto& o : rhs.objective) {
    for (auto& M : o.x) M = -M;
    for (auto& M : o.u) M = -M;
  }
  return kkt_.solve(rhs).objective.front();
}

Vector EquilibriumSensitivity::lossGradient(const TrajectoryColumns& loss, const ParameterSet& params) const {
  if (!report_.usable()) throw std::logic_error("no derivative: " + report_.message);
  const std::vector<TrajectoryColumns> cross = crossTermsOf(params);
  Vector gradient = Vector::Zero(params.size());
  if (riccati_) {
    TrajectoryColumns q = loss;
    for (auto& M : q.x) M = -M;
    for (auto& M : q.u) M = -M;
    const TrajectoryColumns w = riccati_solver_.solve(q);
    for (int j = 0; j < params.size(); ++j) gradient(j) = -innerProduct(w, cross.front(), j);
    return gradient;
  }
  const KktVectors y = kkt_.solveTranspose(loss);
  for (std::size_t o = 0; o < cross.size(); ++o)
    for (int j = 0; j < params.size(); ++j) gradient(j) -= innerProduct(y.objective[o], cross[o], j, 1);
  return gradient;
}

}  // namespace pilqr
