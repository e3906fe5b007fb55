// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/sensitivity/game_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "pilqr/equilibria/position_guide.hpp"
#include "pilqr/sensitivity/message_number.hpp"
#include "pilqr/solver/deadline.hpp"
#include "pilqr/solver/solver_common.hpp"

namespace pilqr {
namespace {

using detail::nowMs;  // the project's one clock (solver_common.hpp)
using detail::messageNumber;

// A fit that ends this many times farther from the observations (rms) than the reconstructed trajectory is
// tried again from another start; not below kFarFloor (the observations' units: 1 mm, below any real noise, above
// the error of a solver's answer observed without noise). In the fit audit's noisy cases the ratio of a fit at the
// noise level was at most 1.65 (two agents without bounds: the reconstruction has the most freedom to follow the
// noise, 0.055 for 0.1 m), of the local minima it found 3.3 and 5.8.
constexpr double kFarFromReachable = 2.0;
constexpr double kFarFloor = 1e-3;
// The pull (per second and m^2) toward the reconstructed positions of the observed-branch start: a fifth of the
// enumeration's topology guides, which hold a side at a few knots; these hold every knot.
constexpr double kGuideWeight = 20.0;
// A refinement far from the observations that another start may follow stops after this many iterations once an
// accepted step lowers the cost by less than this fraction (audit case 33 crept from rms 0.46 to 0.30 over 30
// iterations and 600 solves before its other start reached the noise in 60).
constexpr int kEarlyLook = 8;
constexpr double kStuckDecrease = 0.01;

// One evaluated parameter vector: its game, equilibrium (polished) and residual.
struct FitPoint {
  Vector theta;
  std::unique_ptr<Game> game;  // the sensitivity points into it
  std::unique_ptr<EquilibriumSensitivity> sensitivity;
  std::vector<Vector> controls;
  TrajectoryColumns dtau;  // d tau / d theta, once computed (empty where the equilibrium has no derivative)
  Vector residual;
  double cost = kInf;
  bool ok = false;
};

// The inverse of a Gauss-Newton matrix J'J on the entries it determines.
// Two entries the observations see only in sum give J'J a null direction that
// rounding turns into a tiny eigenvalue of either sign, so a plain inverse
// would report them as exactly known, or as variance 0: an entry with weight in
// a direction of relative curvature below 1e-12 is undetermined (seen[j]
// false) and the inverse is taken on the rest of the spectrum.
Matrix inverseOnTheDeterminedEntries(const Matrix& H, std::vector<bool>& seen) {
  const int f = static_cast<int>(H.rows());
  // Unit diagonal first, so the test compares curvatures of entries in their own units.
  Vector scale(f);
  for (int a = 0; a < f; ++a) scale(a) = H(a, a) > 0.0 ? 1.0 / std::sqrt(H(a, a)) : 0.0;
  const Matrix unit = scale.asDiagonal() * H * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix> eig(unit);
  const Vector& lambda = eig.eigenvalues();
  const double floor = 1e-12 * std::max(lambda.maxCoeff(), 0.0);
  seen.assign(f, true);
  Matrix inverse = Matrix::Zero(f, f);
  for (int k = 0; k < f; ++k) {
    const Vector v = eig.eigenvectors().col(k);
    if (lambda(k) > floor) {
      inverse += v * v.transpose() / lambda(k);
      continue;
    }
    for (int a = 0; a < f; ++a)
      if (std::abs(v(a)) > 1e-6) seen[a] = false;
  }
  for (int a = 0; a < f; ++a)
    if (scale(a) == 0.0) seen[a] = false;
  return scale.asDiagonal() * inverse * scale.asDiagonal();
}

class Fitter {
 public:
  Fitter(const Game& game, const ObservationSet& obs, const ParameterSet& params, const FitOptions& options)
      : game_(game), obs_(obs), params_(params), options_(options) {
    if (params.size() == 0) throw std::invalid_argument("no parameters to fit");
    obs.check(game);
    if (obs.rows() == 0) throw std::invalid_argument("no observations");
    // A weight of one side of a pair makes the game asymmetric: fit the players' equilibrium.
    bool one_sided = false;
    for (const auto& p : params.parameters())
      one_sided = one_sided || (p.target == ParameterTarget::kCouplingWeight && p.agent >= 0);
    open_loop_ = options.open_loop_game || one_sided || !checkPotential(game).is_potential;
    kind_ = equilibriumKindOf(game, open_loop_ && !game.constrained());
    if (game.constrained() && open_loop_)
      throw std::invalid_argument("a constrained game is fitted as a potential game: fit both weights of a pair "
                                  "(couplings[e].weight), not one agent's");
    sensitivity_options_.open_loop_game = kind_ == EquilibriumKind::kOpenLoopGame;
    sensitivity_options_.condition_estimate = false;
    lower_ = params.lowerBounds();
    const Vector theta = params.values(game);
    scale_ = params.scales(theta);
    if (options.prior) setPrior(*options.prior, theta);
    if (!(options.time_budget >= 0.0) || !std::isfinite(options.time_budget))
      throw std::invalid_argument("the fit's time_budget must be a number of seconds >= 0 (0: no limit)");
  }

  // The prior's rows, appended to the observations' residual: sigma (theta_j - mean_j) / width_j for every entry
  // with a finite width (their squares' half sum is the prior's part of the objective).
  void setPrior(const FitPrior& prior, const Vector& theta) {
    const int p = params_.size();
    if (!(prior.noise > 0.0) || !std::isfinite(prior.noise))
      throw std::invalid_argument("the prior's noise must be a positive number");
    prior_mean_ = prior.mean.size() == 0 ? theta : prior.mean;
    prior_width_ = prior.width.size() == 0 ? defaultPriorWidths(game_, params_) : prior.width;
    if (prior_mean_.size() != p || prior_width_.size() != p)
      throw std::invalid_argument("the prior needs one mean and one width per parameter entry (" + std::to_string(p) +
                                  ")");
    for (int j = 0; j < p; ++j) {
      if (!std::isfinite(prior_mean_(j)))
        throw std::invalid_argument("prior mean of " + params_.label(j) + " is not finite");
      if (!(prior_width_(j) > 0.0))
        throw std::invalid_argument("prior width of " + params_.label(j) + " must be positive (infinity: no prior)");
      if (std::isfinite(prior_width_(j))) prior_entries_.push_back(j);
    }
    prior_noise_ = prior.noise;
    has_prior_ = true;
  }

  int priorRows() const { return static_cast<int>(prior_entries_.size()); }

  Vector priorResidual(const Vector& theta) const {
    Vector r(priorRows());
    for (int i = 0; i < priorRows(); ++i) {
      const int j = prior_entries_[i];
      r(i) = prior_noise_ * (theta(j) - prior_mean_(j)) / prior_width_(j);
    }
    return r;
  }

  // The game with theta applied; null where theta is outside what the scenario accepts.
  std::unique_ptr<Game> appliedGame(const Vector& theta) const {
    try {
      return std::make_unique<Game>(params_.applied(game_, theta));
    } catch (const std::invalid_argument&) {
      return nullptr;
    }
  }
  static FitPoint outOfRange(const Vector& theta) {
    FitPoint out;
    out.theta = theta;
    return out;
  }

  // The equilibrium at theta: from `warm` controls by Newton's method on the
  // first-order conditions alone when `continuation` (the branch of the
  // equilibrium the fit follows: `warm` is then the first-order prediction),
  // else (or where that does not reach an equilibrium) by the solver.
  FitPoint evaluate(const Vector& theta, const std::vector<Vector>& warm, bool continuation = false) {
    std::unique_ptr<Game> game = appliedGame(theta);
    if (!game) return outOfRange(theta);
    FitPoint followed;
    if (continuation && kind_ != EquilibriumKind::kConstrainedPotential) {
      followed = continued(theta, std::make_unique<Game>(*game), warm);
      if (!options_.branch_search) return followed.ok ? std::move(followed) : solved(theta, std::move(game), warm);
    } else if (!warm.empty()) {
      followed = solved(theta, std::make_unique<Game>(*game), warm);
      if (!options_.branch_search) return followed;
    }
    // The equilibrium the solver finds from its own start (zero controls)
    // may be another branch (another passing order): keep whichever is
    // nearer to the observations. None is nearer than one that meets them to rounding.
    if (followed.ok && metToRounding(followed.cost)) return followed;
    FitPoint own = solved(theta, std::move(game), {}, followed.ok ? followed.cost : kInf);
    if (followed.ok && (!own.ok || followed.cost <= own.cost)) return followed;
    return own;
  }

  // The equilibrium at theta by the solver from `warm` alone (the branch `warm` is on).
  FitPoint followed(const Vector& theta, const std::vector<Vector>& warm) {
    std::unique_ptr<Game> game = appliedGame(theta);
    if (!game) return outOfRange(theta);
    return solved(theta, std::move(game), warm);
  }

  // Newton's method on the first-order conditions from the predicted controls.
  FitPoint continued(const Vector& theta, std::unique_ptr<Game> game, const std::vector<Vector>& predicted_controls) {
    FitPoint point;
    point.theta = theta;
    point.game = std::move(game);
    Trajectory predicted;
    predicted.u = predicted_controls;
    predicted.x = rollout(*point.game, predicted_controls);
    point.sensitivity = std::make_unique<EquilibriumSensitivity>(*point.game, predicted, sensitivity_options_);
    ++result_.continuations;
    tell(&FitProgress::continuations, result_.continuations);
    if (!point.sensitivity->report().usable()) return point;
    return finishPoint(std::move(point), point.sensitivity->trajectory());
  }

  // The solver's equilibrium, polished; not polished (and not ok) unless
  // its observation error is clearly below `polish_below` (another
  // equilibrium's, which it is to replace).
  FitPoint solved(const Vector& theta, std::unique_ptr<Game> game, const std::vector<Vector>& warm,
                  double polish_below = kInf) {
    FitPoint point;
    point.theta = theta;
    point.game = std::move(game);
    const EquilibriumSolution s = solveEquilibrium(*point.game, kind_, options_.solver, warm);
    countSolve();
    // Stopped by the fit's deadline: its best iterate, not an equilibrium, so no point of the fit.
    if (stoppedByDeadline(s.result.status) || !allFinite(s.result.trajectory)) return point;
    if (std::isfinite(polish_below)) {
      const double raw = 0.5 * observationResidual(*point.game, obs_, s.result.trajectory).squaredNorm() +
                         0.5 * priorResidual(theta).squaredNorm();
      // The same equilibrium as the one it is compared with (up to the
      // solver's error) is not worth its polish: only a clearly lower error.
      if (!(raw < polish_below * (1.0 - 1e-3))) return point;
    }
    point.sensitivity = std::make_unique<EquilibriumSensitivity>(*point.game, s.result.trajectory,
                                                                 sensitivity_options_, s.multipliers);
    const Trajectory t = point.sensitivity->report().status == SensitivityStatus::kNotStationary
                             ? s.result.trajectory
                             : point.sensitivity->trajectory();
    return finishPoint(std::move(point), t);
  }

  FitPoint finishPoint(FitPoint point, const Trajectory& t) {
    point.controls = t.u;
    const Vector observed = observationResidual(*point.game, obs_, t);
    point.residual.resize(observed.size() + priorRows());
    point.residual << observed, priorResidual(point.theta);
    point.cost = 0.5 * point.residual.squaredNorm();
    point.ok = std::isfinite(point.cost);
    return point;
  }

  // d residual / d theta at the point: the sensitivity's, or forward
  // differences of re-solves where the equilibrium has no derivative.
  Matrix jacobian(FitPoint& point) {
    point.dtau = TrajectoryColumns{};
    if (point.sensitivity && point.sensitivity->report().usable()) {
      result_.sensitivity_solves += params_.size();
      point.dtau = point.sensitivity->jacobian(params_);
      Matrix J = Matrix::Zero(obs_.rows() + priorRows(), params_.size());
      J.topRows(obs_.rows()) = observationJacobian(*point.game, obs_, point.dtau);
      for (int i = 0; i < priorRows(); ++i)
        J(obs_.rows() + i, prior_entries_[i]) = prior_noise_ / prior_width_(prior_entries_[i]);
      return J;
    }
    // Columns left when the time budget runs out stay zero: reported as not determined.
    Matrix J = Matrix::Zero(obs_.rows() + priorRows(), params_.size());
    for (int j = 0; j < params_.size() && !expired(); ++j) {
      const double h = 1e-6 * scale_(j);
      Vector theta = point.theta;
      theta(j) += h;
      // The same branch from its controls, no search for another: a difference across branches is no derivative
      // (and the search's second solve doubled every column's cost).
      const FitPoint moved = followed(theta, point.controls);
      ++result_.differenced_per_entry[j];
      tell(&FitProgress::differenced, ++result_.differenced_columns);
      if (moved.ok) J.col(j) = (moved.residual - point.residual) / h;
    }
    return J;
  }

  FitResult run(const Vector* theta_given, const std::vector<Vector>& warm) {
    const double start_time = nowMs();
    if (options_.time_budget > 0.0) {
      // One deadline for the fit and every solve in it: a solve in flight stops at it too.
      deadline_at_ = monotonicSeconds() + options_.time_budget;
      options_.solver.deadline = std::min(options_.solver.deadline, deadline_at_);
    }
    result_.theta_initial = params_.values(game_);
    for (int j = 0; j < params_.size(); ++j) result_.labels.push_back(params_.label(j));
    result_.differenced_per_entry.assign(params_.size(), 0);
    result_.observations = obs_.rows();
    FitPoint current, other;  // the start, and the other candidate (the scenario's values or the inverse-KKT one)
    std::string other_name;
    if (theta_given) {
      result_.start = "given";
      current = evaluate(*theta_given, warm);
      result_.rms_initial = NAN;
    } else {
      current = evaluate(result_.theta_initial, warm);
      result_.start = "scenario";
      result_.rms_initial = rms(current);
      if (options_.inverse_kkt_start) {
        result_.inverse_kkt = inverseKktStart(game_, obs_, params_, open_loop_, current.ok ? current.controls : warm);
        if (result_.inverse_kkt.applicable) {
          // From the observed (or reconstructed) trajectory's own controls:
          // the equilibrium near the observations; and from the solver's start.
          FitPoint kkt = evaluate(result_.inverse_kkt.theta, result_.inverse_kkt.trajectory.u);
          const std::string kkt_name = result_.inverse_kkt.reconstructed ? "inverse_kkt_reconstructed" : "inverse_kkt";
          if (kkt.ok && (!current.ok || kkt.cost <= current.cost)) {
            other = std::move(current);
            other_name = result_.start;
            current = std::move(kkt);
            result_.start = kkt_name;
          } else {
            other = std::move(kkt);
            other_name = kkt_name;
          }
        }
      }
    }
    if (!current.ok && expired()) return outOfTimeAtTheStart(current.theta, start_time);
    if (!current.ok) {
      result_.status = FitStatus::kFailed;
      result_.message = "the game could not be solved at the start";
      result_.theta = result_.theta_start = current.theta;
      result_.time_ms = nowMs() - start_time;
      return std::move(result_);
    }
    // Starts after the first, where it ends far from the observations:
    // farther than the trajectory the inverse-KKT start reconstructed through
    // them (which obeys the dynamics, so an equilibrium can come about as
    // near) twice over. Such an end is a local minimum (another passing order,
    // a weight that collapsed), whose covariance would report a confident
    // wrong answer. Second, the other of the scenario's and the inverse-KKT values;
    // third, the scenario's values on the observed branch.
    // (Partial observations only: complete ones are their own trajectory, at rms 0 for any noise.)
    reachable_ = result_.inverse_kkt.applicable && result_.inverse_kkt.reconstructed
                     ? result_.inverse_kkt.reconstruction_rms
                     : NAN;
    // A refinement that another start may follow gives up early where it
    // creeps along far from the observations; it is resumed if it stays the best.
    const bool more_starts = std::isfinite(reachable_);
    Refinement best = refine(std::move(current), result_.start, more_starts);
    int iterations = best.iterations;
    const auto another = [&](FitPoint start, const std::string& name, bool may_stop_early) {
      ++result_.starts;
      Refinement next = refine(std::move(start), name, may_stop_early);
      iterations += next.iterations;
      if (next.point.cost < best.point.cost) best = std::move(next);
    };
    if (other.ok && far(best.point) && !expired()) another(std::move(other), other_name, true);
    if (far(best.point) && !expired()) {
      FitPoint branch = observedBranch(result_.inverse_kkt.trajectory);
      if (branch.ok) another(std::move(branch), "observed_branch", false);
    }
    if (best.stopped_early && !expired()) {
      Refinement resumed = refine(std::move(best.point), best.start, false, options_.max_iterations - best.iterations);
      iterations += resumed.iterations;
      resumed.theta_start = best.theta_start;
      resumed.rms_start = best.rms_start;
      best = std::move(resumed);
    }
    result_.start = best.start;
    result_.theta_start = best.theta_start;
    result_.rms_start = best.rms_start;
    result_.status = best.status;
    result_.message = best.message;
    if (out_of_time_) {
      // Work was cut (a solve stopped, a step or a start not tried): the best point so far, whatever the refinement
      // it came from said.
      result_.status = FitStatus::kTimeBudget;
      result_.message = "the time budget (" + messageNumber(options_.time_budget) +
                        " s) ran out: the lowest objective evaluated by then";
    }
    if (far(best.point)) {
      result_.far_from_observations = true;
      const std::string why = "the fitted equilibrium passes " + messageNumber(rms(best.point) / reachable_) +
                              " times farther from the observations (rms " + messageNumber(rms(best.point)) +
                              ") than the trajectory reconstructed through them: a local minimum, or a model that "
                              "cannot follow them";
      result_.message = result_.message.empty() ? why : result_.message + "; " + why;
    }
    result_.iterations = iterations;
    finish(best.point, best.J, best.identifiable);
    result_.time_ms = nowMs() - start_time;
    return std::move(result_);
  }

  // Where Levenberg-Marquardt ends from one start.
  struct Refinement {
    std::string start;  // its name
    Vector theta_start;
    double rms_start = NAN;
    FitPoint point;
    Matrix J;
    std::vector<bool> identifiable;
    FitStatus status = FitStatus::kMaxIterations;
    std::string message;
    int iterations = 0;
    bool stopped_early = false;  // crept along far from the observations while another start remained
  };

  // The scenario's values on the branch of the equilibrium the observations
  // show: a short solve of the game with every agent pulled toward its
  // positions along `observed` (the reconstruction: the observed passing
  // order), then the game itself from there.
  FitPoint observedBranch(const Trajectory& observed) {
    if (observed.x.size() != static_cast<std::size_t>(game_.horizon + 1)) return {};
    Game guided = game_;
    for (int i = 0; i < guided.agentCount(); ++i) {
      const int dim = guided.agents[i].dynamics->positionDim(), offset = guided.stateOffset(i);
      std::vector<Vector> targets;
      for (const Vector& x : observed.x) targets.push_back(x.segment(offset, dim));
      guided.agents[i].costs.push_back(
          std::make_shared<PositionGuide>(std::vector<double>(guided.horizon + 1, kGuideWeight), targets));
    }
    const EquilibriumSolution pulled = solveEquilibrium(guided, kind_, options_.solver, observed.u);
    countSolve();
    if (stoppedByDeadline(pulled.result.status) || !allFinite(pulled.result.trajectory)) return {};
    return evaluate(result_.theta_initial, pulled.result.trajectory.u);
  }

  // Far from the observations: more than kFarFromReachable times the reconstruction's rms.
  bool far(const FitPoint& p) const {
    return std::isfinite(reachable_) && rms(p) > kFarFromReachable * reachable_ + kFarFloor;
  }

  // Levenberg-Marquardt from `current`, at most max_iterations (< 0: the
  // options'); `may_stop_early`: stop (stopped_early) after kEarlyLook
  // iterations once an accepted step lowers the cost by less than
  // kStuckDecrease while the point is far from the observations.
  Refinement refine(FitPoint current, const std::string& start, bool may_stop_early = false,
                    int max_iterations = -1) {
    if (max_iterations < 0) max_iterations = options_.max_iterations;
    double damping = options_.initial_damping;
    Refinement out;
    out.start = start;
    out.theta_start = current.theta;
    out.rms_start = rms(current);
    FitStatus status = FitStatus::kMaxIterations;
    Matrix J;
    std::vector<bool> identifiable;
    tell(&FitProgress::start, result_.starts);
    for (int iteration = 0;; ++iteration) {
      tell(&FitProgress::iteration, iteration + 1);
      J = jacobian(current);
      identifiable = identifiableColumns(J);
      if (metToRounding(current.cost)) {
        status = FitStatus::kConverged;  // the observations are met to rounding
        break;
      }
      if (expired()) {
        status = FitStatus::kTimeBudget;
        break;
      }
      if (iteration >= max_iterations) break;
      const Vector g = J.transpose() * current.residual;
      const Matrix H = J.transpose() * J;
      bool accepted = false, converged = false;
      for (int attempt = 0; attempt < 16 && !accepted && !expired(); ++attempt) {
        // Entries the step would take past their bound while they are
        // already near it are held where they are (the step of the others
        // computed without them); the rest of the step is shortened to go at
        // most 90 % of the way to a bound (clipping entries instead would
        // keep the same point however far the damping grows).
        std::vector<bool> moving = movable(identifiable);
        Vector step = dampedStep(H, g, moving, damping);
        for (bool again = true; again;) {
          again = false;
          for (int j = 0; j < step.size(); ++j)
            if (moving[j] && step(j) < 0.0 && std::isfinite(lower_(j)) &&
                current.theta(j) - lower_(j) < 0.5 * -step(j) &&
                current.theta(j) - lower_(j) <= 1e-3 * scale_(j)) {
              moving[j] = false;
              again = true;
            }
          if (again) step = dampedStep(H, g, moving, damping);
        }
        double fraction = 1.0;
        for (int j = 0; j < step.size(); ++j)
          if (step(j) < 0.0 && std::isfinite(lower_(j)))
            fraction = std::min(fraction, 0.9 * (current.theta(j) - lower_(j)) / -step(j));
        step *= std::max(fraction, 0.0);
        const Vector theta = current.theta + step;
        const double moved = (theta - current.theta).cwiseQuotient(scale_).cwiseAbs().maxCoeff();
        if (moved < options_.step_tolerance) {
          converged = true;
          break;
        }
        FitPoint candidate = current.dtau.u.empty() ? evaluate(theta, current.controls)
                                                    : evaluate(theta, predictedControls(current, theta), true);
        if (candidate.ok && candidate.cost < current.cost) {
          const double decrease = (current.cost - candidate.cost) / std::max(current.cost, 1e-300);
          current = std::move(candidate);
          damping = std::max(damping / 3.0, 1e-12);
          accepted = true;
          converged = decrease < options_.cost_tolerance || moved < options_.step_tolerance;
          out.stopped_early = !converged && may_stop_early && iteration + 1 >= kEarlyLook &&
                              decrease < kStuckDecrease && far(current);
        } else {
          damping *= 5.0;
        }
      }
      out.iterations = iteration + 1;
      if (out.stopped_early) break;  // status kMaxIterations: resumed if it is kept
      if (!accepted && !converged && expired()) {
        status = FitStatus::kTimeBudget;  // `current` (and J) as the iteration began: the best of this refinement
        break;
      }
      if (!accepted && !converged) {
        status = FitStatus::kStalled;
        out.message = "no step lowered the observation error (damping " + std::to_string(damping) + ")";
        J = jacobian(current);
        identifiable = identifiableColumns(J);
        break;
      }
      if (converged) {
        status = FitStatus::kConverged;
        if (accepted) {
          J = jacobian(current);
          identifiable = identifiableColumns(J);
        }
        break;
      }
    }
    out.status = status;
    out.point = std::move(current);
    out.J = std::move(J);
    out.identifiable = std::move(identifiable);
    return out;
  }

 private:
  // The fit's deadline has passed (FitOptions::time_budget); once true, stays true (out_of_time_: work was cut).
  bool expired() {
    if (!out_of_time_ && monotonicSeconds() >= deadline_at_) out_of_time_ = true;
    return out_of_time_;
  }

  bool stoppedByDeadline(SolverStatus status) { return status == SolverStatus::kTimeBudget && expired(); }

  void tell(std::atomic<int> FitProgress::*counter, int value) const {
    if (options_.progress) (options_.progress->*counter).store(value, std::memory_order_relaxed);
  }

  void countSolve() { tell(&FitProgress::solves, ++result_.solves); }

  // The result when the budget ran out before the start's equilibrium was solved: the start's values, unsolved.
  FitResult outOfTimeAtTheStart(const Vector& theta, double start_time) {
    const int p = params_.size();
    result_.status = FitStatus::kTimeBudget;
    result_.message = "the time budget (" + messageNumber(options_.time_budget) +
                      " s) ran out before the start's equilibrium was solved: the start's values, unfitted";
    result_.theta = result_.theta_start = theta;
    try {
      result_.game = params_.applied(game_, theta);
    } catch (const std::invalid_argument&) {
      result_.game = game_;
      result_.theta = result_.theta_start = result_.theta_initial;
    }
    result_.rms = result_.rms_start = NAN;
    result_.sigma = NAN;
    result_.identifiable.assign(p, false);
    result_.standard_deviation = Vector::Constant(p, kInf);
    result_.covariance = Matrix::Constant(p, p, kInf);
    result_.has_prior = has_prior_;
    if (has_prior_) {
      result_.prior_mean = prior_mean_;
      result_.prior_width = prior_width_;
      result_.prior_noise = prior_noise_;
    }
    result_.time_ms = nowMs() - start_time;
    return std::move(result_);
  }

  // u + du/dtheta (theta' - theta): the first-order prediction of the equilibrium's controls.
  static std::vector<Vector> predictedControls(const FitPoint& point, const Vector& theta) {
    const Vector delta = theta - point.theta;
    std::vector<Vector> u = point.controls;
    for (std::size_t k = 0; k < u.size(); ++k) u[k] += point.dtau.u[k] * delta;
    return u;
  }

  static bool allFinite(const Trajectory& t) {
    for (const auto& x : t.x)
      if (!x.allFinite()) return false;
    for (const auto& u : t.u)
      if (!u.allFinite()) return false;
    return !t.x.empty();
  }

  // An objective at the rounding level of the observations: nothing can meet them better.
  bool metToRounding(double cost) const { return cost <= 1e-28 * std::max(1, obs_.rows()); }

  double rms(const FitPoint& p) const {
    return p.ok ? std::sqrt(p.residual.head(obs_.rows()).squaredNorm() / std::max(1, obs_.rows())) : NAN;
  }

  // Columns the observations see (the prior's rows aside): scaled norm above 1e-8 of the largest.
  std::vector<bool> identifiableColumns(const Matrix& J) const {
    std::vector<bool> out(J.cols(), false);
    double top = 0.0;
    Vector norm(J.cols());
    for (int j = 0; j < J.cols(); ++j) {
      norm(j) = J.col(j).head(obs_.rows()).norm() * scale_(j);
      top = std::max(top, norm(j));
    }
    for (int j = 0; j < J.cols(); ++j) out[j] = top > 0.0 && norm(j) > 1e-8 * top;
    return out;
  }

  // The entries a step may move: those the observations see, and those a prior determines.
  std::vector<bool> movable(std::vector<bool> identifiable) const {
    for (int j : prior_entries_) identifiable[j] = true;
    return identifiable;
  }

  Vector dampedStep(const Matrix& H, const Vector& g, const std::vector<bool>& identifiable, double damping) const {
    std::vector<int> free;
    for (int j = 0; j < H.rows(); ++j)
      if (identifiable[j]) free.push_back(j);
    const int f = static_cast<int>(free.size());
    Matrix A(f, f);
    Vector b(f);
    for (int a = 0; a < f; ++a) {
      b(a) = -g(free[a]);
      for (int c = 0; c < f; ++c) A(a, c) = H(free[a], free[c]);
      A(a, a) += damping * std::max(H(free[a], free[a]), 1e-12);
    }
    const Vector s = A.ldlt().solve(b);
    Vector step = Vector::Zero(H.rows());
    for (int a = 0; a < f; ++a) step(free[a]) = s(a);
    return step;
  }

  void finish(FitPoint& current, const Matrix& J, const std::vector<bool>& identifiable) {
    const int p = params_.size();
    result_.theta = current.theta;
    result_.identifiable = identifiable;
    result_.rms = rms(current);
    result_.trajectory = current.sensitivity ? current.sensitivity->trajectory() : Trajectory{};
    if (current.sensitivity) result_.sensitivity = current.sensitivity->report();
    result_.game = *current.game;
    result_.has_prior = has_prior_;
    result_.observation_cost = 0.5 * current.residual.head(obs_.rows()).squaredNorm();
    result_.prior_cost = current.cost - result_.observation_cost;
    if (has_prior_) {
      result_.prior_mean = prior_mean_;
      result_.prior_width = prior_width_;
      result_.prior_noise = prior_noise_;
    }
    std::vector<int> free;
    const std::vector<bool> determined = movable(identifiable);
    for (int j = 0; j < p; ++j)
      if (determined[j]) free.push_back(j);
    const int f = static_cast<int>(free.size());
    const int dof = obs_.rows() - f;
    // With a prior the covariance is the posterior's, for the noise the prior is weighed against.
    result_.sigma = has_prior_            ? prior_noise_
                    : options_.noise > 0.0 ? options_.noise
                    : dof > 0              ? std::sqrt(2.0 * result_.observation_cost / dof)
                                           : NAN;
    result_.covariance = Matrix::Constant(p, p, kInf);
    result_.standard_deviation = Vector::Constant(p, kInf);
    if (f == 0) return;
    Matrix H(f, f);
    for (int a = 0; a < f; ++a)
      for (int c = 0; c < f; ++c) H(a, c) = J.col(free[a]).dot(J.col(free[c]));
    std::vector<bool> seen;
    const Matrix inverse = inverseOnTheDeterminedEntries(H, seen);
    const double s2 = result_.sigma * result_.sigma;
    for (int a = 0; a < f; ++a) {
      if (!seen[a]) continue;
      for (int c = 0; c < f; ++c)
        if (seen[c]) result_.covariance(free[a], free[c]) = s2 * inverse(a, c);
      result_.standard_deviation(free[a]) = std::sqrt(s2 * inverse(a, a));
    }
  }

  const Game& game_;
  const ObservationSet& obs_;
  const ParameterSet& params_;
  FitOptions options_;
  SensitivityOptions sensitivity_options_;
  bool open_loop_ = false;
  EquilibriumKind kind_ = EquilibriumKind::kPotential;
  Vector lower_, scale_;
  bool has_prior_ = false;
  Vector prior_mean_, prior_width_;
  std::vector<int> prior_entries_;  // entries with a finite prior width
  double prior_noise_ = 0.0;
  double reachable_ = NAN;  // the reconstruction's rms (partial observations), which a fit should come near
  double deadline_at_ = kInf;  // on monotonicSeconds()'s clock: FitOptions::time_budget from the start of run()
  bool out_of_time_ = false;
  FitResult result_;
};

}  // namespace

Vector defaultPriorWidths(const Game& game, const ParameterSet& params) {
  const Vector theta = params.values(game), lower = params.lowerBounds();
  Vector width = 0.5 * params.scales(theta);
  for (int j = 0; j < params.size(); ++j) {
    if (std::isfinite(lower(j)) && theta(j) > lower(j)) width(j) = std::min(width(j), theta(j) - lower(j));
  }
  return width;
}

std::string_view fitStatusName(FitStatus status) {
  switch (status) {
    case FitStatus::kConverged: return "converged";
    case FitStatus::kMaxIterations: return "max_iterations";
    case FitStatus::kStalled: return "stalled";
    case FitStatus::kFailed: return "failed";
    case FitStatus::kTimeBudget: return "time_budget";
  }
  return "?";
}

FitResult fitGame(const Game& game, const ObservationSet& observations, const ParameterSet& params,
                  const FitOptions& options) {
  return Fitter(game, observations, params, options).run(nullptr, {});
}

FitResult refitGame(const Game& game, const ObservationSet& observations, const ParameterSet& params,
                    const Vector& theta, const std::vector<Vector>& warm, const FitOptions& options) {
  return Fitter(game, observations, params, options).run(&theta, warm);
}

}  // namespace pilqr
