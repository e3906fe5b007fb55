// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/games/ilqgames.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "pilqr/core/no_malloc_guard.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/solver/solver_option_table.hpp"
#include "pilqr/solver/solver_common.hpp"

namespace pilqr {
namespace {


}  // namespace

std::string_view equilibriumName(Equilibrium e) {
  return e == Equilibrium::kFeedback ? "feedback" : "open_loop";
}

std::optional<Equilibrium> parseEquilibrium(std::string_view name) {
  if (name == "feedback") return Equilibrium::kFeedback;
  if (name == "open_loop") return Equilibrium::kOpenLoop;
  return std::nullopt;
}

// Player i's quadratic model (an LqStage over the joint state and its own
// controls): its own terms' blocks (tracking: 2 dt Q_i, 2 dt R_i, 2 Qf_i), its own
// weight on each of its pairs (the positive semidefinite Gauss-Newton part
// of the proximity Hessian: the exact one makes the LQ games indefinite and
// the iteration unstable far from an equilibrium), and, unless `curvature_`
// is off, the dynamics' curvature weighted by player i's own costate: its
// x-x blocks for every agent, and for its own controls the u-u and u-x
// blocks. The other agents' u-x and u-u curvature involves controls that
// player i's cost does not, so it is left out. The game's costs never mix
// agents' controls.
class IlqGamesSolver::Costs final : public LqGameCosts {
 public:
  explicit Costs(const IlqGamesSolver& s) : s_(s), l_(s.nominal_) {}

  void addStage(int i, int k, LqStage& st) const override {
    const int oi = s_.dynamics_.stateOffset(i), ni = s_.dynamics_.stateDim(i);
    const int pi = s_.dynamics_.controlOffset(i), mi = s_.dynamics_.controlDim(i);
    const StageDerivatives& d = l_.stage[i][k];
    const ObjectiveEvaluator& J = s_.evaluators_[i];
    st.Qx += d.lx;
    st.Qu += d.lu.segment(pi, mi);
    J.addConstantStageHessians(st.Qxx, st.Quu, i);
    J.addCouplingHessians(d, st.Qxx, /*gauss_newton=*/true);
    if (J.hasVaryingOwnTerms()) J.addOwnTermHessians(d, st.Qxx, st.Quu, st.Qux, /*gauss_newton=*/true, i);
    if (!s_.curvature_) return;
    const auto& x = s_.result_.trajectory.x[k];
    const auto& u = s_.result_.trajectory.u[k];
    const auto& lambda = l_.costate[i][k + 1];
    for (int j = 0; j < s_.N_; ++j) {
      const int oj = s_.dynamics_.stateOffset(j), nj = s_.dynamics_.stateDim(j);
      const int pj = s_.dynamics_.controlOffset(j), mj = s_.dynamics_.controlDim(j);
      const auto xj = x.segment(oj, nj);
      const auto uj = u.segment(pj, mj);
      const auto lj = lambda.segment(oj, nj);
      auto hxx = st.Qxx.block(oj, oj, nj, nj);
      if (j == i && kCrossCurvature)
        s_.dynamics_.agentModel(j).addCurvature(xj, uj, lj, hxx, st.Qux.middleCols(oi, ni), st.Quu);
      else if (j == i)
        s_.dynamics_.agentModel(j).addCurvature(xj, uj, lj, hxx, s_.discard_hux_[j], st.Quu);
      else
        s_.dynamics_.agentModel(j).addCurvature(xj, uj, lj, hxx, s_.discard_hux_[j], s_.discard_huu_[j]);
    }
  }
  void addTerminal(int i, MatrixRef Vxx, VectorRef Vx) const override {
    s_.evaluators_[i].addTerminalHessians(s_.result_.trajectory.x[s_.K_], Vxx, /*gauss_newton=*/true);
    Vx += l_.terminal_gradient[i];
  }

 private:
  static constexpr bool kCrossCurvature = true;
  const IlqGamesSolver& s_;
  const Linearization& l_;
};

namespace {
// The best-response check's solver runs to the certificate's tight tolerance
// (defaultCertificateOptions): stopped at the solve's own tolerance, its
// stop test (as any iLQR's) can end one step short of a gain just above
// that tolerance, which the certificate then finds (gap 2.2e-6 against 1e-6
// on a near-symmetric asymmetric game). Its gain is judged at the solve's
// tolerance, as `pilqr verify` judges the certificate's.
SolverOptions bestResponseOptions(SolverOptions options) {
  options.tolerance = std::min(options.tolerance, defaultCertificateOptions().tolerance);
  return options;
}

std::vector<int> stateDims(const Game& g) {
  std::vector<int> d;
  for (const auto& a : g.agents) d.push_back(a.dynamics->stateDim());
  return d;
}
std::vector<int> controlDims(const Game& g) {
  std::vector<int> d;
  for (const auto& a : g.agents) d.push_back(a.dynamics->controlDim());
  return d;
}
}  // namespace

double ilqGamesWorkspaceBytes(const Game& game) {
  const double N = game.agentCount(), n = game.stateDim(), m = game.controlDim();
  double own_pairs = 0.0;  // summed over agents: 2 per pair
  for (const auto& c : game.couplings) own_pairs += (c.weight_first != 0.0) + (c.weight_second != 0.0);
  const double derivatives = 8.0 * N * (n + m) + sizeof(PairDerivatives) * own_pairs;
  const double per_step = 2.0 * (derivatives + 8.0 * N * n) + 2.0 * 8.0 * m * n;
  return per_step * game.horizon + 3.0 * 8.0 * N * n * n + 8.0 * 8.0 * std::max(n, m) * std::max(n, m);
}

IlqGamesSolver::IlqGamesSolver(const Game& game, Equilibrium equilibrium, SolverOptions options)
    : game_(&game),
      equilibrium_(equilibrium),
      options_(options),
      n_(game.stateDim()),
      m_(game.controlDim()),
      K_(game.horizon),
      N_(game.agentCount()),
      x0_(game.jointInitialState()),
      dynamics_(game),
      linearize_in_rollouts_(dynamics_.sharesStepWork()),
      culler_(game),
      lq_(stateDims(game), controlDims(game), game.horizon),
      best_response_(game, Objective::agentCost(game, 0), bestResponseOptions(options)) {
  validateSolverOptions(options_);
  if (K_ <= 0) throw std::invalid_argument("horizon must be positive");
  for (int i = 0; i < N_; ++i) {
    agent_objectives_.push_back(Objective::agentCost(game, i));
    evaluators_.emplace_back(game, agent_objectives_.back());
    own_couplings_.emplace_back();
    for (std::size_t c = 0; c < game.couplings.size(); ++c)
      if (agent_objectives_.back().coupling_weight[c] != 0.0) own_couplings_.back().push_back(static_cast<int>(c));
    only_agent_.emplace_back(N_, false);
    only_agent_.back()[i] = true;
  }
  sizeLinearization(nominal_);
  sizeLinearization(trial_);
  lq_.setSeparableTail(options.separable_tail);
  policy_ = lq_.makePolicy();
  candidate_.x.assign(K_ + 1, Vector::Zero(n_));
  candidate_.u.assign(K_, Vector::Zero(m_));
  result_.trajectory = candidate_;
  result_.gains.assign(K_, Matrix::Zero(m_, n_));
  result_.log.reserve(options_.max_iterations + 1);
  agent_costs_.assign(N_, 0.0);
  candidate_costs_.assign(N_, 0.0);
  dx_.setZero(n_);
  for (int i = 0; i < N_; ++i) {
    const int ni = dynamics_.stateDim(i), mi = dynamics_.controlDim(i);
    discard_hux_.emplace_back(mi, ni);
    discard_huu_.emplace_back(mi, mi);
  }
  for (const auto& a : game.agents)
    control_curvature_.push_back(2.0 * game.dt * Eigen::SelfAdjointEigenSolver<Matrix>(a.tracking.R).eigenvalues().minCoeff());
}

const SolveResult& IlqGamesSolver::solve() {
  for (auto& u : result_.trajectory.u) u.setZero();
  return run();
}

const SolveResult& IlqGamesSolver::solve(const std::vector<Vector>& initial_controls) {
  detail::copyWarmStart(initial_controls, result_.trajectory.u);
  return run();
}

long IlqGamesSolver::storedPairs() const {
  long count = 0;
  for (const auto& agent : nominal_.stage)
    for (const auto& d : agent) count += static_cast<long>(d.coupling_index.size());
  return count;
}

bool IlqGamesSolver::withinLimits(const Vector& v) const { return detail::withinLimits(v, options_); }

// States from x0 under u, the pairs they bring within range, each agent's
// J_i, and their sum (inf if not finite).
double IlqGamesSolver::rollout(std::vector<Vector>& x, const std::vector<Vector>& u,
                               std::vector<double>& costs, Linearization& l) {
  x[0] = x0_;
  for (int k = 0; k < K_; ++k) {
    if (!withinLimits(x[k]) || !withinLimits(u[k])) return kInf;
    dynamics_.step(x[k], u[k], x[k + 1]);
  }
  if (!withinLimits(x[K_])) return kInf;
  selectPairs(x, l);
  return agentCostsOf(x, u, l, costs);
}

// Culling: each coupling's swept boxes first, then knot by knot; the kept
// couplings of each (agent, step) come out ascending, the order in which the
// unculled evaluation sums them, so every sum is bit for bit the same (the
// culled terms are exact zeros). The lists were sized for every own pair at
// setup: no allocation.
void IlqGamesSolver::selectPairs(const std::vector<Vector>& x, Linearization& l) {
  for (int i = 0; i < N_; ++i)
    for (int k = 0; k < K_; ++k) {
      auto& list = l.stage[i][k].coupling_index;
      if (cull_pairs_)
        list.clear();
      else
        list.assign(own_couplings_[i].begin(), own_couplings_[i].end());
    }
  if (cull_pairs_) {
    culler_.sweep(x, K_);
    const int C = static_cast<int>(game_->couplings.size());
    for (int c = 0; c < C; ++c) {
      const auto& p = game_->couplings[c];
      const bool first = agent_objectives_[p.first].coupling_weight[c] != 0.0;
      const bool second = agent_objectives_[p.second].coupling_weight[c] != 0.0;
      if ((!first && !second) || !culler_.boxesOverlap(c)) continue;
      for (int k = 0; k < K_; ++k) {
        if (!culler_.near(c, x[k])) continue;
        if (first) l.stage[p.first][k].coupling_index.push_back(c);
        if (second) l.stage[p.second][k].coupling_index.push_back(c);
      }
    }
  }
  for (int i = 0; i < N_; ++i)
    for (int k = 0; k < K_; ++k) l.stage[i][k].couplings.resize(l.stage[i][k].coupling_index.size());
}

double IlqGamesSolver::agentCostsOf(const std::vector<Vector>& x, const std::vector<Vector>& u,
                                    const Linearization& l, std::vector<double>& costs) const {
  double total = 0.0;
  for (int i = 0; i < N_; ++i) {
    double J = evaluators_[i].terminal(x[K_]);
    // Culled: over the kept pairs only, the same sum less exact zeros.
    if (cull_pairs_)
      for (int k = 0; k < K_; ++k) J += evaluators_[i].stage(k, x[k], u[k], l.stage[i][k].coupling_index);
    else
      for (int k = 0; k < K_; ++k) J += evaluators_[i].stage(k, x[k], u[k]);
    costs[i] = J;
    total += J;
  }
  return std::isfinite(total) ? total : kInf;
}

void IlqGamesSolver::sizeLinearization(Linearization& l) const {
  l.A.resize(K_);
  l.B.resize(K_);
  for (int k = 0; k < K_; ++k)
    for (int i = 0; i < N_; ++i) {
      l.A[k].emplace_back(dynamics_.stateDim(i), dynamics_.stateDim(i));
      l.B[k].emplace_back(dynamics_.stateDim(i), dynamics_.controlDim(i));
    }
  // Each agent keeps its own pairs only: O(N^2 K) in all, not O(N^3 K).
  // Sized for all of them (the worst case: every pair near); culling
  // shortens the lists in place.
  l.stage.resize(N_);
  for (int i = 0; i < N_; ++i) {
    l.stage[i].resize(K_);
    for (auto& d : l.stage[i]) d.resize(*game_, agent_objectives_[i]);
  }
  l.terminal_gradient.assign(N_, Vector::Zero(n_));
  l.costate.assign(N_, std::vector<Vector>(K_ + 1, Vector::Zero(n_)));
  l.gradient_squared.assign(N_, 0.0);
}

void IlqGamesSolver::linearize(const Trajectory& t, Linearization& l, bool with_dynamics) {
  for (int k = 0; k < K_; ++k) {
    if (with_dynamics) dynamics_.linearize(t.x[k], t.u[k], l.A[k], l.B[k]);
    for (int i = 0; i < N_; ++i) evaluators_[i].stageDerivatives(k, t.x[k], t.u[k], l.stage[i][k], options_.curvature_floor);
  }
  // Player i's adjoint: lambda_iK = dJ_i/dx_K, lambda_ik = l_x + A' lambda_i,k+1;
  // grad_{u_ik} J_i = l_u + B_i' lambda_i,k+1.
  l.residual = 0.0;
  for (int i = 0; i < N_; ++i) {
    l.gradient_squared[i] = 0.0;
    evaluators_[i].terminalGradient(t.x[K_], l.terminal_gradient[i]);
    l.costate[i][K_] = l.terminal_gradient[i];
    const int oi = dynamics_.stateOffset(i), ni = dynamics_.stateDim(i);
    const int pi = dynamics_.controlOffset(i), mi = dynamics_.controlDim(i);
    for (int k = K_ - 1; k >= 0; --k) {
      const Vector& next = l.costate[i][k + 1];
      auto gradient = dx_.head(mi);
      gradient = l.stage[i][k].lu.segment(pi, mi);
      gradient.noalias() += l.B[k][i].transpose() * next.segment(oi, ni);
      l.gradient_squared[i] += gradient.squaredNorm();
      Vector& lambda = l.costate[i][k];
      lambda = l.stage[i][k].lx;
      for (int j = 0; j < N_; ++j) {
        const int oj = dynamics_.stateOffset(j), nj = dynamics_.stateDim(j);
        lambda.segment(oj, nj).noalias() += l.A[k][j].transpose() * next.segment(oj, nj);
      }
    }
    l.residual += l.gradient_squared[i];
  }
}

bool IlqGamesSolver::solveLqGame() {
  const Costs costs(*this);
  ++result_.backward_passes;
  return equilibrium_ == Equilibrium::kFeedback
             ? lq_.solveFeedbackNash(nominal_.A, nominal_.B, costs, reg_.mu, policy_)
             : lq_.solveOpenLoopNash(nominal_.A, nominal_.B, costs, reg_.mu, policy_);
}

// u = u_k + alpha k_k + K_k (x - x_k); rejects non-finite rollouts and steps
// that move any state entry by more than the trust region.
double IlqGamesSolver::forwardPass(double alpha) {
  const auto& x = result_.trajectory.x;
  const auto& u = result_.trajectory.u;
  ++result_.forward_passes;
  candidate_.x[0] = x0_;
  for (int k = 0; k < K_; ++k) {
    dx_ = candidate_.x[k] - x[k];
    if (dx_.cwiseAbs().maxCoeff() > options_.trust_region) return kInf;
    candidate_.u[k] = u[k] + alpha * policy_.k[k];
    candidate_.u[k].noalias() += policy_.K[k] * dx_;
    if (!withinLimits(candidate_.u[k])) return kInf;
    // Every finite candidate is linearized next (the line search's test needs
    // its residual): where the dynamics share the work, the Jacobians come now.
    if (linearize_in_rollouts_)
      dynamics_.stepAndLinearize(candidate_.x[k], candidate_.u[k], candidate_.x[k + 1], trial_.A[k], trial_.B[k]);
    else
      dynamics_.step(candidate_.x[k], candidate_.u[k], candidate_.x[k + 1]);
    if (!withinLimits(candidate_.x[k + 1])) return kInf;
  }
  if ((candidate_.x[K_] - x[K_]).cwiseAbs().maxCoeff() > options_.trust_region) return kInf;
  // The broad phase is redone on every candidate: a step that brings a far
  // pair within d_prox is charged for it, and its linearization has it.
  selectPairs(candidate_.x, trial_);
  return agentCostsOf(candidate_.x, candidate_.u, trial_, candidate_costs_);
}

double IlqGamesSolver::stationarityOf(const Linearization& l, const std::vector<double>& costs, double alpha) const {
  // Open loop: the equilibrium's conditions are grad_{u_i} J_i = 0 for every
  // player: the largest ||grad_{u_i} J_i|| / max(1, |J_i|). Feedback: the
  // fixed point of the iteration, where the LQ game's feedforward step
  // vanishes: the largest ||alpha k_i|| / max(1, ||u_i||) of the last step.
  double largest = 0.0;
  for (int i = 0; i < N_; ++i) {
    double value = 0.0;
    if (equilibrium_ == Equilibrium::kOpenLoop) {
      value = std::sqrt(l.gradient_squared[i]) / std::max(1.0, std::abs(costs[i]));
    } else {
      const int pi = dynamics_.controlOffset(i), mi = dynamics_.controlDim(i);
      double step = 0.0, size = 0.0;
      for (int k = 0; k < K_; ++k) {
        step += policy_.k[k].segment(pi, mi).squaredNorm();
        size += result_.trajectory.u[k].segment(pi, mi).squaredNorm();
      }
      value = alpha * std::sqrt(step) / std::max(1.0, std::sqrt(size));
    }
    if (!(value <= largest)) largest = value;  // NaN propagates
  }
  return largest;
}

double IlqGamesSolver::ownModelGain(int i, const std::vector<Vector>& controls) {
  // One rollout and one backward pass of agent i's best-response iLQR (no
  // iteration): its mu = 0 pass fails at the first step whose Q_uu is not
  // positive definite.
  best_response_.setObjective(agent_objectives_[i]);
  best_response_.setControlledAgents(only_agent_[i]);
  best_response_.setInitialState(x0_);
  return best_response_.predictedDecrease(controls);
}

bool IlqGamesSolver::improveByBestResponse() {
  for (int i = 0; i < N_; ++i) {
    best_response_.setObjective(agent_objectives_[i]);
    best_response_.setControlledAgents(only_agent_[i]);
    best_response_.setInitialState(x0_);
    const SolveResult& br = best_response_.solve(result_.trajectory.u);
    if (!std::isfinite(br.cost)) continue;
    if (agent_costs_[i] - br.cost > options_.tolerance * std::max(1.0, std::abs(agent_costs_[i]))) {
      for (int k = 0; k < K_; ++k) result_.trajectory.u[k] = br.trajectory.u[k];
      result_.cost = rollout(result_.trajectory.x, result_.trajectory.u, agent_costs_, nominal_);
      linearize(result_.trajectory, nominal_);
      return true;
    }
  }
  return false;
}

void IlqGamesSolver::record(int iteration, double step_size) {
  if (options_.iteration_observer) options_.iteration_observer->onIteration(iteration, result_.cost);
  if (recorder_) recorder_->capture(result_.trajectory, detail::nowMs() - start_time_);
  if (result_.log.size() == result_.log.capacity()) return;
  result_.log.push_back({iteration, result_.cost, reg_.mu, step_size, 0.0, detail::nowMs() - start_time_});
}

const SolveResult& IlqGamesSolver::run() {
  [[maybe_unused]] NoMallocGuard no_malloc;
  start_time_ = detail::nowMs();
  Deadline deadline = Deadline::fromOptions(options_);
  // Best responses share it (their own budget, if any, ends later). setDeadline, not setOptions:
  // that validates the options, which allocates inside the solve.
  best_response_.setDeadline(deadline.at());
  result_.log.clear();
  result_.iterations = 0;
  result_.backward_passes = 0;
  result_.forward_passes = 0;
  result_.stationarity = std::numeric_limits<double>::quiet_NaN();
  reg_.reset();

  result_.cost = rollout(result_.trajectory.x, result_.trajectory.u, agent_costs_, nominal_);
  record(0, 0.0);
  if (!std::isfinite(result_.cost)) {
    result_.status = SolverStatus::kDiverged;
    result_.solve_time_ms = detail::nowMs() - start_time_;
    return result_;
  }
  linearize(result_.trajectory, nominal_);
  result_.status = SolverStatus::kMaxIterations;
  int polishes = 0;
  bool stopped = false;  // by the deadline: the current iterate is returned
  for (int iter = 1; iter <= options_.max_iterations; ++iter) {
    if (deadline.expired()) {
      stopped = true;
      break;
    }
    result_.iterations = iter;
    // With the dynamics curvature first, without it if that LQ game has no
    // (unique) solution; mu on every R_i grows while neither has.
    // (Open loop only: with it the feedback iteration, which has no merit
    // function to reject a bad step, diverges on turning vehicles.)
    const bool with_curvature = options_.dynamics_curvature && equilibrium_ == Equilibrium::kOpenLoop;
    auto solveEither = [&] {
      curvature_ = with_curvature;
      if (solveLqGame()) return true;
      curvature_ = false;
      return with_curvature && solveLqGame();
    };
    bool ok = solveEither();
    while (!ok && !reg_.exhausted(options_) && !deadline.expired()) {
      reg_.increase(options_);
      ok = solveEither();
    }
    if (!ok && deadline.expired()) {
      stopped = true;
      record(iter, 0.0);
      break;
    }
    if (!ok) {
      result_.status = SolverStatus::kLineSearchFailed;
      record(iter, 0.0);
      break;
    }

    // Step size. Open loop, a step is accepted when it lowers every agent's
    // cost or the residual sum_i ||grad_{u_i} J_i||^2 of the open-loop
    // stationarity conditions (Armijo): those conditions are the equilibrium.
    // Feedback, they are not, and no merit function is known; as in
    // iLQGames the step is a fixed damping, feedback_step (halved only when
    // a rollout leaves the trust region or diverges). A line search on the
    // open-loop tests there picks erratic step sizes that keep the iteration
    // circling the fixed point instead of settling on it.
    const bool open_loop = equilibrium_ == Equilibrium::kOpenLoop;
    double alpha = open_loop ? 1.0 : options_.feedback_step, total = kInf;
    bool accepted = false;
    for (int ls = 0; ls < options_.max_line_search_steps; ++ls, alpha *= 0.5) {
      if (ls > 0 && deadline.expired()) break;
      total = forwardPass(alpha);
      if (!std::isfinite(total)) continue;
      linearize(candidate_, trial_, !linearize_in_rollouts_);
      if (!open_loop) {
        accepted = true;
        break;
      }
      bool everyone_gains = true;
      for (int i = 0; i < N_; ++i) everyone_gains = everyone_gains && candidate_costs_[i] < agent_costs_[i];
      if (everyone_gains || trial_.residual <= (1.0 - options_.armijo * alpha) * nominal_.residual) {
        accepted = true;
        break;
      }
    }
    if (!accepted && deadline.expired()) {
      stopped = true;
      record(iter, 0.0);
      break;
    }
    if (!accepted) {
      // Open loop: where the LQ game's step no longer reduces the residual
      // (its Hessian model is not exact), a best response moves on.
      if (open_loop && polishes < options_.best_response_polishes && improveByBestResponse()) {
        ++polishes;
        record(iter, 0.0);
        continue;
      }
      record(iter, 0.0);
      reg_.increase(options_);
      if (reg_.exhausted(options_)) {
        result_.status = SolverStatus::kLineSearchFailed;
        break;
      }
      continue;
    }
    // Converged, feedback: with no regularization, the step changes no
    // agent's cost by more than alpha times the tolerance (relative), i.e.
    // the full step would change it by less than the tolerance.
    // Open loop: no agent's predicted unilateral improvement, ||g_i||^2 / (2 h_i)
    // with h_i = 2 dt lambda_min(R_i) bounding its control curvature from
    // below, exceeds the tolerance (relative): a first-order Nash certificate.
    // That bound can overstate the gain many times over (the state costs and
    // the dynamics add curvature), so an agent failing it near a stationary
    // point is asked for its own second-order model's predicted gain, which
    // is exact to second order. First-order conditions hold at saddles too,
    // so every agent's own model (the others fixed, mu = 0) must also be
    // positive definite: a strict local minimum of its own cost, i.e. a
    // strict local open-loop Nash point. A first-order point where some
    // agent's is not is a saddle of that agent's cost (from zero controls, a
    // random crossing "converged" with a gap of 0.33 there), never converged.
    // With state_change_tolerance > 0 a step that moves no state entry by
    // more than it settles instead (the original iLQGames rule), the
    // stationarity and second-order tests still applying.
    // As for every solver, the first-order measure must be within stationarity_tolerance.
    const double stationarity = stationarityOf(trial_, candidate_costs_, alpha);
    bool settled = (open_loop || reg_.mu == 0.0) && stationarity <= options_.stationarity_tolerance;
    bool saddle = false;  // open loop: settled to first order, but some agent's own model is indefinite
    if (settled && options_.state_change_tolerance > 0.0) {
      double largest = 0.0;
      for (int k = 0; k <= K_; ++k)
        largest = std::max(largest, (candidate_.x[k] - result_.trajectory.x[k]).cwiseAbs().maxCoeff());
      settled = largest <= options_.state_change_tolerance;
      for (int i = 0; i < N_ && settled && open_loop; ++i) {
        saddle = !std::isfinite(ownModelGain(i, candidate_.u));
        settled = !saddle;
      }
    } else {
      for (int i = 0; i < N_ && settled; ++i) {
        const double scale = options_.tolerance * std::max(1.0, std::abs(candidate_costs_[i]));
        if (!open_loop) {
          settled = std::abs(candidate_costs_[i] - agent_costs_[i]) < alpha * scale;
          continue;
        }
        const bool bounded_gain = trial_.gradient_squared[i] / (2.0 * control_curvature_[i]) < scale;
        const double gain = ownModelGain(i, candidate_.u);
        settled = std::isfinite(gain) && (bounded_gain || gain < scale);
        // Indefinite where the first-order bound already settles it: a saddle
        // (the iteration's step, of a positive semidefinite model, would not leave it).
        saddle = !std::isfinite(gain) && bounded_gain;
      }
    }
    std::swap(result_.trajectory.x, candidate_.x);
    std::swap(result_.trajectory.u, candidate_.u);
    std::swap(agent_costs_, candidate_costs_);
    std::swap(nominal_, trial_);
    result_.cost = total;
    record(iter, alpha);
    reg_.decrease(options_);
    result_.stationarity = stationarity;
    if (settled || saddle) {
      // A best response from the iterate (with escapes off its own saddles)
      // may still find a profitable deviation: the iteration resumes from it.
      if (open_loop && polishes < options_.best_response_polishes && improveByBestResponse()) {
        ++polishes;
        record(iter, 0.0);
        continue;
      }
      result_.status = settled ? SolverStatus::kConverged : SolverStatus::kSaddle;
      break;
    }
  }
  // The first-order measure of the returned iterate (open loop: from its
  // linearization; feedback: of the last step, NaN before any).
  if (equilibrium_ == Equilibrium::kOpenLoop) result_.stationarity = stationarityOf(nominal_, agent_costs_, 1.0);
  if (!stopped && result_.status == SolverStatus::kMaxIterations && deadline.expired()) stopped = true;
  if (stopped) result_.status = stoppedStatus(deadline);
  // Feedback gains of the returned trajectory; out of time, those of the last
  // LQ game (one more would overrun).
  curvature_ = false;
  if (stopped) {
    for (int k = 0; k < K_; ++k) {
      result_.gains[k] = policy_.K[k];
      if (!result_.gains[k].allFinite()) result_.gains[k].setZero();
    }
  } else if (solveLqGame()) {
    for (int k = 0; k < K_; ++k) result_.gains[k] = policy_.K[k];
  }
  result_.solve_time_ms = detail::nowMs() - start_time_;
  return result_;
}

}  // namespace pilqr
