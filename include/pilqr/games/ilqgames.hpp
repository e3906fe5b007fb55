// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// iLQGames (Fridovich-Keil et al., ICRA 2020), the game-solver baseline: each
// iteration linearizes the dynamics, quadraticizes EACH agent's own cost J_i,
// solves the resulting LQ game for a feedback or an open-loop Nash
// equilibrium (LqGameSolver), and forward-simulates with step-size control.
// It needs no potential, so it also solves asymmetric games.
//
// Same dynamics, cost code and workspace discipline as IlqrSolver: setup()
// (the constructor) sizes every buffer, solve() does not touch the heap.
#include <optional>
#include <string_view>

#include "pilqr/geometry/coupling_culling.hpp"
#include "pilqr/lq/lq_game.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/solver/regularization.hpp"
#include "pilqr/solver/solver_types.hpp"

namespace pilqr {

enum class Equilibrium { kFeedback, kOpenLoop };
std::string_view equilibriumName(Equilibrium e);
std::optional<Equilibrium> parseEquilibrium(std::string_view name);

// Bytes of IlqGamesSolver's own workspace (its best-response iLQR aside):
// per step, every agent's derivatives of its own pairs and its costate, twice
// (nominal and trial), and the policy; the LQ game's per-agent value matrices.
double ilqGamesWorkspaceBytes(const Game& game);

class IlqGamesSolver {
 public:
  // Keeps a pointer to `game` (as IlqrSolver): it must outlive the solver.
  IlqGamesSolver(const Game& game, Equilibrium equilibrium, SolverOptions options = {});
  IlqGamesSolver(Game&&, Equilibrium, SolverOptions = {}) = delete;

  const SolveResult& solve();
  const SolveResult& solve(const std::vector<Vector>& initial_controls);
  void setInitialState(const ConstVectorRef& x0) { x0_ = x0; }
  // The absolute deadline (deadline.hpp) of the next solves, for a caller
  // that times more than the solve (the receding-horizon planner's update).
  void setDeadline(double at) { options_.deadline = at; }
  const Game& game() const { return *game_; }
  Equilibrium equilibrium() const { return equilibrium_; }
  // Each agent's J_i at the returned trajectory (SolveResult::cost is their sum).
  const std::vector<double>& agentCosts() const { return agent_costs_; }
  // Copies the iterate after every iteration into `recorder` (null: none).
  void setIterateRecorder(IterateRecorder* recorder) { recorder_ = recorder; }
  // Neighbour culling (on by default): every rollout, the nominal one and
  // each line-search candidate, keeps per agent and step only its own pairs
  // within d_prox (CouplingCuller), and evaluates and stores nothing else.
  // Far pairs are exactly zero, so the iterates are those of the unculled
  // solver (off: every own pair at every step, the reference for tests).
  void setPairCulling(bool on) { cull_pairs_ = on; }
  bool pairCulling() const { return cull_pairs_; }
  // The LQ game's block-sparse products (LqGameSolver::setExploitSparsity;
  // on by default): with far pairs culled, a player's value matrix lives on
  // its own and its neighbours' blocks. Off: dense products, the reference.
  void setLqSparsity(bool on) { lq_.setExploitSparsity(on); }
  // Pair derivatives stored for the current iterate, over agents and steps
  // (every own pair at every step when not culling).
  long storedPairs() const;

 private:
  class Costs;  // the LqGameCosts view of the per-agent derivatives, one LqStage per step
  const SolveResult& run();
  // Derivatives of every J_i along a trajectory, and each player's costate
  // (adjoint) lambda_ik; returns the stationarity residual sum_i ||grad_{u_i} J_i||^2.
  struct Linearization {
    std::vector<std::vector<Matrix>> A, B;                // [k][agent]
    std::vector<std::vector<StageDerivatives>> stage;      // [agent][k]
    std::vector<Vector> terminal_gradient;                 // [agent]
    std::vector<std::vector<Vector>> costate;              // [agent][k], k = 0..K
    std::vector<double> gradient_squared;                  // [agent] ||grad_{u_i} J_i||^2
    double residual = 0.0;                                 // their sum
  };
  void sizeLinearization(Linearization& l) const;
  // with_dynamics false: l.A and l.B are already t's (the forward pass
  // linearized as it went, where the dynamics share that work).
  void linearize(const Trajectory& t, Linearization& l, bool with_dynamics = true);
  double rollout(std::vector<Vector>& x, const std::vector<Vector>& u, std::vector<double>& costs, Linearization& l);
  // Picks the pairs of l.stage[i][k] along x (all own pairs when not culling).
  void selectPairs(const std::vector<Vector>& x, Linearization& l);
  // Each J_i over the pairs selectPairs kept, and their sum (inf if not finite).
  double agentCostsOf(const std::vector<Vector>& x, const std::vector<Vector>& u, const Linearization& l,
                      std::vector<double>& costs) const;
  double forwardPass(double alpha);
  // The first-order measure of the equilibrium conditions at a linearization
  // (SolveResult::stationarity; docs/algorithm.md, "What converged means").
  double stationarityOf(const Linearization& l, const std::vector<double>& costs, double alpha) const;
  bool solveLqGame();
  bool withinLimits(const Vector& v) const;
  void record(int iteration, double step_size);

  const Game* game_;
  Equilibrium equilibrium_;
  SolverOptions options_;
  int n_, m_, K_, N_;
  Vector x0_;
  JointDynamics dynamics_;
  bool linearize_in_rollouts_;  // dynamics_.sharesStepWork()
  std::vector<ObjectiveEvaluator> evaluators_;       // J_i
  CouplingCuller culler_;
  bool cull_pairs_ = true;
  std::vector<std::vector<int>> own_couplings_;      // [agent] couplings J_i weighs, ascending
  Linearization nominal_, trial_;
  LqGameSolver lq_;
  LqGamePolicy policy_;
  Trajectory candidate_;
  std::vector<double> agent_costs_, candidate_costs_;
  std::vector<double> control_curvature_;  // [agent] smallest eigenvalue of 2 dt R_i
  // Open loop: first-order conditions also hold at saddles, so a converged
  // iterate is checked agent by agent with a best response (second order).
  bool improveByBestResponse();
  // Open loop: the gain agent i's own second-order model at `controls` (the
  // others fixed, mu = 0: its Riccati recursion over its own controls)
  // predicts, +inf where that model is not positive definite at every step
  // (no strict local minimum of J_i there: a saddle of its own cost).
  double ownModelGain(int i, const std::vector<Vector>& controls);
  IlqrSolver best_response_;
  std::vector<Objective> agent_objectives_;
  std::vector<std::vector<bool>> only_agent_;
  Vector dx_;
  Regularization reg_;  // mu on every agent's R_i
  bool curvature_ = true;  // the current LQ game includes the dynamics curvature
  // Blocks of the dynamics curvature the LQ game has no place for.
  mutable std::vector<Matrix> discard_hux_, discard_huu_;
  double start_time_ = 0.0;
  IterateRecorder* recorder_ = nullptr;
  SolveResult result_;
};

}  // namespace pilqr
