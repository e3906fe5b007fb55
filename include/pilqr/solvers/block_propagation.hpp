#pragma once
// The first half of a backward-pass step: pulling the next value function
// back through block-diagonal dynamics,
//   Q_x = l_x + A' V_x',  Q_u = l_u + B' V_x',
//   Q_xx = A' V_xx' A,    Q_ux = B' V_xx' A,    Q_uu = B' V_xx' B,
// one agent block at a time (O(N^2) small products instead of dense n^3).
//
// The products are templated on the agents' block sizes: when every agent
// has the same (n_i, m_i), fixed-size blocks let Eigen unroll and vectorize
// them, which matters because at these sizes the per-call overhead of
// dynamic-size products costs more than the arithmetic.
#include <vector>

#include "pilqr/trajectory.hpp"

namespace pilqr::detail {

struct BlockLayout {
  std::vector<int> x_offset, u_offset, nx, nu;
};

template <int NI, int MI>
void propagateValue(const BlockLayout& layout, const std::vector<Matrix>& A, const std::vector<Matrix>& B,
                    const Vector& Vx_next, const Matrix& Vxx_next, Vector& Qx, Vector& Qu, Matrix& VA,
                    Matrix& VB, Matrix& Qxx, Matrix& Qux, Matrix& Quu) {
  using AgentA = Eigen::Map<const Eigen::Matrix<double, NI, NI>>;
  using AgentB = Eigen::Map<const Eigen::Matrix<double, NI, MI>>;
  const int N = static_cast<int>(A.size());
  const Eigen::Index n = Vxx_next.rows();
  for (int i = 0; i < N; ++i) {
    const int oi = layout.x_offset[i], ni = layout.nx[i];
    const int pi = layout.u_offset[i], mi = layout.nu[i];
    const AgentA Ai(A[i].data(), ni, ni);
    const AgentB Bi(B[i].data(), ni, mi);
    const auto v = Vx_next.segment<NI>(oi, ni);
    Qx.segment<NI>(oi, ni).noalias() += Ai.transpose() * v;
    Qu.segment<MI>(pi, mi).noalias() += Bi.transpose() * v;
    // V_xx' A and V_xx' B, column block by column block.
    const auto V_cols = Vxx_next.block<Eigen::Dynamic, NI>(0, oi, n, ni);
    VA.block<Eigen::Dynamic, NI>(0, oi, n, ni).noalias() = V_cols.lazyProduct(Ai);
    VB.block<Eigen::Dynamic, MI>(0, pi, n, mi).noalias() = V_cols.lazyProduct(Bi);
  }
  for (int i = 0; i < N; ++i) {
    const int oi = layout.x_offset[i], ni = layout.nx[i];
    const int pi = layout.u_offset[i], mi = layout.nu[i];
    const AgentA Ai(A[i].data(), ni, ni);
    const AgentB Bi(B[i].data(), ni, mi);
    const auto VA_rows = VA.block<NI, Eigen::Dynamic>(oi, 0, ni, n);
    Qxx.block<NI, Eigen::Dynamic>(oi, 0, ni, n).noalias() = Ai.transpose().lazyProduct(VA_rows);
    Qux.block<MI, Eigen::Dynamic>(pi, 0, mi, n).noalias() = Bi.transpose().lazyProduct(VA_rows);
    const auto VB_rows = VB.block<NI, Eigen::Dynamic>(oi, 0, ni, VB.cols());
    Quu.block<MI, Eigen::Dynamic>(pi, 0, mi, VB.cols()).noalias() = Bi.transpose().lazyProduct(VB_rows);
  }
}

using PropagateValueFn = decltype(&propagateValue<Eigen::Dynamic, Eigen::Dynamic>);

// The fixed-size instance for a game whose agents all share one built-in
// block size, else the dynamic one.
inline PropagateValueFn selectPropagateValue(const BlockLayout& layout) {
  const auto uniform = [&](int nx, int nu) {
    for (size_t i = 0; i < layout.nx.size(); ++i)
      if (layout.nx[i] != nx || layout.nu[i] != nu) return false;
    return true;
  };
  if (uniform(4, 2)) return &propagateValue<4, 2>;
  if (uniform(6, 6)) return &propagateValue<6, 6>;
  return &propagateValue<Eigen::Dynamic, Eigen::Dynamic>;
}

}  // namespace pilqr::detail
