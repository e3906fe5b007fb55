// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/sensitivity/trajectory_dynamics.hpp"

#include <cmath>

namespace pilqr {

TrajectoryDynamics::TrajectoryDynamics(const Game& game) : game_(&game), dynamics_(game) {
  for (int i = 0; i < game.agentCount(); ++i) {
    const int z = dynamics_.stateDim(i) + dynamics_.controlDim(i);
    curvature_scratch_.emplace_back(z, z);
  }
}

void TrajectoryDynamics::linearize(const Trajectory& t, Curvature curvature) {
  const Game& game = *game_;
  const int K = static_cast<int>(t.u.size()), n = game.stateDim(), m = game.controlDim(), N = game.agentCount();
  curvature_ = curvature;
  // Sized once; the off-diagonal blocks stay zero.
  if (static_cast<int>(A_.size()) != K) {
    A_.assign(K, Matrix::Zero(n, n));
    B_.assign(K, Matrix::Zero(n, m));
  }
  x_ = t.x;
  u_ = t.u;
  if (curvature == Curvature::kExact && static_cast<int>(dJ_.size()) != K) {
    dJ_.assign(K, std::vector<std::vector<Matrix>>(N));
    for (auto& step : dJ_)
      for (int i = 0; i < N; ++i)
        step[i].assign(dynamics_.stateDim(i) + dynamics_.controlDim(i),
                       Matrix(dynamics_.stateDim(i), dynamics_.stateDim(i) + dynamics_.controlDim(i)));
  }
  for (int i = 0; i < N; ++i) {
    const int nx = dynamics_.stateDim(i), nu = dynamics_.controlDim(i);
    const int ox = dynamics_.stateOffset(i), ou = dynamics_.controlOffset(i);
    DiscreteDynamics& F = dynamics_.agent(i);
    Vector xp(nx), xm(nx), up(nu), um(nu);
    Matrix Ap(nx, nx), Bp(nx, nu), Am(nx, nx), Bm(nx, nu);
    for (int k = 0; k < K; ++k) {
      const auto x = t.x[k].segment(ox, nx);
      const auto u = t.u[k].segment(ou, nu);
      F.linearize(x, u, A_[k].block(ox, ox, nx, nx), B_[k].block(ox, ou, nx, nu));
      if (curvature != Curvature::kExact) continue;
      auto& tensor = dJ_[k][i];
      for (int c = 0; c < nx + nu; ++c) {
        xp = x;
        xm = x;
        up = u;
        um = u;
        const double z = c < nx ? x(c) : u(c - nx);
        const double h = 1e-5 * (1.0 + std::abs(z));
        if (c < nx) {
          xp(c) += h;
          xm(c) -= h;
        } else {
          up(c - nx) += h;
          um(c - nx) -= h;
        }
        F.linearize(xp, up, Ap, Bp);
        F.linearize(xm, um, Am, Bm);
        tensor[c].leftCols(nx) = (Ap - Am) / (2.0 * h);
        tensor[c].rightCols(nu) = (Bp - Bm) / (2.0 * h);
      }
    }
  }
}

void TrajectoryDynamics::addCurvature(int k, const ConstVectorRef& lambda, MatrixRef hxx, MatrixRef hux,
                                      MatrixRef huu) const {
  const Game& game = *game_;
  for (int i = 0; i < game.agentCount(); ++i) {
    const int nx = dynamics_.stateDim(i), nu = dynamics_.controlDim(i);
    const int ox = dynamics_.stateOffset(i), ou = dynamics_.controlOffset(i);
    const auto li = lambda.segment(ox, nx);
    if (li.cwiseAbs().maxCoeff() == 0.0) continue;
    if (curvature_ == Curvature::kEuler) {
      dynamics_.agentModel(i).addCurvature(x_[k].segment(ox, nx), u_[k].segment(ou, nu), li,
                                           hxx.block(ox, ox, nx, nx), hux.block(ou, ox, nu, nx),
                                           huu.block(ou, ou, nu, nu));
      continue;
    }
    if (curvature_ != Curvature::kExact) continue;
    const auto& tensor = dJ_[k][i];
    // H(a, c) = sum_r lambda_r d J(r, a) / d z_c, symmetrized (into the agent's scratch: no allocation per step).
    Matrix& H = curvature_scratch_[i];
    for (int c = 0; c < nx + nu; ++c) H.col(c).noalias() = tensor[c].transpose() * li;
    hxx.block(ox, ox, nx, nx) += 0.5 * (H.topLeftCorner(nx, nx) + H.topLeftCorner(nx, nx).transpose());
    hux.block(ou, ox, nu, nx) += 0.5 * (H.bottomLeftCorner(nu, nx) + H.topRightCorner(nx, nu).transpose());
    huu.block(ou, ou, nu, nu) += 0.5 * (H.bottomRightCorner(nu, nu) + H.bottomRightCorner(nu, nu).transpose());
  }
}

}  // namespace pilqr
