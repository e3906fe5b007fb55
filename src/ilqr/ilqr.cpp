// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/ilqr/ilqr.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <algorithm>
#include <stdexcept>

#include "pilqr/kernels/negative_curvature.hpp"
#include "pilqr/solver/solver_option_table.hpp"
#include "pilqr/core/no_malloc_guard.hpp"
#include "pilqr/solver/solver_common.hpp"
#include "pilqr/kernels/value_update.hpp"

namespace pilqr {
namespace {

// The position dimension P when every agent's model has the position-chain
// structure with the same P (so A_i = [I E_i; 0 I]), else 0.
int chainPositionDim(const JointDynamics& dynamics) {
  int P = 0;
  for (int i = 0; i < dynamics.agentCount(); ++i) {
    const DynamicsModel& model = dynamics.agentModel(i).model();
    if (!model.positionChainStructure() || (P != 0 && P != model.positionDim())) return 0;
    P = model.positionDim();
  }
  return P;
}

}  // namespace

IlqrSolver::Problem::Problem(const Game& game, Objective objective, const SolverOptions& options)
    : game(&game),
      evaluator(game, std::move(objective)),
      options(options),
      capacity_iterations(options.max_iterations),
      n(game.stateDim()),
      m(game.controlDim()),
      K(game.horizon),
      x0(game.jointInitialState()),
      dynamics(game),
      controlled(game.agentCount(), true),
      saved_controlled(game.agentCount(), true) {}

IlqrSolver::IlqrSolver(const Game& game, Objective objective, SolverOptions options)
    : p_(game, std::move(objective), options), ws_(game.controlDim()) {
  ws_.agent_costs.assign(game.agentCount(), 0.0);
  validateSolverOptions(p_.options);
  p_.own_term_hessians = p_.evaluator.hasVaryingOwnTerms();
  if (p_.K <= 0) throw std::invalid_argument("horizon must be positive");
  const int N = game.agentCount();
  ws_.A.resize(p_.K);
  ws_.B.resize(p_.K);
  for (int k = 0; k < p_.K; ++k) {
    for (int i = 0; i < N; ++i) {
      ws_.A[k].emplace_back(p_.dynamics.stateDim(i), p_.dynamics.stateDim(i));
      ws_.B[k].emplace_back(p_.dynamics.stateDim(i), p_.dynamics.controlDim(i));
    }
  }
  for (int i = 0; i < N; ++i) {
    p_.layout.x_offset.push_back(p_.dynamics.stateOffset(i));
    p_.layout.u_offset.push_back(p_.dynamics.controlOffset(i));
    p_.layout.nx.push_back(p_.dynamics.stateDim(i));
    p_.layout.nu.push_back(p_.dynamics.controlDim(i));
  }
  p_.layout.chain_position_dim = chainPositionDim(p_.dynamics);
  p_.propagate_value = detail::selectPropagateValue(p_.layout);
  p_.separable_available = N > 1 && ws_.separable_step.setUp(p_.layout);
  ws_.partitions.assign(N, p_.layout);
  for (auto& partition : ws_.partitions) partition.block.assign(N, 0);
  ws_.partition_fits.assign(N, 0);
  ws_.step_partition.assign(p_.K, -1);
  ws_.group_parent.assign(N, 0);
  ws_.group_id.assign(N, -1);
  ws_.derivatives.resize(p_.K);
  for (auto& d : ws_.derivatives) d.resize(game);
  ws_.k_ff.assign(p_.K, Vector::Zero(p_.m));
  ws_.candidate.x.assign(p_.K + 1, Vector::Zero(p_.n));
  ws_.candidate.u.assign(p_.K, Vector::Zero(p_.m));
  result_.trajectory = ws_.candidate;
  result_.gains.assign(p_.K, Matrix::Zero(p_.m, p_.n));
  result_.log.reserve(p_.capacity_iterations + 1);
  ws_.q.resize(p_.n, p_.m);
  for (Vector* v : {&ws_.Vx, &ws_.Vx_next, &ws_.dx, &ws_.lambda, &ws_.lambda_next}) v->setZero(p_.n);
  for (Vector* v : {&ws_.w, &ws_.direction, &ws_.du_lower, &ws_.du_upper, &ws_.box_residual}) v->setZero(p_.m);
  for (Matrix* M : {&ws_.Vxx, &ws_.Vxx_next, &ws_.VA}) M->setZero(p_.n, p_.n);
  ws_.Quu_reg.setZero(p_.m, p_.m);
  ws_.G.setZero(p_.m, p_.n);
  ws_.Gt.setZero(p_.n + 1, p_.m);
  ws_.Kt.setZero(p_.n + 1, p_.m);
  ws_.VB.setZero(p_.n, p_.m);
  for (const Agent& agent : game.agents) p_.bounded = p_.bounded || agent.hasControlBounds();
  p_.u_lower.setConstant(p_.m, -kInf);
  p_.u_upper.setConstant(p_.m, kInf);
  setUpBounds();
  p_.linearize_in_rollouts = p_.dynamics.sharesStepWork();
  if (p_.linearize_in_rollouts) {
    ws_.candidate_A = ws_.A;
    ws_.candidate_B = ws_.B;
  }
}

void IlqrSolver::setUpBounds() {
  if (!p_.bounded) return;
  for (int i = 0; i < p_.game->agentCount(); ++i) {
    const Agent& agent = p_.game->agents[i];
    const int pi = p_.dynamics.controlOffset(i), mi = p_.dynamics.controlDim(i);
    // A frozen agent keeps the controls it is given: no box for it.
    const bool boxed = p_.controlled[i];
    for (int c = 0; c < mi; ++c) {
      p_.u_lower[pi + c] = boxed && agent.u_min.size() > 0 ? agent.u_min[c] : -kInf;
      p_.u_upper[pi + c] = boxed && agent.u_max.size() > 0 ? agent.u_max[c] : kInf;
      if (p_.u_lower[pi + c] > p_.u_upper[pi + c])
        throw std::invalid_argument("agent " + agent.name + ": u_min exceeds u_max");
    }
  }
}

void IlqrSolver::projectControls(std::vector<Vector>& controls) const {
  if (!p_.bounded) return;
  for (auto& u : controls) u = u.cwiseMax(p_.u_lower).cwiseMin(p_.u_upper);
}

void IlqrSolver::setControlledAgents(const std::vector<bool>& controlled) {
  if (static_cast<int>(controlled.size()) != p_.game->agentCount())
    throw std::invalid_argument("setControlledAgents needs one flag per agent");
  std::copy(controlled.begin(), controlled.end(), p_.controlled.begin());
  setUpBounds();
}

void IlqrSolver::setAgentPartitioner(AgentPartitioner* partitioner) {
  if (partitioner && (p_.bounded || p_.evaluator.objective().constraints))
    throw std::invalid_argument("the block-diagonal backward pass needs a game without control bounds or constraints");
  p_.partitioner = partitioner;
  if (!p_.partitioner && !p_.layout.block.empty()) {
    p_.layout.block.clear();
    ws_.block_of_agent.clear();
  }
}

void IlqrSolver::refreshBlocks() {
  p_.partitioner->partition(result_.trajectory.x, ws_.block_of_agent);
  const bool one_block = std::all_of(ws_.block_of_agent.begin(), ws_.block_of_agent.end(), [](int b) { return b == 0; });
  if (one_block ? p_.layout.block.empty() : ws_.block_of_agent == p_.layout.block) return;
  // A new partition: bounded growth inside the solve (the blocks' buffers).
  [[maybe_unused]] MallocAllowedScope allowed;
  if (one_block) {
    p_.layout.block.clear();
    return;
  }
  p_.layout.block = ws_.block_of_agent;
  ws_.block_step.setBlocks(p_.layout, ws_.block_of_agent);
  // Block by block, nothing writes the cross blocks again: they must be zero.
  for (Matrix* M : {&ws_.q.Qxx, &ws_.q.Qux, &ws_.q.Quu, &ws_.Vxx, &ws_.Vxx_next}) M->setZero();
  for (auto& K : result_.gains) K.setZero();
}

void IlqrSolver::setOptions(const SolverOptions& options) {
  validateSolverOptions(options);
  if (options.max_iterations > p_.capacity_iterations)
    throw std::invalid_argument("max_iterations exceeds the value the solver was set up with");
  p_.options = options;
}

PotentialIlqr::PotentialIlqr(const Game& game, SolverOptions options)
    : IlqrSolver(game, Objective::potential(game), options) {
  const PotentialCheck check = checkPotential(game);
  if (!check.is_potential)
    throw std::invalid_argument("not a potential game: " + check.violations.front());
}

const SolveResult& IlqrSolver::solve() {
  for (auto& u : result_.trajectory.u) u.setZero();
  projectControls(result_.trajectory.u);  // zero may lie outside the box
  return run();
}

const SolveResult& IlqrSolver::solve(const std::vector<Vector>& initial_controls) {
  detail::copyWarmStart(initial_controls, result_.trajectory.u);
  projectControls(result_.trajectory.u);
  return run();
}

double IlqrSolver::predictedDecrease(const std::vector<Vector>& controls) {
  detail::copyWarmStart(controls, result_.trajectory.u);
  projectControls(result_.trajectory.u);
  result_.cost = rolloutNominal();
  if (!std::isfinite(result_.cost)) return kInf;
  linearizeNominal();
  if (!backwardPass(0.0, HessianModel::kSecondOrder)) return kInf;
  const double predicted = -(ws_.expected_linear + ws_.expected_quadratic);
  return std::isfinite(predicted) ? predicted : kInf;
}

bool IlqrSolver::withinLimits(const Vector& v) const { return detail::withinLimits(v, p_.options); }

double IlqrSolver::rolloutNominal() {
  auto& x = result_.trajectory.x;
  const auto& u = result_.trajectory.u;
  x[0] = p_.x0;
  double cost = 0.0;
  for (int k = 0; k < p_.K; ++k) {
    if (!withinLimits(x[k]) || !withinLimits(u[k])) return kInf;
    cost += p_.evaluator.stage(k, x[k], u[k]);
    p_.dynamics.step(x[k], u[k], x[k + 1]);
  }
  if (!withinLimits(x[p_.K])) return kInf;
  cost += p_.evaluator.terminal(x[p_.K]);
  return std::isfinite(cost) ? cost : kInf;
}

void IlqrSolver::acceptCandidate(double cost) {
  std::swap(result_.trajectory.x, ws_.candidate.x);
  std::swap(result_.trajectory.u, ws_.candidate.u);
  result_.cost = cost;
  if (p_.linearize_in_rollouts) {
    std::swap(ws_.A, ws_.candidate_A);
    std::swap(ws_.B, ws_.candidate_B);
  }
}

void IlqrSolver::linearizeNominal(bool with_dynamics) {
  const auto& x = result_.trajectory.x;
  const auto& u = result_.trajectory.u;
  for (int k = 0; k < p_.K; ++k) {
    if (with_dynamics) p_.dynamics.linearize(x[k], u[k], ws_.A[k], ws_.B[k]);
    p_.evaluator.stageDerivatives(k, x[k], u[k], ws_.derivatives[k], p_.options.curvature_floor);
  }
  updatePartitions();
  if (p_.partitioner) refreshBlocks();
}

void IlqrSolver::updatePartitions() {
  // Walking back from the horizon's end, the pairs in range at step k or
  // later link the agents into groups (union-find); a new partition is
  // recorded where two groups merge, and the steps from where all agents
  // form one group back to the start run joint (-1).
  std::fill(ws_.step_partition.begin(), ws_.step_partition.end(), -1);
  if (!p_.separable_available) return;
  const int N = p_.game->agentCount();
  for (int i = 0; i < N; ++i) ws_.group_parent[i] = i;
  const auto root = [&](int a) {
    while (ws_.group_parent[a] != a) a = ws_.group_parent[a] = ws_.group_parent[ws_.group_parent[a]];
    return a;
  };
  int groups = N, recorded = 0;
  bool merged = true;
  for (int k = p_.K - 1; k >= 0; --k) {
    const auto& d = ws_.derivatives[k];
    for (std::size_t s = 0; s < d.couplings.size(); ++s) {
      if (!d.couplings[s].active) continue;
      const auto& pair = p_.game->couplings[d.coupling_index[s]];
      const int a = root(pair.first), b = root(pair.second);
      if (a == b) continue;
      ws_.group_parent[a] = b;
      --groups;
      merged = true;
    }
    if (groups == 1) return;
    if (merged) {
      // Group ids in the order of the agents' first appearance.
      std::fill(ws_.group_id.begin(), ws_.group_id.end(), -1);
      auto& block = ws_.partitions[recorded].block;
      for (int i = 0, next = 0; i < N; ++i) {
        const int r = root(i);
        if (ws_.group_id[r] < 0) ws_.group_id[r] = next++;
        block[i] = ws_.group_id[r];
      }
      ws_.partition_fits[recorded] = ws_.separable_step.fits(ws_.partitions[recorded]);
      ++recorded;
      merged = false;
    }
    ws_.step_partition[k] = ws_.partition_fits[recorded - 1] ? recorded - 1 : -1;
  }
}

void IlqrSolver::freezeUncontrolled(VectorRef Qu, MatrixRef Qux, MatrixRef Quu) const {
  // A frozen agent's controls get the trivial subproblem k = 0, K = 0. Plain
  // loops over the columns: a best response runs this for every frozen agent
  // at every step of every pass, and Eigen's strided row blocks cost more
  // than the stores.
  const Eigen::Index n = Qux.cols(), m = Quu.cols();
  for (int i = 0; i < p_.game->agentCount(); ++i) {
    if (p_.controlled[i]) continue;
    const Eigen::Index pi = p_.dynamics.controlOffset(i), end = pi + p_.dynamics.controlDim(i);
    for (Eigen::Index r = pi; r < end; ++r) Qu[r] = 0.0;
    for (Eigen::Index c = 0; c < n; ++c) {
      double* column = Qux.data() + c * Qux.outerStride();
      for (Eigen::Index r = pi; r < end; ++r) column[r] = 0.0;
    }
    for (Eigen::Index c = 0; c < m; ++c) {
      double* column = Quu.data() + c * Quu.outerStride();
      if (c >= pi && c < end) {
        for (Eigen::Index r = 0; r < m; ++r) column[r] = r == c ? 1.0 : 0.0;
      } else {
        for (Eigen::Index r = pi; r < end; ++r) column[r] = 0.0;
      }
    }
  }
}

bool IlqrSolver::factorizeRegularized(double mu) {
  ws_.Quu_reg = ws_.q.Quu;
  ws_.Quu_reg.diagonal().array() += mu;
  return ws_.cholesky.compute(ws_.Quu_reg);
}

bool IlqrSolver::backwardPass(double mu, HessianModel model) {
  const int N = p_.game->agentCount();
  const bool second_order = model != HessianModel::kGaussNewton;
  const bool exact_costs = model == HessianModel::kSecondOrder;
  auto& gains = result_.gains;
  ws_.expected_linear = 0.0;
  ws_.expected_quadratic = 0.0;
  ws_.failed_step = -1;
  ++result_.backward_passes;
  p_.evaluator.terminalGradient(result_.trajectory.x[p_.K], ws_.Vx_next);
  ws_.Vxx_next.setZero();
  p_.evaluator.addTerminalHessians(result_.trajectory.x[p_.K], ws_.Vxx_next, !exact_costs);
  p_.evaluator.addConstraintHessian(p_.K, result_.trajectory.x[p_.K], ws_.Vxx_next, !exact_costs);  // AL terms, knot K
  // Steps whose rest of the horizon splits the agents into groups run group
  // by group (separable_step.hpp); the value function's cross blocks stay
  // zero there, and the groups only merge towards the start.
  const bool may_separate = p_.options.separable_tail && p_.separable_available && !p_.bounded &&
                            !p_.evaluator.objective().constraints && p_.layout.block.empty();
  if (may_separate && ws_.step_partition[p_.K - 1] >= 0) ws_.Vxx.setZero();

  for (int k = p_.K - 1; k >= 0; --k) {
    // The deadline, step by step: a long horizon's pass is the largest unit of work.
    if (ws_.deadline.expired()) {
      ws_.failed_step = -1;  // no curvature verdict
      return false;
    }
    const auto& A = ws_.A[k];
    const auto& B = ws_.B[k];
    const auto& d = ws_.derivatives[k];
    const detail::BlockLayout* groups =
        may_separate && ws_.step_partition[k] >= 0 ? &ws_.partitions[ws_.step_partition[k]] : nullptr;
    // The Q-function of step k: stage terms plus the propagated value.
    ws_.q.Qx = d.lx;
    ws_.q.Qu = d.lu;
    p_.propagate_value(groups ? *groups : p_.layout, A, B, ws_.Vx_next, ws_.Vxx_next, ws_.q.Qx, ws_.q.Qu, ws_.VA, ws_.VB, ws_.q.Qxx,
                     ws_.q.Qux, ws_.q.Quu);
    p_.evaluator.addConstantStageHessians(ws_.q.Qxx, ws_.q.Quu);
    if (second_order && p_.options.dynamics_curvature) {
      // Second-order (DDP) term: curvature of each agent's dynamics weighted
      // by its next-step costate.
      const auto& x = result_.trajectory.x[k];
      const auto& u = result_.trajectory.u[k];
      for (int i = 0; i < N; ++i) {
        const int oi = p_.dynamics.stateOffset(i), ni = p_.dynamics.stateDim(i);
        const int pi = p_.dynamics.controlOffset(i), mi = p_.dynamics.controlDim(i);
        p_.dynamics.agent(i).addCurvature(x.segment(oi, ni), u.segment(pi, mi), ws_.Vx_next.segment(oi, ni),
                                        ws_.q.Qxx.block(oi, oi, ni, ni), ws_.q.Qux.block(pi, oi, mi, ni),
                                        ws_.q.Quu.block(pi, pi, mi, mi));
      }
    }
    p_.evaluator.addCouplingHessians(d, ws_.q.Qxx, !exact_costs);
    if (p_.own_term_hessians) p_.evaluator.addOwnTermHessians(d, ws_.q.Qxx, ws_.q.Quu, ws_.q.Qux, !exact_costs);
    p_.evaluator.addConstraintHessian(k, result_.trajectory.x[k], ws_.q.Qxx, !exact_costs);  // AL terms, knot k
    freezeUncontrolled(ws_.q.Qu, ws_.q.Qux, ws_.q.Quu);

    // Levenberg-Marquardt: Q_uu + mu I for the policy only (see the value update
    // below). Unbounded, it must be positive definite; bounded, only on the box
    // QP's free controls (a clamped direction may have negative curvature).
    const bool blocks = !p_.layout.block.empty();
    if (groups) ++result_.separable_steps;
    const bool ok = p_.bounded     ? boundedPolicy(k, mu)
                    : blocks    ? ws_.block_step.solve(ws_.q, mu, ws_.k_ff[k], gains[k], ws_.Vx, ws_.Vxx, ws_.expected_linear,
                                                      ws_.expected_quadratic)
                    : groups    ? separablePolicy(k, mu, *groups)
                                : factorizeRegularized(mu) && unconstrainedPolicy(k, mu);
    if (!ok) {
      // The joint Q_uu + mu I, for the eigenvalue tests that follow a failure.
      if (blocks) {
        ws_.Quu_reg = ws_.q.Quu;
        ws_.Quu_reg.diagonal().array() += mu;
      }
      if (groups) ws_.separable_step.regularizedControlHessian(ws_.q, mu, *groups, ws_.Quu_reg);
      ws_.failed_step = k;
      return false;
    }
    if (!blocks && !groups) {
      ws_.Vxx = ws_.q.Qxx;
      detail::subtractGrams(ws_.Vxx, ws_.Gt, mu, ws_.Kt);
    }
    // A non-finite V_xx shows up one step earlier in K's finiteness check.
    if (!ws_.Vx.allFinite()) return false;
    ws_.Vx.swap(ws_.Vx_next);
    ws_.Vxx.swap(ws_.Vxx_next);
  }
  return true;
}

bool IlqrSolver::unconstrainedPolicy(int k, double mu) {
  // With L L' = Q_uu + mu I and G = L^-1 Q_ux:
  //   k = -L'^-1 L^-1 Q_u,  K = -L'^-1 G,
  //   V_x = Q_x + Q_ux' k - mu K'k,  V_xx = Q_xx - G'G - mu K'K,
  // which is V_xx = Q_xx + K'Q_uu K + K'Q_ux + Q_ux'K with the
  // unregularized Q_uu (Tassa et al. 2012): mu shapes the policy only.
  auto& K = result_.gains[k];
  auto& kff = ws_.k_ff[k];
  if (!detail::solveGains(ws_.cholesky, ws_.q.Qux, ws_.q.Qu, ws_.Gt, ws_.Kt, K, kff)) return false;

  // Expected decrease under the unregularized model: k'Q_u + k'Q_uu k / 2,
  // where k'(Q_uu + mu I) k = -k'Q_u.
  const double kq = kff.dot(ws_.q.Qu);
  ws_.expected_linear += kq;
  ws_.expected_quadratic += 0.5 * (-kq - mu * kff.squaredNorm());
  detail::costateUpdate(ws_.Vx, ws_.q.Qx, ws_.q.Qux, kff, mu, K);
  return true;
}

bool IlqrSolver::separablePolicy(int k, double mu, const detail::BlockLayout& groups) {
  auto& K = result_.gains[k];
  auto& kff = ws_.k_ff[k];
  K.setZero();  // its cross blocks
  if (!ws_.separable_step.solve(ws_.q, mu, groups, kff, K, ws_.Vx, ws_.Vxx)) return false;
  // unconstrainedPolicy's expected decrease, over the joint vectors.
  const double kq = kff.dot(ws_.q.Qu);
  ws_.expected_linear += kq;
  ws_.expected_quadratic += 0.5 * (-kq - mu * kff.squaredNorm());
  return true;
}

bool IlqrSolver::boundedPolicy(int k, double mu) {
  // The feedforward step minimizes the model over the box
  //   min 1/2 du'(Q_uu + mu I) du + Q_u'du,  u_min - u_k <= du <= u_max - u_k,
  // over the knot's joint controls (warm-started from the last k). The
  // gains act on the free controls F only: K_F = -(Q_uu + mu I)_FF^-1 Q_ux,F,
  // clamped rows zero, so a clamped control stays at its bound to first order.
  // With L_F L_F' = (Q_uu + mu I)_FF and G = L_F^-1 Q_ux,F (clamped rows zero),
  //   V_xx = Q_xx + K'Q_uu K + K'Q_ux + Q_ux'K = Q_xx - G'G - mu K'K,
  //   V_x = Q_x + Q_ux'k + K'Q_uu k + K'Q_u = Q_x + Q_ux'k - mu K'k + K'r,
  // r = (Q_uu + mu I) k + Q_u the QP's gradient (zero on F at its optimum).
  auto& K = result_.gains[k];
  auto& kff = ws_.k_ff[k];
  const auto& u = result_.trajectory.u[k];
  ws_.Quu_reg = ws_.q.Quu;
  ws_.Quu_reg.diagonal().array() += mu;
  ws_.du_lower = p_.u_lower - u;
  ws_.du_upper = p_.u_upper - u;
  kff.setZero();  // from du = 0: the free set starts as the controls not pushing against a bound
  const BoxQpStatus status = ws_.box_qp.solve(ws_.Quu_reg, ws_.q.Qu, ws_.du_lower, ws_.du_upper, kff);
  if (status == BoxQpStatus::kNotPositiveDefinite) return false;
  ws_.G = ws_.q.Qux;
  ws_.box_qp.solveFreeLower(ws_.G);
  K = -ws_.G;
  ws_.box_qp.solveFreeUpper(K);
  if (!kff.allFinite() || !K.allFinite()) return false;
  ws_.Gt.topRows(p_.n) = ws_.G.transpose();
  ws_.Kt.topRows(p_.n) = K.transpose();

  // Expected decrease under the unregularized model: k'Q_u + k'Q_uu k / 2.
  ws_.box_residual = ws_.q.Qu;
  ws_.box_residual.noalias() += ws_.Quu_reg * kff;  // r
  const double kq = kff.dot(ws_.q.Qu);
  const double kHk = kff.dot(ws_.box_residual) - kq;  // k'(Q_uu + mu I)k
  ws_.expected_linear += kq;
  ws_.expected_quadratic += 0.5 * (kHk - mu * kff.squaredNorm());
  ws_.Vx = ws_.q.Qx;
  ws_.Vx.noalias() += ws_.q.Qux.transpose() * kff;
  if (mu != 0.0) ws_.Vx.noalias() -= mu * (K.transpose() * kff);
  ws_.Vx.noalias() += K.transpose() * ws_.box_residual;
  return true;
}

bool IlqrSolver::solveBackward() {
  // The second-order model (dynamics curvature, exact pair Hessians) is the
  // better local model but can be indefinite, badly so early on when agents
  // pass through each other. While mu is small, a failure lets mu grow; past
  // gauss_newton_switch the positive semidefinite Gauss-Newton model is used
  // for this iteration instead, rather than inflating mu until every step is tiny.
  // With ws_.convex_costs the convex-costs model replaces the second-order one
  // at mu >= gauss_newton_switch (where the damped Gauss-Newton steps it
  // replaces ran) and backs it up below, where the exact model, whenever it
  // is positive definite, keeps the endgame's fast convergence.
  ws_.used_gauss_newton = false;
  const bool below_switch = ws_.reg.mu < p_.options.gauss_newton_switch;
  if ((!ws_.convex_costs || below_switch) && backwardPass(ws_.reg.mu, HessianModel::kSecondOrder)) return true;
  if (ws_.convex_costs && backwardPass(ws_.reg.mu, HessianModel::kConvexCosts)) return true;
  if (below_switch) {
    skipHopelessRegularization();
    return false;
  }
  // The Gauss-Newton pass runs at the second-order model's mu (a damped
  // step while that model is badly indefinite) until released (see run():
  // reg_gn.factor == 0 marks "follows reg"); then at its own mu,
  // which it needs only to shorten steps: its Q_uu is positive definite.
  if (ws_.reg_gn.factor == 0.0) ws_.reg_gn.mu = ws_.reg.mu;
  ws_.used_gauss_newton = true;
  while (!backwardPass(ws_.reg_gn.mu, HessianModel::kGaussNewton)) {
    if (ws_.reg_gn.mu >= p_.options.regularization_max || ws_.deadline.expired()) {
      ws_.used_gauss_newton = false;
      return false;
    }
    ws_.reg_gn.increase(p_.options);
  }
  return true;
}

void IlqrSolver::noteStepModel(double step_size) {
  // Damped Gauss-Newton steps (at the second-order model's mu) serve while
  // that model is badly indefinite for a few iterations, as on the
  // intersection's first ones, where they take full steps. When they keep
  // needing backtracking, the Gauss-Newton model itself is poor: it drops
  // the dynamics' curvature, which the unicycle's heading makes large when
  // many pairs push at once (the circle: some 50 damped iterations at alpha 1/4
  // to 1/2). What made the second-order model indefinite there is the pair
  // terms' across-separation curvature, so from here on the model that
  // keeps the dynamics' curvature and takes the costs' Gauss-Newton
  // Hessians stands in for the second-order one (solveBackward), at the
  // shared mu, which then shrinks on accepted steps. The saddle test at
  // convergence still uses the exact second-order model.
  const bool damped_gauss_newton = ws_.used_gauss_newton && ws_.reg_gn.factor == 0.0;
  if (!damped_gauss_newton || step_size >= 1.0) {
    ws_.backtracked_gauss_newton_steps = 0;
    return;
  }
  ++ws_.backtracked_gauss_newton_steps;
  if (p_.options.convex_costs_after > 0 && ws_.backtracked_gauss_newton_steps >= p_.options.convex_costs_after)
    ws_.convex_costs = true;
}

void IlqrSolver::noteModelMismatch(double achieved, double predicted, double step_size, double threshold) {
  // Along a direction where the model's curvature h_m exceeds the true h
  // (RK4's dynamics curvature is taken with its Euler part), a step of size
  // a achieves (1 - a c / 2) / (1 - a / 2) times its prediction, c = h / h_m,
  // and every later prediction understates the gain left by 1 / c: linear
  // convergence, which a prediction just below the tolerance must not end
  // (three unicycles in exact symmetry stopped at gaps 1.2e-6). Exact for one
  // quadratic direction, which dominates once the others have converged. A
  // prediction far below the tolerance is too close to rounding to tell.
  ws_.mismatch = 1.0;
  if (!(predicted > 1e-3 * threshold) || !(step_size > 0.0)) return;
  const double ratio = achieved / predicted;
  if (!(ratio > 1.0)) return;
  const double c = (2.0 / step_size) * (1.0 - ratio * (1.0 - 0.5 * step_size));
  ws_.mismatch = c > 0.0 ? 1.0 / c : kInf;
}

void IlqrSolver::skipHopelessRegularization() {
  // The failed pass stopped at one step with Q_uu + mu I indefinite there;
  // its most negative eigenvalue lambda says that every mu up to
  // mu - lambda fails at that step again (for the same propagated value).
  // Rather than spending a backward pass on each of those values of the
  // schedule, advance the schedule past them, stopping before the value the
  // caller's increase then tries (and never beyond gauss_newton_switch,
  // where the Gauss-Newton model takes over). The box QP needs positive
  // definiteness on its free controls only: there the schedule is left alone.
  if (p_.bounded || ws_.failed_step < 0) return;
  if (!negativeCurvatureDirection(ws_.Quu_reg, ws_.direction, ws_.w)) return;
  ws_.w.noalias() = ws_.Quu_reg * ws_.direction;
  const double lambda = ws_.direction.dot(ws_.w);
  if (!(lambda < 0.0)) return;
  const double needed = ws_.reg.mu - lambda;
  for (;;) {
    const Regularization before = ws_.reg;
    ws_.reg.increase(p_.options);  // the value the caller would try next
    const double next = ws_.reg.mu;
    ws_.reg = before;
    if (!(next < needed && next < p_.options.gauss_newton_switch && next < p_.options.regularization_max)) return;
    ws_.reg.increase(p_.options);  // skip it
  }
}

IlqrSolver::Stall IlqrSolver::examineStall(int& escapes, double mu_used) {
  // Descent has stalled. With mu = 0 the second-order model's Q_uu is
  // positive definite at every step exactly when the control Hessian is: a
  // local minimum. Otherwise this is a saddle, typically a symmetric one (two
  // agents swapping places head-on, where the gradient has no sideways
  // component), which is never reported converged.
  ws_.saddle_test_passed = backwardPass(0.0, HessianModel::kSecondOrder);
  if (!ws_.saddle_test_passed) {
    if (ws_.failed_step < 0) return Stall::kNotYet;  // a non-finite value function, not curvature
    if (escapes < p_.options.max_saddle_escapes &&
        escapeSaddle(p_.options.tolerance * std::max(1.0, std::abs(result_.cost)))) {
      ++escapes;
      return Stall::kEscaped;
    }
    // No step along the negative curvature lowers the objective: a saddle
    // of it. In a potential game that is still an equilibrium when no agent
    // alone can improve by more than the tolerance (a saddle of P across
    // agents, e.g. eight swapping on a circle). That test runs each agent's
    // own model at mu = 0, so the cap on mu_used (a step short for mu's sake)
    // has no part in it: first-order stationarity suffices to ask. (A bicycle
    // steering near tan's pole, where RK4's curvature taken with its Euler
    // part turns the model indefinite at a strict local Nash point, stalled
    // 90 iterations at mu 0.67-1.34 and its best response failed its line
    // search at its optimum.)
    result_.stationarity = stationarityMeasure();
    if (!(result_.stationarity <= p_.options.stationarity_tolerance)) return Stall::kNotYet;
    return unilateralStall(escapes);
  }
  // A local minimum of the model. Its full step's decrease bounds what any
  // controlled agent can gain by deviating alone (in a potential game J_i - P
  // does not depend on agent i's controls, and a subspace's minimum is no
  // lower): converged when that is within the tolerance of the certificate's
  // gap, relative to each agent's own cost, and the gradient is small.
  if (!stationaryEnough(mu_used)) return Stall::kNotYet;
  const double predicted = -(ws_.expected_linear + ws_.expected_quadratic) * ws_.mismatch;
  return predicted <= p_.options.tolerance * gapScale() ? Stall::kConverged : Stall::kNotYet;
}

IlqrSolver::Stall IlqrSolver::unilateralStall(int& escapes) {
  // Agent by agent, the others fixed: a deviation of agent i alone changes
  // P exactly as it changes J_i (Theorem 2), so each test and each step is
  // on the objective, with agent i's own gap as the yardstick.
  p_.evaluator.agentCosts(result_.trajectory, ws_.agent_costs);
  std::copy(p_.controlled.begin(), p_.controlled.end(), p_.saved_controlled.begin());
  Stall outcome = Stall::kConverged;
  const bool several = std::count(p_.saved_controlled.begin(), p_.saved_controlled.end(), true) > 1;
  for (int i = 0; i < p_.game->agentCount() && outcome != Stall::kEscaped; ++i) {
    if (!p_.saved_controlled[i]) continue;
    const bool may_step = escapes < p_.options.max_saddle_escapes;
    if (outcome == Stall::kSaddle && !may_step) break;  // no later agent can change the verdict
    for (int j = 0; j < p_.game->agentCount(); ++j) p_.controlled[j] = j == i;
    setUpBounds();
    const double required = p_.options.tolerance * std::max(1.0, std::abs(ws_.agent_costs[i]));
    if (backwardPass(0.0, HessianModel::kSecondOrder)) {
      // Its own model is convex: it predicts agent i's best gain.
      if (-(ws_.expected_linear + ws_.expected_quadratic) <= required) continue;
      outcome = may_step && unilateralStep(required) ? Stall::kEscaped : Stall::kSaddle;
    } else if (ws_.failed_step < 0 || (may_step && escapeSaddle(required))) {
      outcome = ws_.failed_step < 0 ? Stall::kSaddle : Stall::kEscaped;
    } else if (several) {
      // No step along agent i's own negative curvature gains more than the
      // tolerance, but a gain along a curvature that only a whole best
      // response follows is not seen that way (sixteen unicycles on a circle:
      // every probe failed, the certificate's best responses gained 1e-5):
      // the certificate's best response decides.
      const Stall verdict = unilateralBestResponse(required, may_step);
      if (verdict != Stall::kConverged) outcome = verdict;
    }
    // One agent controlled (a best response itself): its probe is the joint
    // test, and no step along its negative curvature gains more than the
    // tolerance: stable to the tolerance.
  }
  if (outcome == Stall::kEscaped) ++escapes;
  std::copy(p_.saved_controlled.begin(), p_.saved_controlled.end(), p_.controlled.begin());
  setUpBounds();
  return outcome;
}

IlqrSolver::Stall IlqrSolver::unilateralBestResponse(double required, bool may_step) {
  // The certificate's best-response options (defaultCertificateOptions, one
  // layer up: the defaults with a tight tolerance and room for many
  // iterations), not this solve's; the deadline and stop request are this
  // solve's. Made once, at the first saddle that needs it.
  SolverOptions options;
  options.tolerance = 1e-12;
  options.max_iterations = 500;
  options.deadline = ws_.deadline.at();
  options.time_budget = 0.0;
  options.stop_request = p_.options.stop_request;
  {
    [[maybe_unused]] MallocAllowedScope allowed;
    if (!best_response_) best_response_ = std::make_unique<IlqrSolver>(*p_.game, p_.evaluator.objective(), options);
    best_response_->setOptions(options);
    best_response_->setObjective(p_.evaluator.objective());
  }
  best_response_->setControlledAgents(p_.controlled);  // the agent alone (unilateralStall restores the set)
  best_response_->setInitialState(p_.x0);
  const SolveResult& br = best_response_->solve(result_.trajectory.u);
  const bool normal = br.status == SolverStatus::kConverged || br.status == SolverStatus::kMaxIterations;
  if (!normal || !std::isfinite(br.cost)) return Stall::kSaddle;
  // A deviation of agent i alone changes the objective as it changes J_i.
  if (!(result_.cost - br.cost > required)) return Stall::kConverged;
  if (!may_step) return Stall::kSaddle;
  for (int k = 0; k < p_.K; ++k) result_.trajectory.u[k] = br.trajectory.u[k];
  result_.cost = rolloutNominal();
  linearizeNominal();
  return Stall::kEscaped;
}

bool IlqrSolver::unilateralStep(double required) {
  // The last (one agent's) backward pass's step, backtracked.
  for (double alpha = 1.0; alpha > 1e-4; alpha *= 0.5) {
    const double cost = forwardPass(alpha);
    if (cost < result_.cost - required) {
      acceptCandidate(cost);
      linearizeNominal(!p_.linearize_in_rollouts);
      return true;
    }
  }
  return false;
}

double IlqrSolver::gapScale() {
  // min over the controlled agents of max(1, |J_i|): the certificate's gap
  // of the agent with the smallest own cost is the most sensitive.
  p_.evaluator.agentCosts(result_.trajectory, ws_.agent_costs);
  double scale = kInf;
  for (int i = 0; i < p_.game->agentCount(); ++i)
    if (p_.controlled[i]) scale = std::min(scale, std::max(1.0, std::abs(ws_.agent_costs[i])));
  return std::isfinite(scale) ? scale : 1.0;
}

bool IlqrSolver::escapeSaddle(double required) {
  // At a saddle (the mu = 0 pass just failed at ws_.failed_step): step along
  // Q_uu's most negative eigenvector at the failing step, letting later steps
  // follow the feedback gains, if that lowers the cost.
  const int k = ws_.failed_step;
  if (p_.bounded) {
    // Only the box QP's free controls can move: look for negative curvature
    // on their block (a clamped control's direction would be projected away).
    for (int j = 0; j < p_.m; ++j) {
      if (ws_.box_qp.isFree(j)) continue;
      ws_.Quu_reg.row(j).setZero();
      ws_.Quu_reg.col(j).setZero();
      ws_.Quu_reg(j, j) = 1.0;
    }
  }
  if (!negativeCurvatureDirection(ws_.Quu_reg, ws_.direction, ws_.w)) return false;
  // The trial controls are projected onto the box in the forward pass.
  for (int j = 0; j < p_.K; ++j) ws_.k_ff[j].setZero();
  for (int j = 0; j <= k; ++j) result_.gains[j].setZero();
  const double threshold = required;
  // Step k's quadratic model predicts the change +-s Q_u'd + s^2 lambda / 2
  // for a step s along +-d. The full step is always tried (there the model
  // is least reliable, and a real escape, agents passing each other, is
  // long); the halvings stop once the better sign's predicted decrease falls
  // below a quarter of the acceptance threshold, since shorter steps would
  // fail that test too, up to the model's error. A stationary point with
  // slight negative curvature then costs a few rollouts, not 28.
  ws_.w.noalias() = ws_.Quu_reg * ws_.direction;
  const double curvature = ws_.direction.dot(ws_.w);  // negative
  const double slope = std::abs(ws_.direction.dot(ws_.q.Qu));
  for (double step = 1.0; step > 1e-4; step *= 0.5) {
    if (step < 1.0 && slope * step - 0.5 * curvature * step * step < 0.25 * threshold) break;
    for (double sign : {1.0, -1.0}) {
      ws_.k_ff[k] = (sign * step) * ws_.direction;
      const double cost = forwardPass(1.0);
      if (cost < result_.cost - required) {
        acceptCandidate(cost);
        linearizeNominal(!p_.linearize_in_rollouts);
        return true;
      }
    }
  }
  return false;
}

double IlqrSolver::forwardPass(double alpha) {
  const auto& x = result_.trajectory.x;
  const auto& u = result_.trajectory.u;
  auto& xn = ws_.candidate.x;
  auto& un = ws_.candidate.u;
  ++result_.forward_passes;
  xn[0] = p_.x0;
  double cost = 0.0;
  for (int k = 0; k < p_.K; ++k) {
    // The deadline, step by step as in the backward pass: a trial cut short is rejected, and the
    // line search then stops (a long horizon's rollout is as long as a pass).
    if (ws_.deadline.expired()) return kInf;
    ws_.dx = xn[k] - x[k];
    un[k] = u[k] + alpha * ws_.k_ff[k];
    un[k].noalias() += result_.gains[k] * ws_.dx;
    if (p_.bounded) un[k] = un[k].cwiseMax(p_.u_lower).cwiseMin(p_.u_upper);  // projected line search
    if (!withinLimits(un[k])) return kInf;
    cost += p_.evaluator.stage(k, xn[k], un[k]);
    if (p_.linearize_in_rollouts)
      p_.dynamics.stepAndLinearize(xn[k], un[k], xn[k + 1], ws_.candidate_A[k], ws_.candidate_B[k]);
    else
      p_.dynamics.step(xn[k], un[k], xn[k + 1]);
    if (!withinLimits(xn[k + 1])) return kInf;
  }
  cost += p_.evaluator.terminal(xn[p_.K]);
  return std::isfinite(cost) ? cost : kInf;
}

void IlqrSolver::record(int iteration, double step_size, double expected) {
  if (p_.options.iteration_observer) p_.options.iteration_observer->onIteration(iteration, result_.cost);
  if (p_.recorder) p_.recorder->capture(result_.trajectory, detail::nowMs() - ws_.start_time);
  if (result_.log.size() == result_.log.capacity()) return;  // never reallocate inside solve()
  result_.log.push_back(
      {iteration, result_.cost, usedRegularization(), step_size, expected, detail::nowMs() - ws_.start_time});
}

double IlqrSolver::stationarityMeasure() {
  // Adjoint recursion: lambda_K = dJ/dx_K, lambda_k = l_x + A_k' ws_.lambda{k+1},
  // dJ/du_k = l_u + B_k' ws_.lambda{k+1}; plain loops over the per-agent blocks
  // keep it allocation-free.
  const int N = p_.game->agentCount();
  p_.evaluator.terminalGradient(result_.trajectory.x[p_.K], ws_.lambda);
  double squared = 0.0;
  for (int k = p_.K - 1; k >= 0; --k) {
    const auto& d = ws_.derivatives[k];
    for (int i = 0; i < N; ++i) {
      const int oi = p_.layout.x_offset[i], ni = p_.layout.nx[i], pi = p_.layout.u_offset[i], mi = p_.layout.nu[i];
      const Matrix& A = ws_.A[k][i];
      const Matrix& B = ws_.B[k][i];
      if (p_.controlled[i]) {
        const Vector& u = result_.trajectory.u[k];
        for (int c = 0; c < mi; ++c) {
          double g = d.lu[pi + c];
          for (int r = 0; r < ni; ++r) g += B(r, c) * ws_.lambda[oi + r];
          // Projected gradient: a component pushing against an active bound does not count.
          const int j = pi + c;
          if (p_.bounded) g = u[j] - std::min(std::max(u[j] - g, p_.u_lower[j]), p_.u_upper[j]);
          squared += g * g;
        }
      }
      for (int c = 0; c < ni; ++c) {
        double v = d.lx[oi + c];
        for (int r = 0; r < ni; ++r) v += A(r, c) * ws_.lambda[oi + r];
        ws_.lambda_next[oi + c] = v;
      }
    }
    ws_.lambda.swap(ws_.lambda_next);
  }
  return std::sqrt(squared) / std::max(1.0, std::abs(result_.cost));
}

bool IlqrSolver::stationaryEnough(double mu) {
  result_.stationarity = stationarityMeasure();
  return result_.stationarity <= p_.options.stationarity_tolerance && mu <= p_.options.converged_regularization_max;
}

const SolveResult& IlqrSolver::run() {
  [[maybe_unused]] NoMallocGuard no_malloc;
  ws_.start_time = detail::nowMs();
  ws_.deadline = Deadline::fromOptions(p_.options);
  result_.log.clear();
  result_.iterations = 0;
  result_.backward_passes = 0;
  result_.forward_passes = 0;
  result_.separable_steps = 0;
  ws_.reg.reset();
  ws_.reg_gn.reset();
  ws_.reg_gn.factor = 0.0;  // follows reg
  ws_.used_gauss_newton = false;
  ws_.convex_costs = false;
  ws_.backtracked_gauss_newton_steps = 0;
  ws_.mismatch = 1.0;

  result_.cost = rolloutNominal();
  result_.stationarity = std::numeric_limits<double>::quiet_NaN();
  record(0, 0.0, 0.0);
  if (!std::isfinite(result_.cost)) {
    result_.status = SolverStatus::kDiverged;
    result_.solve_time_ms = detail::nowMs() - ws_.start_time;
    return result_;
  }
  linearizeNominal();

  result_.status = SolverStatus::kMaxIterations;
  bool have_gains = false;
  int escapes = 0;
  bool stopped = false;  // by the deadline or a stop request: the nominal is the best iterate
  for (int iter = 1; iter <= p_.options.max_iterations; ++iter) {
    if (ws_.deadline.expired()) {
      stopped = true;
      break;
    }
    result_.iterations = iter;
    // Backward pass, raising mu until Q_uu is positive definite.
    bool ok = solveBackward();
    while (!ok && ws_.reg.mu < p_.options.regularization_max && !ws_.deadline.expired()) {
      ws_.reg.increase(p_.options);
      ok = solveBackward();
    }
    if (!ok && ws_.deadline.expired()) {
      stopped = true;
      record(iter, 0.0, 0.0);
      break;
    }
    if (!ok) {
      result_.status = SolverStatus::kLineSearchFailed;
      record(iter, 0.0, 0.0);
      break;
    }
    have_gains = true;

    // Backtracking line search on actual vs expected decrease.
    double alpha = 1.0, new_cost = kInf, expected = 0.0;
    bool accepted = false;
    for (int ls = 0; ls < p_.options.max_line_search_steps; ++ls, alpha *= 0.5) {
      if (ls > 0 && ws_.deadline.expired()) break;
      expected = -(alpha * ws_.expected_linear + alpha * alpha * ws_.expected_quadratic);
      new_cost = forwardPass(alpha);
      if (!std::isfinite(new_cost)) continue;
      // No descent predicted (already stationary): accepted when it does not rise.
      if (acceptsStep(result_.cost - new_cost, expected, p_.options)) {
        accepted = true;
        break;
      }
    }

    if (!accepted && ws_.deadline.expired()) {
      stopped = true;
      record(iter, 0.0, expected);
      break;
    }
    if (!accepted) {
      // A stationary point: the model predicts no decrease worth taking.
      const double scale = std::max(1.0, std::abs(result_.cost));
      if (-(ws_.expected_linear + ws_.expected_quadratic) < p_.options.tolerance * scale * 1e-2) {
        const Stall stall = examineStall(escapes, usedRegularization());
        // The test's backward pass replaced the gains: they belong to this
        // trajectory if it succeeded (and no step was taken).
        have_gains = stall != Stall::kEscaped && ws_.saddle_test_passed;
        if (stall == Stall::kEscaped) {
          record(iter, 0.0, 0.0);
          continue;
        }
        if (stall == Stall::kConverged || stall == Stall::kSaddle) {
          result_.status = stall == Stall::kConverged ? SolverStatus::kConverged : SolverStatus::kSaddle;
          record(iter, 0.0, 0.0);
          break;
        }
        // A model that predicts nothing only because mu is large, or a
        // gradient still too large, is no stationary point: mu keeps growing below.
      }
      record(iter, 0.0, expected);
      // A rejected step: more regularization for the model that made it.
      const bool own = ws_.used_gauss_newton && ws_.reg_gn.factor != 0.0;
      Regularization& rejected = own ? ws_.reg_gn : ws_.reg;
      rejected.increase(p_.options);
      if (rejected.exhausted(p_.options)) {
        result_.status = SolverStatus::kLineSearchFailed;
        break;
      }
      continue;
    }

    const double decrease = result_.cost - new_cost;
    const double mu_used = usedRegularization();
    // (Of the second-order model at mu = 0 only, the one the stall test uses.)
    if (mu_used == 0.0 && !ws_.used_gauss_newton)
      noteModelMismatch(decrease, expected, alpha, p_.options.tolerance * std::max(1.0, std::abs(new_cost)));
    else
      ws_.mismatch = 1.0;
    acceptCandidate(new_cost);
    record(iter, alpha, expected);
    noteStepModel(alpha);
    // After a Gauss-Newton iteration mu stays: the second-order model was
    // indefinite at this mu, and one at half of it would fail first and
    // bring mu back here (same iterate, one backward pass less).
    if (ws_.used_gauss_newton) {
      ws_.reg.factor = p_.options.regularization_factor;
      if (ws_.reg_gn.factor != 0.0) ws_.reg_gn.decrease(p_.options);
    } else {
      ws_.reg.decrease(p_.options);
    }
    linearizeNominal(!p_.linearize_in_rollouts);
    have_gains = false;
    // Converged when both the achieved decrease and the model's full-step
    // prediction fall below the tolerance: a short step alone proves nothing,
    // and neither does a full step that fell far short of a larger
    // prediction (the model was poor there; the point need not be stationary).
    const double threshold = p_.options.tolerance * std::max(1.0, std::abs(new_cost));
    const double predicted_full = -(ws_.expected_linear + ws_.expected_quadratic);
    if (decrease < threshold && predicted_full < threshold) {
      const Stall stall = examineStall(escapes, mu_used);
      if (stall == Stall::kEscaped) {
        record(iter, 0.0, 0.0);
        continue;
      }
      // The test's pass at mu = 0 succeeded (a local minimum): its gains, of
      // the exact second-order model, are those of this trajectory.
      have_gains = ws_.saddle_test_passed;
      if (stall == Stall::kConverged || stall == Stall::kSaddle) {
        result_.status = stall == Stall::kConverged ? SolverStatus::kConverged : SolverStatus::kSaddle;
        break;
      }
      // Otherwise iterate on: the cap reports a stall honestly (max_iterations).
      // Gauss-Newton steps damped by the second-order model's mu have
      // stalled short of the stopping test (mu too large, or not yet
      // stationary): from here that model runs at its own, shrinking mu.
      if (ws_.used_gauss_newton && ws_.reg_gn.factor == 0.0) {
        ws_.reg_gn.factor = 1.0;
        ws_.reg_gn.decrease(p_.options);
      }
    }
  }
  // A stall test cut short by the deadline reports it too (never converged).
  if (!stopped && result_.status == SolverStatus::kMaxIterations && ws_.deadline.expired()) stopped = true;
  if (stopped) result_.status = stoppedStatus(ws_.deadline);
  if (result_.status != SolverStatus::kConverged) result_.stationarity = stationarityMeasure();
  // Feedback gains of the returned trajectory (the last ones were computed
  // around the previous iterate). Out of time, the last pass's gains (of the
  // previous iterate, or partly of this one) stand: one more pass would overrun.
  if (stopped) {
    for (auto& K : result_.gains)
      if (!K.allFinite()) K.setZero();
  } else if (!have_gains && p_.options.final_gains) {
    // The Gauss-Newton model's schedule as the run left it (its own once
    // released, else following the second-order model's), grown on failure.
    Regularization reg = ws_.reg_gn.factor != 0.0 ? ws_.reg_gn : ws_.reg;
    bool ok = backwardPass(reg.mu, HessianModel::kGaussNewton);
    while (!ok && !reg.exhausted(p_.options)) {
      reg.increase(p_.options);
      ok = backwardPass(reg.mu, HessianModel::kGaussNewton);
    }
    // No pass succeeded: no gains rather than a half-written pass's.
    if (!ok)
      for (auto& K : result_.gains) K.setZero();
  }
  result_.solve_time_ms = detail::nowMs() - ws_.start_time;
  return result_;
}

}  // namespace pilqr
