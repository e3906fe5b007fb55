// The open-loop Nash recursion on the separable tail of the horizon (the
// steps after the players' last contact): where every player's stage model
// and next costate live on the player's own block, so do Lambda, its
// factors, the gains and the new costates, and the joint step
// (solveOpenLoopNash) is each player's own small one side by side. The same
// structure as Potential iLQR's separable tail (solvers/separable_step.hpp),
// so that the baseline runs at the same engineering standard.
#include "pilqr/lq/lq_game.hpp"

namespace pilqr {

bool LqGameSolver::separableStep() const {
  for (int i = 0; i < N_; ++i) {
    const int o = xo_[i], n = nx_[i];
    const LqStage& st = stage_[i];
    // Everything off the player's block must be exactly zero.
    const auto offBlock = [&](const auto& M) {
      return (M.topRows(o).array() != 0.0).any() || (M.bottomRows(n_ - o - n).array() != 0.0).any() ||
             (M.middleRows(o, n).leftCols(o).array() != 0.0).any() ||
             (M.middleRows(o, n).rightCols(n_ - o - n).array() != 0.0).any();
    };
    const auto offSegment = [&](const Vector& v) {
      return (v.head(o).array() != 0.0).any() || (v.tail(n_ - o - n).array() != 0.0).any();
    };
    if (offBlock(st.Qxx) || offBlock(Z_next_[i]) || offSegment(st.Qx) || offSegment(z_next_[i])) return false;
    if ((st.Qux.leftCols(o).array() != 0.0).any() || (st.Qux.rightCols(n_ - o - n).array() != 0.0).any())
      return false;
  }
  return true;
}

// solveOpenLoopNash's formulas on player i's blocks (the others' are zero):
//   Lambda_i = I + B_i R_i^-1 B_i' M_i',  c_i = -B_i R_i^-1 (r_i + B_i' m_i'),
//   LA_i = Lambda_i^-1 (A_i - B_i R_i^-1 S_i),  Lc_i = Lambda_i^-1 c_i,
//   K_i = -R_i^-1 (S_i + B_i' M_i' LA_i),  k_i = -R_i^-1 (r_i + B_i' (M_i' Lc_i + m_i')),
//   M_i = Q_i + S_i' K_i + A_i' M_i' LA_i,  m_i = q_i + S_i' k_i + A_i' (M_i' Lc_i + m_i').
bool LqGameSolver::solveOpenLoopSeparableStep(int k, const std::vector<std::vector<Matrix>>& A,
                                              const std::vector<std::vector<Matrix>>& B, LqGamePolicy& policy) {
  Matrix& K = policy.K[k];
  Vector& kff = policy.k[k];
  K.setZero();
  for (int i = 0; i < N_; ++i) {
    const int o = xo_[i], p = uo_[i], n = nx_[i], m = nu_[i];
    const LqStage& st = stage_[i];
    const auto& Ai = A[k][i];
    const auto& Bi = B[k][i];
    const auto Zn = Z_next_[i].block(o, o, n, n);
    const auto zn = z_next_[i].segment(o, n);
    const auto S = st.Qux.middleCols(o, n);
    R_llt_[i].compute(st.Quu);
    if (R_llt_[i].info() != Eigen::Success) return false;

    auto RinvBt = block_.topLeftCorner(m, n);
    RinvBt = Bi.transpose();
    R_llt_[i].solveInPlace(RinvBt);
    auto Lambda = Lambda_.topLeftCorner(n, n);
    auto G = G_.topLeftCorner(n, n);
    G.noalias() = Bi * RinvBt;
    Lambda.setIdentity();
    Lambda.noalias() += G * Zn;
    auto w = tmp_m_.head(m);
    w = st.Qu;
    w.noalias() += Bi.transpose() * zn;
    R_llt_[i].solveInPlace(w);
    auto c = c_.head(n);
    c.noalias() = -Bi * w;
    auto ML = ML_.topLeftCorner(n, n);
    ML = Ai;
    auto RinvS = RinvS_.topLeftCorner(m, n);
    if (cross_[i]) {
      RinvS = S;
      R_llt_[i].solveInPlace(RinvS);
      ML.noalias() -= Bi * RinvS;
    }
    agent_lu_[i].compute(Lambda);
    const auto pivots = agent_lu_[i].matrixLU().diagonal().cwiseAbs();
    if (!(pivots.minCoeff() > 1e-13 * pivots.maxCoeff())) return false;
    auto LA = LA_.topLeftCorner(n, n);
    auto Lc = Lc_.head(n);
    LA = agent_lu_[i].solve(ML);
    Lc = agent_lu_[i].solve(c);
    if (!LA.allFinite() || !Lc.allFinite()) return false;

    auto ZLA = ZF_.topLeftCorner(n, n);  // M_i' LA_i
    ZLA.noalias() = Zn * LA;
    auto Ki = K.block(p, o, m, n);
    Ki.noalias() = -Bi.transpose() * ZLA;
    R_llt_[i].solveInPlace(Ki);
    if (cross_[i]) Ki -= RinvS;
    auto costate = tmp_n_.head(n);  // M_i' Lc_i + m_i'
    costate = zn;
    costate.noalias() += Zn * Lc;
    auto ki = kff.segment(p, m);
    ki = st.Qu;
    ki.noalias() += Bi.transpose() * costate;
    R_llt_[i].solveInPlace(ki);
    ki = -ki;
    if (!Ki.allFinite() || !ki.allFinite()) return false;

    Z_[i] = st.Qxx;
    z_[i] = st.Qx;
    auto Zi = Z_[i].block(o, o, n, n);
    auto zi = z_[i].segment(o, n);
    if (cross_[i]) {
      Zi.noalias() += S.transpose() * Ki;
      zi.noalias() += S.transpose() * ki;
    }
    Zi.noalias() += Ai.transpose() * ZLA;
    zi.noalias() += Ai.transpose() * costate;
  }
  for (int i = 0; i < N_; ++i) {
    Z_next_[i].swap(Z_[i]);
    z_next_[i].swap(z_[i]);
  }
  return true;
}

}  // namespace pilqr
