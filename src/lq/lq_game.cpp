#include "pilqr/lq/lq_game.hpp"

#include <stdexcept>

namespace pilqr {
namespace {

// PartialPivLU does not report singularity; a vanishing pivot relative to the
// largest one does.
bool wellConditioned(const Eigen::PartialPivLU<Matrix>& lu) {
  const auto pivots = lu.matrixLU().diagonal().cwiseAbs();
  return pivots.size() == 0 || pivots.minCoeff() > 1e-13 * pivots.maxCoeff();
}

}  // namespace

LqGameSolver::LqGameSolver(std::vector<int> state_dims, std::vector<int> control_dims, int horizon)
    : N_(static_cast<int>(state_dims.size())), n_(0), m_(0), K_(horizon), nx_(std::move(state_dims)),
      nu_(std::move(control_dims)) {
  if (static_cast<int>(nu_.size()) != N_) throw std::invalid_argument("LqGameSolver: dimension lists differ");
  for (int i = 0; i < N_; ++i) {
    xo_.push_back(n_);
    uo_.push_back(m_);
    n_ += nx_[i];
    m_ += nu_[i];
  }
  // Eigen's LLT(size) leaves its status unset, so a copy (a vector growing)
  // reads an indeterminate value: reserve, never copy.
  R_llt_.reserve(N_);
  for (int i = 0; i < N_; ++i) {
    Z_next_.emplace_back(Matrix::Zero(n_, n_));
    Z_.emplace_back(Matrix::Zero(n_, n_));
    Q_.emplace_back(Matrix::Zero(n_, n_));
    z_next_.emplace_back(Vector::Zero(n_));
    z_.emplace_back(Vector::Zero(n_));
    q_.emplace_back(Vector::Zero(n_));
    R_.emplace_back(Matrix::Zero(nu_[i], nu_[i]));
    r_.emplace_back(Vector::Zero(nu_[i]));
    R_llt_.emplace_back(nu_[i]);
  }
  S_.setZero(m_, m_);
  Y_.setZero(m_, n_);
  F_.setZero(n_, n_);
  ZF_.setZero(n_, n_);
  Lambda_.setZero(n_, n_);
  LA_.setZero(n_, n_);
  ML_.setZero(n_, n_);
  G_.setZero(n_, n_);
  block_.setZero(std::max(n_, m_), std::max(n_, m_));
  for (Vector* v : {&beta_, &c_, &Lc_, &tmp_n_}) v->setZero(n_);
  for (Vector* v : {&ya_, &tmp_m_}) v->setZero(m_);
  lu_m_ = Eigen::PartialPivLU<Matrix>(m_);
  lu_n_ = Eigen::PartialPivLU<Matrix>(n_);
}

LqGamePolicy LqGameSolver::makePolicy() const {
  LqGamePolicy p;
  p.K.assign(K_, Matrix::Zero(m_, n_));
  p.k.assign(K_, Vector::Zero(m_));
  return p;
}

void LqGameSolver::loadStage(int k, const LqGameCosts& costs, double mu) {
  for (int i = 0; i < N_; ++i) {
    Q_[i].setZero();
    q_[i].setZero();
    R_[i].setZero();
    r_[i].setZero();
    costs.addStateHessian(i, k, Q_[i]);
    costs.addStateGradient(i, k, q_[i]);
    costs.addControlHessian(i, k, R_[i]);
    costs.addControlGradient(i, k, r_[i]);
    R_[i].diagonal().array() += mu;
  }
}

void LqGameSolver::loadTerminal(const LqGameCosts& costs) {
  for (int i = 0; i < N_; ++i) {
    Z_next_[i].setZero();
    z_next_[i].setZero();
    costs.addStateHessian(i, K_, Z_next_[i]);
    costs.addStateGradient(i, K_, z_next_[i]);
  }
}

// Feedback Nash (Basar & Olsder, Cor. 6.1), strategies du_j = -P_j dx - a_j:
//   (R_i + B_i' Z_i' B_i) P_i + B_i' Z_i' sum_{j!=i} B_j P_j = B_i' Z_i' A   (all i, one system S P = Y)
//   the same system for a with right-hand side B_i' zeta_i' + r_i,
//   F = A - sum_j B_j P_j,  beta = -sum_j B_j a_j,
//   Z_i = Q_i + P_i' R_i P_i + F' Z_i' F,  zeta_i = q_i + P_i'(R_i a_i - r_i) + F'(zeta_i' + Z_i' beta).
bool LqGameSolver::solveFeedbackNash(const std::vector<std::vector<Matrix>>& A,
                                     const std::vector<std::vector<Matrix>>& B, const LqGameCosts& costs,
                                     double mu, LqGamePolicy& policy) {
  loadTerminal(costs);
  for (int k = K_ - 1; k >= 0; --k) {
    loadStage(k, costs, mu);
    // S and the right-hand sides, block by block (B_j lives in agent j's rows).
    for (int i = 0; i < N_; ++i) {
      const auto& Bi = B[k][i];
      const int oi = xo_[i], pi = uo_[i], ni = nx_[i], mi = nu_[i];
      for (int j = 0; j < N_; ++j) {
        const int oj = xo_[j], pj = uo_[j], nj = nx_[j], mj = nu_[j];
        const auto Zij = Z_next_[i].block(oi, oj, ni, nj);
        auto ZB = block_.topLeftCorner(ni, mj);
        ZB.noalias() = Zij * B[k][j];
        S_.block(pi, pj, mi, mj).noalias() = Bi.transpose() * ZB;
        auto ZA = block_.topLeftCorner(ni, nj);
        ZA.noalias() = Zij * A[k][j];
        Y_.block(pi, oj, mi, nj).noalias() = Bi.transpose() * ZA;
      }
      S_.block(pi, pi, mi, mi) += R_[i];
      ya_.segment(pi, mi).noalias() = Bi.transpose() * z_next_[i].segment(oi, ni);
      ya_.segment(pi, mi) += r_[i];
    }
    lu_m_.compute(S_);
    if (!wellConditioned(lu_m_)) return false;
    Matrix& P = policy.K[k];  // holds P, negated below
    Vector& a = policy.k[k];
    P = lu_m_.solve(Y_);
    a = lu_m_.solve(ya_);
    if (!P.allFinite() || !a.allFinite()) return false;

    for (int j = 0; j < N_; ++j) {
      const int oj = xo_[j], pj = uo_[j], nj = nx_[j], mj = nu_[j];
      F_.middleRows(oj, nj).noalias() = -B[k][j] * P.middleRows(pj, mj);
      F_.block(oj, oj, nj, nj) += A[k][j];
      beta_.segment(oj, nj).noalias() = -B[k][j] * a.segment(pj, mj);
    }
    for (int i = 0; i < N_; ++i) {
      const int pi = uo_[i], mi = nu_[i];
      const auto Pi = P.middleRows(pi, mi);
      const auto ai = a.segment(pi, mi);
      Z_[i] = Q_[i];
      ZF_.noalias() = Z_next_[i] * F_;
      Z_[i].noalias() += F_.transpose() * ZF_;
      // P_i' R_i P_i and the linear terms.
      auto RP = block_.topLeftCorner(mi, n_);
      RP.noalias() = R_[i] * Pi;
      Z_[i].noalias() += Pi.transpose() * RP;
      tmp_n_ = z_next_[i];
      tmp_n_.noalias() += Z_next_[i] * beta_;
      z_[i] = q_[i];
      z_[i].noalias() += F_.transpose() * tmp_n_;
      tmp_m_.head(mi).noalias() = R_[i] * ai;
      tmp_m_.head(mi) -= r_[i];
      z_[i].noalias() += Pi.transpose() * tmp_m_.head(mi);
    }
    for (int i = 0; i < N_; ++i) {
      // Symmetrize against round-off drift.
      Z_next_[i] = 0.5 * (Z_[i] + Z_[i].transpose());
      z_next_[i] = z_[i];
    }
    P = -P;
    a = -a;
  }
  return true;
}

// Open-loop Nash: each player's costate lambda_ik = M_ik dx_k + m_ik with
//   R_i du_i + r_i + B_i' lambda_i' = 0,  lambda_i = Q_i dx + q_i + A' lambda_i',
// so that  Lambda dx' = A dx + c,  Lambda = I + sum_j B_j R_j^-1 B_j' M_j',
//   c = -sum_j B_j R_j^-1 (r_j + B_j' m_j'),
//   M_i = Q_i + A' M_i' Lambda^-1 A,  m_i = q_i + A'(M_i' Lambda^-1 c + m_i').
bool LqGameSolver::solveOpenLoopNash(const std::vector<std::vector<Matrix>>& A,
                                     const std::vector<std::vector<Matrix>>& B, const LqGameCosts& costs,
                                     double mu, LqGamePolicy& policy) {
  loadTerminal(costs);
  for (int k = K_ - 1; k >= 0; --k) {
    loadStage(k, costs, mu);
    Lambda_.setIdentity();
    for (int j = 0; j < N_; ++j) {
      const int oj = xo_[j], pj = uo_[j], nj = nx_[j], mj = nu_[j];
      R_llt_[j].compute(R_[j]);
      if (R_llt_[j].info() != Eigen::Success) return false;
      const auto& Bj = B[k][j];
      // G_j = B_j R_j^-1 B_j' (in G_'s top-left nj x nj), via Y_ as m_j x n_j scratch.
      auto RinvBt = block_.topLeftCorner(mj, nj);
      RinvBt = Bj.transpose();
      R_llt_[j].solveInPlace(RinvBt);
      auto Gj = G_.topLeftCorner(nj, nj);
      Gj.noalias() = Bj * RinvBt;
      Lambda_.middleRows(oj, nj).noalias() += Gj * Z_next_[j].middleRows(oj, nj);
      // c_j = -B_j R_j^-1 (r_j + B_j' m_j').
      auto w = tmp_m_.segment(pj, mj);
      w = r_[j];
      w.noalias() += Bj.transpose() * z_next_[j].segment(oj, nj);
      R_llt_[j].solveInPlace(w);
      c_.segment(oj, nj).noalias() = -Bj * w;
    }
    lu_n_.compute(Lambda_);
    if (!wellConditioned(lu_n_)) return false;
    // LA = Lambda^-1 A (A block diagonal), Lc = Lambda^-1 c.
    ML_.setZero();
    for (int j = 0; j < N_; ++j) ML_.block(xo_[j], xo_[j], nx_[j], nx_[j]) = A[k][j];
    LA_ = lu_n_.solve(ML_);
    Lc_ = lu_n_.solve(c_);
    if (!LA_.allFinite() || !Lc_.allFinite()) return false;

    Matrix& K = policy.K[k];
    Vector& kff = policy.k[k];
    for (int i = 0; i < N_; ++i) {
      const int oi = xo_[i], pi = uo_[i], ni = nx_[i], mi = nu_[i];
      const auto& Bi = B[k][i];
      // du_i = -R_i^-1 (r_i + B_i' (M_i' (LA dx + Lc) + m_i')).
      auto Ki = K.middleRows(pi, mi);
      auto ML_i = ML_.topRows(ni);
      ML_i.noalias() = Z_next_[i].middleRows(oi, ni) * LA_;
      Ki.noalias() = -Bi.transpose() * ML_i;
      R_llt_[i].solveInPlace(Ki);
      auto ki = kff.segment(pi, mi);
      tmp_n_.head(ni) = z_next_[i].segment(oi, ni);
      tmp_n_.head(ni).noalias() += Z_next_[i].middleRows(oi, ni) * Lc_;
      ki = r_[i];
      ki.noalias() += Bi.transpose() * tmp_n_.head(ni);
      R_llt_[i].solveInPlace(ki);
      ki = -ki;
    }
    if (!K.allFinite() || !kff.allFinite()) return false;
    for (int i = 0; i < N_; ++i) {
      // M_i = Q_i + A' (M_i' LA), m_i = q_i + A' (M_i' Lc + m_i').
      ML_.noalias() = Z_next_[i] * LA_;
      tmp_n_ = z_next_[i];
      tmp_n_.noalias() += Z_next_[i] * Lc_;
      Z_[i] = Q_[i];
      z_[i] = q_[i];
      for (int j = 0; j < N_; ++j) {
        const int oj = xo_[j], nj = nx_[j];
        Z_[i].middleRows(oj, nj).noalias() += A[k][j].transpose() * ML_.middleRows(oj, nj);
        z_[i].segment(oj, nj).noalias() += A[k][j].transpose() * tmp_n_.segment(oj, nj);
      }
    }
    for (int i = 0; i < N_; ++i) {
      Z_next_[i].swap(Z_[i]);
      z_next_[i].swap(z_[i]);
    }
  }
  return true;
}

}  // namespace pilqr
