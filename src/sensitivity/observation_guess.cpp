// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/sensitivity/observation_guess.hpp"

#include <cmath>

#include "pilqr/sensitivity/riccati_lq.hpp"
#include "pilqr/sensitivity/trajectory_dynamics.hpp"

namespace pilqr {
namespace {

double guessCost(const Game& game, const ObservationSet& obs, const Trajectory& t, const std::vector<Vector>& prior,
                 double eps) {
  double cost = 0.5 * observationResidual(game, obs, t).squaredNorm();
  for (std::size_t k = 0; k < prior.size(); ++k) cost += 0.5 * eps * (t.u[k] - prior[k]).squaredNorm();
  return cost;
}

// Every joint control entry's bounds (infinite where it has none).
void jointControlBounds(const Game& game, Vector& lo, Vector& hi) {
  lo = Vector::Constant(game.controlDim(), -kInf);
  hi = Vector::Constant(game.controlDim(), kInf);
  for (int i = 0; i < game.agentCount(); ++i) {
    const Agent& a = game.agents[i];
    const int ou = game.controlOffset(i), nu = a.dynamics->controlDim();
    if (a.u_min.size()) lo.segment(ou, nu) = a.u_min;
    if (a.u_max.size()) hi.segment(ou, nu) = a.u_max;
  }
}

bool onControlBound(double u, double bound) {
  return std::isfinite(bound) && std::abs(u - bound) <= 1e-9 * (1.0 + std::abs(bound));
}

}  // namespace

std::vector<Vector> controlsThroughObservations(const Game& game, const ObservationSet& obs,
                                                const std::vector<Vector>& prior, double regularization,
                                                int iterations) {
  const int K = game.horizon, n = game.stateDim(), m = game.controlDim();
  ObservationSet at_knots = obs;
  for (auto& o : at_knots.items) o.knot = std::round(o.knot);
  Vector lo, hi;
  jointControlBounds(game, lo, hi);
  const bool bounded = (lo.array() > -kInf).any() || (hi.array() < kInf).any();
  Trajectory t;
  t.u = prior;
  if (bounded)
    for (auto& u : t.u) u = u.cwiseMax(lo).cwiseMin(hi);
  t.x = rollout(game, t.u);
  TrajectoryDynamics dynamics(game);
  LqModel model;
  for (int i = 0; i < game.agentCount(); ++i)
    model.blocks.push_back({game.stateOffset(i), game.agents[i].dynamics->stateDim(), game.controlOffset(i),
                            game.agents[i].dynamics->controlDim()});
  RiccatiLq lq;
  double cost = guessCost(game, at_knots, t, prior, regularization);
  for (int iteration = 0; iteration < iterations; ++iteration) {
    dynamics.linearize(t, TrajectoryDynamics::Curvature::kNone);
    model.A.resize(K);
    model.B.resize(K);
    model.Hxx.assign(K, Matrix::Zero(n, n));
    model.Hux.assign(K, Matrix::Zero(m, n));
    model.Huu.assign(K, Matrix::Identity(m, m) * regularization);
    model.HK = Matrix::Zero(n, n);
    TrajectoryColumns q = TrajectoryColumns::zeros(K, n, m, 1);
    for (int k = 0; k < K; ++k) {
      model.A[k] = dynamics.A(k);
      model.B[k] = dynamics.B(k);
      q.u[k].col(0) = regularization * (t.u[k] - prior[k]);
    }
    const Vector r = observationResidual(game, at_knots, t);
    int row = 0;
    for (const auto& o : at_knots.items) {
      const int k = static_cast<int>(o.knot);
      Matrix& H = k < K ? model.Hxx[k] : model.HK;
      for (int e : o.entries) {
        const int s = game.stateOffset(o.agent) + e;
        H(s, s) += 1.0;
        q.x[k](s, 0) += r(row++);
      }
    }
    // Control bounds: a projected Newton step (Bertsekas). A control at its
    // bound where the cost's gradient points out of the box is held there
    // (its entry not free); the step of the others is the Gauss-Newton one,
    // and the trial points are projected onto the bounds.
    model.free.clear();
    if (bounded) {
      // The gradient with respect to the controls through the dynamics (the adjoint of q).
      model.free.assign(K, std::vector<char>(m, 1));
      Vector p = q.x[K].col(0);
      for (int k = K - 1; k >= 0; --k) {
        const Vector g = q.u[k].col(0) + model.B[k].transpose() * p;
        for (int a = 0; a < m; ++a)
          if ((g(a) > 0.0 && onControlBound(t.u[k](a), lo(a))) || (g(a) < 0.0 && onControlBound(t.u[k](a), hi(a))))
            model.free[k][a] = 0;
        p = q.x[k].col(0) + model.A[k].transpose() * p;
      }
    }
    if (!lq.factorize(model)) break;
    const TrajectoryColumns step = lq.solve(q);
    bool improved = false;
    for (double alpha = 1.0; alpha > 1e-3; alpha *= 0.5) {
      Trajectory trial;
      trial.u = t.u;
      for (int k = 0; k < K; ++k) trial.u[k] += alpha * step.u[k].col(0);
      if (bounded)
        for (auto& u : trial.u) u = u.cwiseMax(lo).cwiseMin(hi);
      trial.x = rollout(game, trial.u);
      const double next = guessCost(game, at_knots, trial, prior, regularization);
      if (std::isfinite(next) && next < cost) {
        improved = next < cost * (1.0 - 1e-6);
        t = std::move(trial);
        cost = next;
        break;
      }
    }
    if (!improved) break;
  }
  return t.u;
}

}  // namespace pilqr
