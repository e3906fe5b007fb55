// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Online estimation of game parameters in receding horizon (LUCIDGames'
// setting, docs/inverse.md "Online"). The observed agents are modelled as
// they act in a receding-horizon loop: from each measured joint state x_s
// they follow the first steps of the game's equilibrium from x_s, so the next
// measurement is x_{s+1} ~ tau*(x_s; theta) at knot (t_{s+1} - t_s) / dt. At
// every update the estimator
//  - turns the previous state's prediction into a residual, linear in theta
//    around the estimate it was made at (the equilibrium's sensitivity,
//    EquilibriumSensitivity::jacobian);
//  - refits theta to the window of the last such residuals (damped linear
//    least squares: a Gauss-Newton step with the Jacobians kept from when
//    each state was measured, as a recursive estimator does), under a
//    Gaussian prior when one is given (OnlineEstimationPrior);
//  - solves the game from the new state at the new estimate (warm-started
//    from its last solve) and differentiates it, for the next residual.
// One equilibrium solve and one LQ solve per parameter entry per update.
#include <chrono>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "pilqr/sensitivity/game_fit.hpp"

namespace pilqr {

// Where the prior of each refit is centred: the scenario's values, or the
// estimate before the refit (the last window's estimate as the next one's prior).
enum class OnlinePriorMean { kScenario, kPrevious };

// A Gaussian prior on theta while the window fills (docs/inverse.md, "Online
// estimation"): a refit whose window holds n of its window - 1 residuals minimizes
//   1/2 |window residuals|^2 + 1/2 (1 - n / (window - 1)) noise^2 sum_j ((theta_j - mean_j) / width_j)^2,
// as the fit's FitPrior does, with the prior standing in for the residuals
// the window does not hold yet: the first refits, from a few states that the
// game explains by many values, start at the prior; a full window is the
// least squares alone, so the prior leaves no bias once the data are there.
struct OnlineEstimationPrior {
  OnlinePriorMean mean = OnlinePriorMean::kScenario;
  Vector width;  // per entry (> 0; infinity: none on it); empty: defaultPriorWidths of the scenario's values
  // > 0: the residuals' standard deviation the prior is weighed against. Not the measurements' noise alone: a
  // residual is a one-step prediction of the other agents' reaction, and from the scenario's values the first ones
  // are off by tenths of metres per entry (at 0.1 the prior holds a thousandth of the first window's information).
  double noise = 1.0;
};

OnlinePriorMean onlinePriorMeanFromName(const std::string& name);  // "scenario", "previous"; throws otherwise

struct OnlineEstimationOptions {
  std::vector<std::string> parameters;  // paths (parameter_path.hpp)
  std::vector<int> observed_agents;     // whose states the window observes (empty: every agent)
  bool positions_only = false;
  int window = 10;      // measured states kept, the newest included
  int min_window = 3;   // no estimate before this many
  // Levenberg-Marquardt damping of each refit (relative to the normal
  // matrix's diagonal): a pull towards the last estimate.
  double damping = 1e-3;
  // A refit moves no entry by more than this times its scale (ParameterSet::scales): the
  // residuals are linear in theta only near where they were made.
  double max_step = 0.5;
  // none: each refit is the window's damped least squares alone.
  std::optional<OnlineEstimationPrior> prior = OnlineEstimationPrior{};
  // Tight stops: the equilibrium is polished by Newton's method before it is differentiated.
  SolverOptions solver = fitSolverOptions();
};

class OnlineEstimator {
 public:
  // `game`: the planner's game (its horizon the plan's). Throws
  // ParameterPathError for a bad path, std::invalid_argument for bad options.
  OnlineEstimator(const Game& game, OnlineEstimationOptions options);

  // Records the joint state measured at t; with at least min_window
  // states, refits the parameters. `current`: the game the agents play (the
  // planner's, with the current estimates applied). True when the estimate changed.
  bool update(double t, const ConstVectorRef& x, const Game& current);

  const ParameterSet& parameters() const { return params_; }
  const Vector& theta() const { return theta_; }
  const Vector& priorWidth() const { return prior_width_; }  // per entry (empty without a prior)
  const OnlineEstimationOptions& options() const { return options_; }
  int windowSize() const;                              // measured states in the window
  bool refitted() const { return refitted_; }          // the last update refitted theta
  double lastRms() const { return last_rms_; }         // the window's residual rms after the last refit
  double lastTimeMs() const { return last_time_ms_; }  // the last update's time
  int failedPredictions() const { return failed_predictions_; }  // states whose game could not be solved

 private:
  struct Prediction {  // the equilibrium from one measured state
    double t = 0.0;
    Vector theta;
    std::vector<Vector> y;  // [k]: the observed entries at knot k
    std::vector<Matrix> dy;  // [k]: their derivative by theta
  };
  struct Residual {  // r(theta) = c - B theta
    Vector c;
    Matrix B;
  };
  Vector observed(const ConstVectorRef& x) const;
  void predict(double t, const ConstVectorRef& x, const Game& current);

  OnlineEstimationOptions options_;
  ParameterSet params_;
  Vector theta_, lower_;
  Vector scenario_theta_, prior_width_;  // the prior's fixed mean (kScenario) and its widths
  std::vector<int> entries_;  // observed entries of the joint state
  std::deque<Residual> window_;
  std::optional<Prediction> last_;
  std::vector<Vector> warm_;  // the last solve's controls
  int states_ = 0;
  bool refitted_ = false;
  double last_rms_ = 0.0, last_time_ms_ = 0.0;
  int failed_predictions_ = 0;
};

}  // namespace pilqr
