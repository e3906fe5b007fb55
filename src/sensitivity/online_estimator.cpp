// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/sensitivity/online_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pilqr/sensitivity/equilibrium_sensitivity.hpp"

namespace pilqr {

OnlinePriorMean onlinePriorMeanFromName(const std::string& name) {
  if (name == "scenario") return OnlinePriorMean::kScenario;
  if (name == "previous") return OnlinePriorMean::kPrevious;
  throw std::invalid_argument("the prior's mean is 'scenario' or 'previous', not '" + name + "'");
}

OnlineEstimator::OnlineEstimator(const Game& game, OnlineEstimationOptions options)
    : options_(std::move(options)), params_(game, options_.parameters) {
  if (params_.size() == 0) throw std::invalid_argument("online estimation needs at least one parameter");
  if (options_.window < 2) throw std::invalid_argument("the estimation window needs at least 2 states");
  if (options_.min_window < 2 || options_.min_window > options_.window)
    throw std::invalid_argument("min_window must be in 2..window");
  if (!(options_.damping >= 0.0) || !(options_.max_step > 0.0))
    throw std::invalid_argument("the estimation's damping must be >= 0 and max_step > 0");
  for (int i : options_.observed_agents)
    if (i < 0 || i >= game.agentCount()) throw std::invalid_argument("an observed agent is out of range");
  equilibriumKindOf(game);  // throws for a game the sensitivities do not cover
  theta_ = params_.values(game);
  lower_ = params_.lowerBounds();
  scenario_theta_ = theta_;
  if (const auto& prior = options_.prior) {
    if (!(prior->noise > 0.0) || !std::isfinite(prior->noise))
      throw std::invalid_argument("the estimation prior's noise must be positive");
    prior_width_ = prior->width.size() == 0 ? defaultPriorWidths(game, params_) : prior->width;
    if (prior_width_.size() != params_.size())
      throw std::invalid_argument("the estimation prior needs one width per parameter entry (" +
                                  std::to_string(params_.size()) + ")");
    for (int j = 0; j < params_.size(); ++j)
      if (!(prior_width_(j) > 0.0))
        throw std::invalid_argument("estimation prior width of " + params_.label(j) +
                                    " must be positive (infinity: no prior)");
  }
  std::vector<int> who = options_.observed_agents;
  if (who.empty())
    for (int i = 0; i < game.agentCount(); ++i) who.push_back(i);
  for (int i : who) {
    const auto& d = *game.agents[i].dynamics;
    const int count = options_.positions_only ? d.positionDim() : d.stateDim();
    for (int e = 0; e < count; ++e) entries_.push_back(game.stateOffset(i) + e);
  }
}

int OnlineEstimator::windowSize() const { return static_cast<int>(window_.size()) + (states_ > 0 ? 1 : 0); }

Vector OnlineEstimator::observed(const ConstVectorRef& x) const {
  Vector y(entries_.size());
  for (std::size_t e = 0; e < entries_.size(); ++e) y(e) = x(entries_[e]);
  return y;
}

bool OnlineEstimator::update(double t, const ConstVectorRef& x, const Game& current) {
  const auto start = std::chrono::steady_clock::now();
  refitted_ = false;
  bool changed = false;
  ++states_;
  // The previous state's prediction, at the time that has passed since.
  if (last_) {
    const double knot = (t - last_->t) / current.dt;
    const int K = static_cast<int>(last_->y.size()) - 1;
    if (knot > 0.0 && knot <= K) {
      const int k = std::min(static_cast<int>(std::floor(knot)), K - 1);
      const double w = knot - k;
      const Vector a = (1.0 - w) * last_->y[k] + w * last_->y[k + 1];
      const Matrix B = (1.0 - w) * last_->dy[k] + w * last_->dy[k + 1];
      window_.push_back({observed(x) - a + B * last_->theta, B});
    } else {
      window_.clear();  // a gap longer than the plan (or time going back): start again
    }
  }
  while (static_cast<int>(window_.size()) > options_.window - 1) window_.pop_front();

  if (!window_.empty() && windowSize() >= options_.min_window) {
    const int p = params_.size();
    Matrix A = Matrix::Zero(p, p);
    Vector b = Vector::Zero(p);
    for (const auto& r : window_) {
      A.noalias() += r.B.transpose() * r.B;
      b.noalias() += r.B.transpose() * r.c;
    }
    // Damped towards the current estimate; an entry the window does not
    // determine (a zero column) stays where it is.
    const double floor = 1e-12 * std::max(1.0, A.diagonal().maxCoeff());
    Vector D = options_.damping * A.diagonal();
    D.array() += floor;
    Matrix M = A;
    M.diagonal() += D;
    Vector rhs = b + D.cwiseProduct(theta_);
    if (options_.prior) {
      // The prior's precision noise^2 / width^2 (zero for an infinite width), for the residuals not yet in the window.
      const double missing = 1.0 - static_cast<double>(window_.size()) / (options_.window - 1);
      if (missing > 0.0) {
        const Vector& mean = options_.prior->mean == OnlinePriorMean::kScenario ? scenario_theta_ : theta_;
        const double weight = missing * options_.prior->noise * options_.prior->noise;
        const Vector precision = weight * prior_width_.array().square().inverse();
        M.diagonal() += precision;
        rhs += precision.cwiseProduct(mean);
      }
    }
    Vector next = M.ldlt().solve(rhs);
    const Vector scale = params_.scales(theta_);
    for (int j = 0; j < p; ++j) {
      const double cap = options_.max_step * scale(j);
      next(j) = std::clamp(next(j), theta_(j) - cap, theta_(j) + cap);
      // Never onto a bound: at most halfway there.
      if (std::isfinite(lower_(j)) && next(j) <= lower_(j)) next(j) = 0.5 * (theta_(j) + lower_(j));
    }
    if (next.allFinite()) {
      refitted_ = true;
      double squared = 0.0;
      int rows = 0;
      for (const auto& r : window_) {
        squared += (r.c - r.B * next).squaredNorm();
        rows += static_cast<int>(r.c.size());
      }
      last_rms_ = rows > 0 ? std::sqrt(squared / rows) : 0.0;
      changed = next != theta_;
      theta_ = next;
    }
  }

  predict(t, x, current);
  last_time_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return changed;
}

void OnlineEstimator::predict(double t, const ConstVectorRef& x, const Game& current) {
  const double shift = last_ ? (t - last_->t) / current.dt : 0.0;
  last_.reset();
  Game game;
  try {
    game = params_.applied(current, theta_);
  } catch (const std::invalid_argument&) {
    ++failed_predictions_;
    return;
  }
  for (int i = 0; i < game.agentCount(); ++i)
    game.agents[i].x0 = x.segment(game.stateOffset(i), game.agents[i].dynamics->stateDim());
  // The last solve's controls, shifted by the time that passed.
  std::vector<Vector> warm;
  if (static_cast<int>(warm_.size()) == game.horizon) {
    const int steps = std::max(0, static_cast<int>(std::lround(shift)));
    warm.resize(game.horizon);
    for (int k = 0; k < game.horizon; ++k) warm[k] = warm_[std::min(k + steps, game.horizon - 1)];
  }
  const EquilibriumSolution solution = solveEquilibrium(game, equilibriumKindOf(game), options_.solver, warm);
  const Trajectory& tau = solution.result.trajectory;
  bool finite = !tau.x.empty();
  for (const auto& xk : tau.x) finite = finite && xk.allFinite();
  if (!finite) {
    ++failed_predictions_;
    warm_.clear();
    return;
  }
  const EquilibriumSensitivity sensitivity(game, tau, {}, solution.multipliers);
  if (!sensitivity.report().usable()) {
    // No derivative at this state (a degenerate Hessian, a constraint
    // changing activity): the next measurement is not used.
    ++failed_predictions_;
    warm_ = tau.u;
    return;
  }
  const TrajectoryColumns d = sensitivity.jacobian(params_);
  const Trajectory& polished = sensitivity.trajectory();
  Prediction prediction;
  prediction.t = t;
  prediction.theta = theta_;
  for (std::size_t k = 0; k < polished.x.size(); ++k) {
    prediction.y.push_back(observed(polished.x[k]));
    Matrix dy(entries_.size(), params_.size());
    for (std::size_t e = 0; e < entries_.size(); ++e) dy.row(e) = d.x[k].row(entries_[e]);
    prediction.dy.push_back(std::move(dy));
  }
  warm_ = polished.u;
  last_ = std::move(prediction);
}

}  // namespace pilqr
