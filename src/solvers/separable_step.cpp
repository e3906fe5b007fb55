#include "pilqr/solvers/separable_step.hpp"

#include <algorithm>
#include <cmath>

#include "pilqr/solvers/small_cholesky.hpp"
#include "pilqr/solvers/value_update.hpp"

namespace pilqr::detail {

namespace {

// sum_p a[p * ld] b[p * ld] over p = 0..M-1, in that order from 0 (the
// joint Gram kernel's order: value_update::subtractGramRows).
template <int M>
double strided_dot(const double* a, const double* b, Eigen::Index ld) {
  double sum = 0.0;
  for (int p = 0; p < M; ++p) sum += a[p * ld] * b[p * ld];
  return sum;
}

}  // namespace

bool SeparableStepPolicy::setUp(const BlockLayout& layout) {
  x_offset_ = layout.x_offset;
  u_offset_ = layout.u_offset;
  nx_ = layout.nx;
  nu_ = layout.nu;
  int n = 0, m = 0;
  for (std::size_t i = 0; i < nx_.size(); ++i) {
    n = std::max(n, nx_[i]);
    m = std::max(m, nu_[i]);
  }
  if (m > kSmallControls) return false;
  Gt_.assign(static_cast<std::size_t>((n + 1) * m), 0.0);
  Kt_.assign(static_cast<std::size_t>((n + 1) * m), 0.0);
  return true;
}

bool SeparableStepPolicy::solve(const LqStage& q, double mu, Vector& kff, Matrix& K, Vector& Vx, Matrix& Vxx) {
  for (std::size_t i = 0; i < nu_.size(); ++i) {
    const int agent = static_cast<int>(i);
    if (nu_[i] == 0) {
      // No controls: V is Q (the joint step's m-term sums are empty for it).
      const int o = x_offset_[i], n = nx_[i];
      Vx.segment(o, n) = q.Qx.segment(o, n);
      for (int c = 0; c < n; ++c)
        for (int r = c; r < n; ++r) Vxx(o + r, o + c) = Vxx(o + c, o + r) = q.Qxx(o + r, o + c);
      continue;
    }
    // The common state sizes fixed too, so that every loop unrolls.
    const bool ok = small_cholesky::dispatch(nu_[i], [&]<int M>() {
      switch (nx_[i]) {
        case 4: return solveAgent<4, M>(q, mu, agent, kff, K, Vx, Vxx);
        case 6: return solveAgent<6, M>(q, mu, agent, kff, K, Vx, Vxx);
        default: return solveAgent<0, M>(q, mu, agent, kff, K, Vx, Vxx);
      }
    });
    if (!ok) return false;
  }
  return true;
}

// IlqrSolver::unconstrainedPolicy and subtractGrams on one agent's block:
// with L L' = Q_uu,i + mu I and G = L^-1 Q_ux,i,
//   k_i = -L'^-1 L^-1 Q_u,i,  K_i = -L'^-1 G,
//   V_x,i = Q_x,i + Q_ux,i' k_i - mu K_i'k_i,  V_xx,i = Q_xx,i - G'G - mu K_i'K_i.
// NI: the agent's state size, or 0 for "nx_[agent], at run time".
template <int NI, int M>
bool SeparableStepPolicy::solveAgent(const LqStage& q, double mu, int agent, Vector& kff, Matrix& K, Vector& Vx,
                                     Matrix& Vxx) {
  const int ox = x_offset_[agent], ou = u_offset_[agent];
  const int n = NI > 0 ? NI : nx_[agent];
  const Eigen::Index ld = n + 1;
  // Fixed sizes keep the scratch on the stack, where the unrolled loops can
  // hold it in registers; a run-time n uses the members sized in setUp.
  constexpr int kFixedRows = NI > 0 ? NI + 1 : 1;
  double Quu[M * M], L[M * M], inverse_diagonal[M], Gt_fixed[kFixedRows * M], Kt_fixed[kFixedRows * M];
  double* Gt = NI > 0 ? Gt_fixed : Gt_.data();
  double* Kt = NI > 0 ? Kt_fixed : Kt_.data();
  for (int c = 0; c < M; ++c)
    for (int r = c; r < M; ++r) Quu[r + c * M] = q.Quu(ou + r, ou + c);
  for (int c = 0; c < M; ++c) Quu[c + c * M] += mu;
  if (!small_cholesky::factor<M>(Quu, M, L, inverse_diagonal)) return false;

  for (int p = 0; p < M; ++p) {
    for (int r = 0; r < n; ++r) Gt[r + p * ld] = q.Qux(ou + p, ox + r);
    Gt[n + p * ld] = q.Qu[ou + p];
  }
  small_cholesky::solveLowerOnRows<M>(L, inverse_diagonal, Gt, ld, ld);  // G' and (L^-1 Q_u)'
  // x - x is 0 for a finite x and NaN otherwise: one test for all of K' and k'.
  double non_finite = 0.0;
  for (Eigen::Index e = 0; e < ld * M; ++e) Kt[e] = -Gt[e];
  small_cholesky::solveUpperOnRows<M>(L, inverse_diagonal, Kt, ld, ld);  // K' and k'
  for (Eigen::Index e = 0; e < ld * M; ++e) non_finite += Kt[e] - Kt[e];
  if (!(non_finite == 0.0)) return false;
  for (int p = 0; p < M; ++p) {
    for (int r = 0; r < n; ++r) K(ou + p, ox + r) = Kt[r + p * ld];
    kff[ou + p] = Kt[n + p * ld];
  }

  const double* k = kff.data() + ou;
  for (int c = 0; c < n; ++c) {
    double value = q.Qx[ox + c] + value_update::dot<M>(&q.Qux(ou, ox + c), k);
    if (mu != 0.0) value -= mu * value_update::dot<M>(&K(ou, ox + c), k);
    Vx[ox + c] = value;
  }
  for (int c = 0; c < n; ++c) {
    for (int r = c; r < n; ++r) {
      double value = q.Qxx(ox + r, ox + c) - strided_dot<M>(Gt + r, Gt + c, ld);
      if (mu != 0.0) value -= mu * strided_dot<M>(Kt + r, Kt + c, ld);
      Vxx(ox + r, ox + c) = value;
      Vxx(ox + c, ox + r) = value;
    }
  }
  return true;
}

void SeparableStepPolicy::regularizedControlHessian(const LqStage& q, double mu, Matrix& Quu_reg) const {
  Quu_reg.setZero();
  for (std::size_t i = 0; i < nu_.size(); ++i) {
    const int o = u_offset_[i], m = nu_[i];
    Quu_reg.block(o, o, m, m) = q.Quu.block(o, o, m, m);
  }
  Quu_reg.diagonal().array() += mu;
}

}  // namespace pilqr::detail
