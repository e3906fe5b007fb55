#pragma once
// The backward pass's value-function update. The Hessian
//   V_xx = sym(Q_xx) - G'G - mu K'K   (G: m x n, K: m x n),
// from Q_xx's lower triangle, leaving V_xx exactly symmetric.
//   m <= kSmallControls: plain dot products over the short contiguous
//     columns, instantiated per m so the trip count is a constant (the
//     same summation order as a runtime loop: same bits);
//   larger m: Eigen's symmetric rank-m updates, which form the lower
//     triangle alone (half the arithmetic of the two full Gram products).
#include <Eigen/Core>

#include "pilqr/solvers/small_cholesky.hpp"
#include "pilqr/types.hpp"

namespace pilqr::detail {

namespace value_update {

template <int M>
double dot(const double* a, const double* b) {
  double sum = 0.0;
  for (int p = 0; p < M; ++p) sum += a[p] * b[p];
  return sum;
}

template <int M>
void subtractSmallGrams(Matrix& dst, const Matrix& G, double mu, const Matrix& K) {
  const Eigen::Index n = G.cols();
  for (Eigen::Index c = 0; c < n; ++c) {
    const double* gc = G.data() + c * M;
    const double* kc = K.data() + c * M;
    for (Eigen::Index r = c; r < n; ++r) {
      double value = dst(r, c) - dot<M>(G.data() + r * M, gc);
      if (mu != 0.0) value -= mu * dot<M>(K.data() + r * M, kc);
      dst(r, c) = value;
      dst(c, r) = value;
    }
  }
}

}  // namespace value_update

inline constexpr Eigen::Index kSmallControls = 12;

inline void subtractGrams(Matrix& dst, const Matrix& G, double mu, const Matrix& K) {
  const Eigen::Index n = G.cols(), m = G.rows();
  switch (m) {
    case 0: break;
    case 1: value_update::subtractSmallGrams<1>(dst, G, mu, K); return;
    case 2: value_update::subtractSmallGrams<2>(dst, G, mu, K); return;
    case 3: value_update::subtractSmallGrams<3>(dst, G, mu, K); return;
    case 4: value_update::subtractSmallGrams<4>(dst, G, mu, K); return;
    case 5: value_update::subtractSmallGrams<5>(dst, G, mu, K); return;
    case 6: value_update::subtractSmallGrams<6>(dst, G, mu, K); return;
    case 7: value_update::subtractSmallGrams<7>(dst, G, mu, K); return;
    case 8: value_update::subtractSmallGrams<8>(dst, G, mu, K); return;
    case 9: value_update::subtractSmallGrams<9>(dst, G, mu, K); return;
    case 10: value_update::subtractSmallGrams<10>(dst, G, mu, K); return;
    case 11: value_update::subtractSmallGrams<11>(dst, G, mu, K); return;
    case 12: value_update::subtractSmallGrams<12>(dst, G, mu, K); return;
    default: {
      auto lower = dst.selfadjointView<Eigen::Lower>();
      lower.rankUpdate(G.transpose(), -1.0);
      if (mu != 0.0) lower.rankUpdate(K.transpose(), -mu);
      break;
    }
  }
  // m = 0 (nothing to subtract) and the rank updates: mirror the lower triangle.
  for (Eigen::Index c = 0; c < n; ++c)
    for (Eigen::Index r = c + 1; r < n; ++r) dst(c, r) = dst(r, c);
}

// The value gradient V_x = Q_x + Q_ux' k - mu K'k (k: m, Q_ux and K: m x n).
// Up to kSmallControls, per-m dot products over the contiguous columns:
// Eigen's dynamic matrix-vector product costs more in setup than in
// arithmetic at these sizes.
inline void costateUpdate(Vector& Vx, const Vector& Qx, const Matrix& Qux, const Vector& k, double mu,
                          const Matrix& K) {
  const Eigen::Index n = Qux.cols(), m = Qux.rows();
  if (m == 0 || m > kSmallControls) {
    Vx = Qx;
    Vx.noalias() += Qux.transpose() * k;
    if (mu != 0.0) Vx.noalias() -= mu * (K.transpose() * k);
    return;
  }
  small_cholesky::dispatch(m, [&]<int M>() {
    for (Eigen::Index c = 0; c < n; ++c) {
      double value = Qx[c] + value_update::dot<M>(Qux.data() + c * M, k.data());
      if (mu != 0.0) value -= mu * value_update::dot<M>(K.data() + c * M, k.data());
      Vx[c] = value;
    }
  });
}

}  // namespace pilqr::detail
