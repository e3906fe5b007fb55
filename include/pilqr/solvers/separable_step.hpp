#pragma once
// The backward pass's policy step on the separable tail of the horizon: the
// knots after the agents' last contact. With no pair in range at step k or
// at any later one (and every agent's terminal cost its own), the value
// function V_{k+1} and the Q-function of step k are block diagonal by agent,
// and so are Q_uu + mu I, its factor, the gains and the new value function:
// the joint step is each agent's small one side by side.
//
// Each agent's block goes through the joint step's kernels (small_cholesky.hpp,
// value_update.hpp) in the same summation order; what the joint step adds
// for the cross blocks is exact zeros. For a joint control dimension up to
// kSmallControls, where the joint step uses those same plain loops, the
// results are the joint step's bit for bit, at sum_i O(n_i^3) instead of
// O(n^3) work (larger ones: Eigen's kernels, equal up to rounding).
//
// Allocation-free per step; setUp allocates.
#include <vector>

#include "pilqr/lq/lq_stage.hpp"
#include "pilqr/solvers/block_propagation.hpp"

namespace pilqr::detail {

class SeparableStepPolicy {
 public:
  // False (and solve() must not be called) when some agent has more
  // controls than the per-agent kernels take (kSmallControls).
  bool setUp(const BlockLayout& layout);

  // Step k's policy and value from the diagonal blocks of q (its cross
  // blocks are not read): writes kff, the diagonal blocks of K, V_x and the
  // diagonal blocks of V_xx. K's and V_xx's cross blocks are left as they
  // are: the caller keeps them zero. False when some agent's Q_uu + mu I is
  // not positive definite or its policy is not finite.
  bool solve(const LqStage& q, double mu, Vector& kff, Matrix& K, Vector& Vx, Matrix& Vxx);

  // The regularized joint Q_uu + mu I of q's diagonal blocks, cross blocks
  // zero (for the eigenvalue tests that follow a failed step).
  void regularizedControlHessian(const LqStage& q, double mu, Matrix& Quu_reg) const;

 private:
  template <int NI, int M>
  bool solveAgent(const LqStage& q, double mu, int agent, Vector& kff, Matrix& K, Vector& Vx, Matrix& Vxx);

  std::vector<int> x_offset_, u_offset_, nx_, nu_;
  // G', K' over one more row ((n_i + 1) x m_i) for agents of a state size
  // without a fixed-size instance, sized for the largest.
  std::vector<double> Gt_, Kt_;
};

}  // namespace pilqr::detail
