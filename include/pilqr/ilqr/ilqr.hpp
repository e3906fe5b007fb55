// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// iLQR (Li & Todorov 2004; Tassa, Erez & Todorov 2012) on one objective over a
// game's joint trajectory. With the potential as objective this is Potential
// iLQR (Algorithm 1 of the paper).
//
// Structure used: the joint dynamics Jacobians are block diagonal (per-agent
// A_i, B_i), the stage Hessian is the constant tracking blocks plus one small
// block per active pair, R is block diagonal. Only the value Hessian V_xx is dense.
//
// Control bounds (Agent::u_min/u_max) are exact at every iterate: the
// backward pass solves a box QP over each knot's joint controls, the line
// search projects onto the box, and every control the solver sets (warm
// starts, the zero start, the saddle escape) is projected. Unbounded games
// take the unconstrained code path unchanged (docs/algorithm.md, "Control bounds").
//
// setup() (the constructor) sizes every buffer; solve() does not touch the heap.
#include <memory>

#include "pilqr/lq/lq_stage.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/geometry/agent_partitioner.hpp"
#include "pilqr/ilqr/block_diagonal_step.hpp"
#include "pilqr/kernels/block_propagation.hpp"
#include "pilqr/kernels/box_qp.hpp"
#include "pilqr/solver/deadline.hpp"
#include "pilqr/solver/iterate_recorder.hpp"
#include "pilqr/solver/regularization.hpp"
#include "pilqr/ilqr/separable_step.hpp"
#include "pilqr/kernels/small_cholesky.hpp"
#include "pilqr/solver/solver_types.hpp"

namespace pilqr {

class IlqrSolver {
 public:
  // The solver keeps a pointer to `game`: the game must outlive the solver
  // and stay unchanged while it exists (a temporary is refused at compile
  // time). Throws std::invalid_argument for options the option table refuses.
  IlqrSolver(const Game& game, Objective objective, SolverOptions options = {});
  IlqrSolver(Game&&, Objective, SolverOptions = {}) = delete;

  // Zero-control initialization (Algorithm 1), projected onto the control bounds.
  const SolveResult& solve();
  // Warm start from K joint controls, projected onto the control bounds.
  const SolveResult& solve(const std::vector<Vector>& initial_controls);
  // Both solve() overloads return the solver's own result, which the next solve
  // overwrites. These run the same solves and copy the result into `out`,
  // owned by the caller and left alone by later solves. Allocation-free once
  // `out` has held a result of this solver (equal shapes: the vector and
  // Eigen assignments reuse their storage).
  void solveInto(SolveResult& out) { out = solve(); }
  void solveInto(const std::vector<Vector>& initial_controls, SolveResult& out) { out = solve(initial_controls); }

  void setInitialState(const ConstVectorRef& x0) { p_.x0 = x0; }
  // The decrease of the objective that the second-order model at `controls`
  // (mu = 0, the controlled agents' controls only) predicts for its minimizing
  // step: with one agent controlled, its best gain to that model's accuracy
  // (what a best response's first iteration would expect). +inf where that
  // model is not positive definite (no minimum: a saddle) or the rollout not
  // finite. Leaves the result's trajectory at `controls` and runs no iteration.
  double predictedDecrease(const std::vector<Vector>& controls);
  // Restricts the optimization to some agents' controls; the others keep the
  // controls they are given (a best response). All agents are free by default.
  void setControlledAgents(const std::vector<bool>& controlled);
  // Switches to another objective over the same game (e.g. another agent's J_i).
  void setObjective(const Objective& objective) { p_.evaluator.setObjective(objective); }
  const Vector& initialState() const { return p_.x0; }
  // max_iterations may not exceed the value given at construction (the log is preallocated).
  void setOptions(const SolverOptions& options);
  const SolverOptions& options() const { return p_.options; }
  // The absolute deadline (deadline.hpp) of the next solves, for a composite
  // solve that shares its own (+inf: none but time_budget's).
  void setDeadline(double at) { p_.options.deadline = at; }
  const Game& game() const { return *p_.game; }
  const ObjectiveEvaluator& objective() const { return p_.evaluator; }
  const SolveResult& result() const { return result_; }
  // Copies the iterate after every iteration into `recorder` (null: none).
  void setIterateRecorder(IterateRecorder* recorder) { p_.recorder = recorder; }
  // The joint step of the decomposed solve (docs/scaling.md): at every
  // nominal trajectory, `partitioner` splits the agents into blocks with no
  // pair in range across them, and the backward pass works block by block
  // (block_diagonal_step.hpp). Everything else, mu and the step size
  // included, is the joint solve's: the same iterates up to rounding. Games
  // without control bounds and objectives without constraints only
  // (std::invalid_argument otherwise); null: the dense pass.
  void setAgentPartitioner(AgentPartitioner* partitioner);

 private:
  // The backward pass's Hessian model: second order (dynamics curvature and
  // exact pair Hessians); convex costs (dynamics curvature, the pair and
  // constraint terms' Gauss-Newton Hessians); or Gauss-Newton (positive semidefinite).
  enum class HessianModel { kSecondOrder, kConvexCosts, kGaussNewton };

  const SolveResult& run();
  bool backwardPass(double mu, HessianModel model);
  void freezeUncontrolled(VectorRef Qu, MatrixRef Qux, MatrixRef Quu) const;
  bool factorizeRegularized(double mu);
  // The policy at step k from the factored Q_uu + mu I: unconstrained, or the
  // box QP's when the game has control bounds. False if not finite.
  bool unconstrainedPolicy(int k, double mu);
  // unconstrainedPolicy group by group, where the rest of the horizon
  // splits the agents into groups (separable_step.hpp).
  bool separablePolicy(int k, double mu, const detail::BlockLayout& groups);
  // The groups of every step from the nominal's pairs in range (step_partition_).
  void updatePartitions();
  bool boundedPolicy(int k, double mu);
  // The joint control box of the controlled agents (frozen ones unbounded).
  void setUpBounds();
  void projectControls(std::vector<Vector>& controls) const;
  bool solveBackward();
  // After a failed second-order pass below gauss_newton_switch: advances mu's
  // schedule past the values that would fail at the same step.
  void skipHopelessRegularization();
  // What a stall (no decrease worth taking) is, by the exact model at mu = 0.
  enum class Stall { kEscaped, kConverged, kSaddle, kNotYet };
  Stall examineStall(int& escapes, double mu_used);
  // Steps off the saddle the last mu = 0 pass found; true if the cost fell
  // by more than `required`.
  bool escapeSaddle(double required);
  // At a saddle of the objective, agent by agent (the others fixed): kConverged
  // when none can gain more than the tolerance alone (an equilibrium all the
  // same), kEscaped when one did (a step taken), kSaddle otherwise. Where an
  // agent's own model is indefinite and its negative curvature leads nowhere,
  // the certificate's best response decides (unilateralBestResponse). Leaves
  // the last pass's gains, which are not the joint ones.
  Stall unilateralStall(int& escapes);
  // The controlled agent's best response from the nominal (iLQR on the objective over its
  // controls alone, the certificate's options: defaultCertificateOptions);
  // kConverged when it gains at most `required`, kEscaped when it gains more
  // and `may_step` (its controls become the nominal), kSaddle otherwise (and
  // when it stops abnormally: no evidence either way).
  Stall unilateralBestResponse(double required, bool may_step);
  // Backtracks along the last backward pass's step; true (and taken) if the
  // cost fell by more than `required`.
  bool unilateralStep(double required);
  // The scale of the convergence test's predicted decrease: min over the
  // controlled agents of max(1, |J_i|).
  double gapScale();
  // After an accepted step: counts the damped Gauss-Newton steps that needed
  // backtracking in a row (rejected iterations in between do not break the
  // run), and at options_.convex_costs_after sets convex_costs_.
  void noteStepModel(double step_size);
  // From the last accepted step's achieved and predicted decreases: the
  // factor by which the model understates what remains (ws_.mismatch).
  void noteModelMismatch(double achieved, double predicted, double step_size, double threshold);
  // Rolls out u_k + alpha k_k + K_k (x - x_k) into the candidate; returns its cost (inf if not finite).
  double forwardPass(double alpha);
  double rolloutNominal();
  // The candidate becomes the nominal, with its cost (and, linearizing in
  // rollouts, its A and B).
  void acceptCandidate(double cost);
  // with_dynamics false: A_ and B_ are already the nominal's (see candidate_A_).
  void linearizeNominal(bool with_dynamics = true);
  // The partitioner's blocks at the nominal; a change resets the workspaces' cross blocks to zero.
  void refreshBlocks();
  bool withinLimits(const Vector& v) const;
  // mu of the model the last successful backward pass used.
  double usedRegularization() const { return ws_.used_gauss_newton ? ws_.reg_gn.mu : ws_.reg.mu; }
  void record(int iteration, double step_size, double expected);
  // ||grad_u J|| / max(1, |J|) at the nominal, by the adjoint over the stored
  // derivatives; with control bounds the projected gradient u - P(u - grad_u J).
  double stationarityMeasure();
  // The stationarity and mu tests that a small cost decrease must pass to count as convergence.
  bool stationaryEnough(double mu);

  // What is solved: the game, its objective and options, the joint layout,
  // the control box and who is controlled (aligator's problem/workspace/results
  // split: this, Workspace, result_).
  struct Problem {
    Problem(const Game& game, Objective objective, const SolverOptions& options);
    const Game* game;
    ObjectiveEvaluator evaluator;
    bool own_term_hessians = false;  // evaluator.hasVaryingOwnTerms()
    SolverOptions options;
    int capacity_iterations;
    int n, m, K;
    Vector x0;
    JointDynamics dynamics;
    detail::BlockLayout layout;
    detail::PropagateValueFn propagate_value;
    // Control bounds: joint lower/upper (+-inf where none).
    bool bounded = false;
    Vector u_lower, u_upper;
    // Where the dynamics share work between a step and its Jacobians
    // (JointDynamics::sharesStepWork), the forward pass linearizes as it goes.
    bool linearize_in_rollouts = false;
    AgentPartitioner* partitioner = nullptr;
    bool separable_available = false;
    std::vector<bool> controlled, saved_controlled;
    IterateRecorder* recorder = nullptr;
  };

  // Everything an iteration writes, sized once in the constructor: solve()
  // allocates nothing.
  struct Workspace {
    explicit Workspace(int m) : box_qp(m), cholesky(m) {}
    // Per step k: nominal derivatives and the backward pass's policy.
    std::vector<std::vector<Matrix>> A, B;  // [k][agent]
    std::vector<StageDerivatives> derivatives;
    std::vector<Vector> k_ff;  // m
    Vector du_lower, du_upper, box_residual;  // the box of the step du
    BoxQp box_qp;
    // The line search's candidate trajectory, and (linearizing in rollouts)
    // its dynamics Jacobians, which become A and B when it is accepted.
    Trajectory candidate;
    std::vector<std::vector<Matrix>> candidate_A, candidate_B;
    // backward-pass scratch
    LqStage q;  // the Q-function at the current step
    Vector Vx, Vx_next, w, dx, direction;
    Vector lambda, lambda_next;  // costates of the stationarity measure
    Matrix Vxx, Vxx_next, VA, VB, Quu_reg, G;
    Matrix Gt, Kt;  // G' and K' (n x m) over one more row: detail::solveGains's workspaces
    detail::SmallCholesky cholesky;
    std::vector<int> block_of_agent;
    detail::BlockDiagonalStep block_step;
    // Group by group steps (separable_step.hpp): the distinct partitions of
    // the agents at the nominal (layout with block = the groups; at most N),
    // whether each fits the per-group kernels, and step k's partition (-1:
    // one group, the joint step); union-find scratch.
    detail::SeparableStep separable_step;
    std::vector<detail::BlockLayout> partitions;
    std::vector<char> partition_fits;
    std::vector<int> step_partition;
    std::vector<int> group_parent, group_id;
    int failed_step = -1;            // step where the last backward pass failed
    bool used_gauss_newton = false;  // the last successful backward pass used the Gauss-Newton model
    // Damped Gauss-Newton steps kept backtracking (noteStepModel): for the rest
    // of the solve the convex-costs model stands in for the second-order one.
    bool convex_costs = false;
    int backtracked_gauss_newton_steps = 0;  // in a row
    bool saddle_test_passed = false;  // the stall test's pass at mu = 0 succeeded: its gains are current
    std::vector<double> agent_costs;  // J_i at the nominal (gapScale)
    // mu of the second-order model, and the Gauss-Newton model's own: its
    // Q_uu is positive definite without regularization, so it needs mu only
    // to shorten steps the line search rejects (factor 0: it follows reg).
    Regularization reg, reg_gn;
    double expected_linear = 0.0, expected_quadratic = 0.0;
    // How far the last accepted step's model understated its decrease, as a
    // factor on the next prediction (1: it did not; see noteModelMismatch).
    double mismatch = 1.0;
    double start_time = 0.0;
    Deadline deadline;  // this solve's (deadline.hpp)
  };

  Problem p_;
  Workspace ws_;
  SolveResult result_;
  // unilateralBestResponse's solver, made at the first saddle that needs it
  // (only saddles pay for it).
  std::unique_ptr<IlqrSolver> best_response_;
};

// Potential iLQR: iLQR on the game's potential. Throws std::invalid_argument
// naming the asymmetric pair when the game is not a potential game.
class PotentialIlqr : public IlqrSolver {
 public:
  explicit PotentialIlqr(const Game& game, SolverOptions options = {});
  explicit PotentialIlqr(Game&&, SolverOptions = {}) = delete;
};

}  // namespace pilqr
