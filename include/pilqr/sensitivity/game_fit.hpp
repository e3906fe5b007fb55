// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Fitting game parameters to observed trajectories (the inverse game,
// docs/inverse.md): the parameters theta whose equilibrium tau*(theta) is
// closest to the observations,
//   min_theta 1/2 || S tau*(theta) - y ||^2,
// by bilevel Levenberg-Marquardt: each iteration solves the game at theta
// (warm-started from the last equilibrium), differentiates its equilibrium
// (EquilibriumSensitivity, one LQ solve per parameter entry) and takes a
// damped Gauss-Newton step, kept within the parameters' ranges. The start is
// the inverse-KKT solution (inverse_kkt.hpp: from the observed trajectory, or
// one reconstructed through partial observations), or the game's own values
// where they are nearer. Where the refinement ends more than twice as far
// from partial observations (rms, and more than 1 mm) as the trajectory the
// inverse-KKT start reconstructed through them (a local minimum), it is run again from
// the other of the two starts, then from the scenario's values on the
// observed branch (a short solve pulled toward the reconstruction first),
// and the lowest objective kept. The uncertainty is the Gauss-Newton covariance
// sigma^2 (J'J)^-1, sigma^2 from the residual (or the noise given).
//
// With a prior (FitPrior: a Gaussian on each entry of theta), the fit is the
// maximum a posteriori estimate instead,
//   min_theta 1/2 || S tau*(theta) - y ||^2 + 1/2 sigma^2 sum_j ((theta_j - mean_j) / width_j)^2,
// sigma the observation noise the prior is weighed against: observations too
// short to determine an entry leave it near its prior instead of letting it
// absorb the model's error, and the covariance is the posterior's.
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "pilqr/sensitivity/equilibrium_sensitivity.hpp"
#include "pilqr/sensitivity/inverse_kkt.hpp"
#include "pilqr/sensitivity/observations.hpp"

namespace pilqr {

// The solver's defaults but for tighter stopping tests: the fit polishes
// every equilibrium by Newton's method, which takes fewer steps from nearer.
inline SolverOptions fitSolverOptions() {
  SolverOptions o;
  o.tolerance = 1e-9;
  o.stationarity_tolerance = 1e-6;
  return o;
}

// A Gaussian prior on the fitted entries (docs/inverse.md, "A prior").
struct FitPrior {
  Vector mean;   // per entry of theta; empty: the game's own values
  Vector width;  // per entry: the standard deviation (> 0; infinity: no prior on it); empty: defaultPriorWidths
  double noise = 0.1;  // > 0: the observations' standard deviation (their units: m for positions)
};

// The default width of each entry: half its scale, ParameterSet::scales (max(1, |theta_j|) for most: 10 m/s ->
// 5 m/s, an offset of 0 -> 0.5 m; a lane term's speed_trend of 0 -> 3 m/s^2), and for an entry with a lower bound
// above it no more than its distance to the bound (a weight of 1 -> 0.5).
Vector defaultPriorWidths(const Game& game, const ParameterSet& params);

// How far a running fit is, for a display on another thread (pilqr fit's progress line): the fit updates
// these as it goes; any thread may read them.
struct FitProgress {
  std::atomic<int> start{0};           // the refinement running: 1 from the first start, 2 from the next, ...
  std::atomic<int> iteration{0};       // its Levenberg-Marquardt iteration
  std::atomic<int> solves{0};          // FitResult's counters so far
  std::atomic<int> continuations{0};
  std::atomic<int> differenced{0};     // Jacobian columns taken by differences of re-solves (no derivative there)
};

struct FitOptions {
  SolverOptions solver = fitSolverOptions();
  // Fit an open-loop game's equilibrium (iLQGames) even for a potential game.
  bool open_loop_game = false;
  bool inverse_kkt_start = true;
  // Each step's equilibrium both by continuation (Newton's method from the
  // first-order prediction: the branch the fit is on) and by the solver from
  // its own start, zero controls (the equilibrium it picks for the game: it
  // may be another branch, another passing order), the one nearer to the
  // observations kept (not where the continued one meets them to rounding:
  // none can be nearer). false: continuation alone, the solver only where it
  // fails (half the work; the fit may end on another branch than the observed one).
  bool branch_search = true;
  int max_iterations = 30;
  // Converged when an accepted step lowers the cost by less than this
  // fraction, or moves no parameter by more than step_tolerance (relative to max(1, |theta|)).
  double cost_tolerance = 1e-7;
  double step_tolerance = 1e-7;
  double initial_damping = 1e-4;  // lambda of (J'J + lambda diag(J'J)) at the start
  // The observation noise's standard deviation, for the covariance; <= 0: from the residual.
  double noise = 0.0;
  std::optional<FitPrior> prior;  // none: the maximum likelihood fit
  // Seconds of wall time (the monotonic clock) the whole fit may take, its solves included (each solve stops at
  // the fit's deadline too); on expiry the fit returns the best point it has evaluated with status kTimeBudget.
  // 0: no limit.
  double time_budget = 0.0;
  FitProgress* progress = nullptr;  // not owned; null: none
};

// kTimeBudget: FitOptions::time_budget ran out first; the result is the lowest objective evaluated by then (the
// start's values if not even the start's equilibrium was solved: rms NaN, no deviations).
enum class FitStatus { kConverged, kMaxIterations, kStalled, kFailed, kTimeBudget };
std::string_view fitStatusName(FitStatus status);

struct FitResult {
  FitStatus status = FitStatus::kFailed;
  std::string message;
  Game game;                     // the game with the fitted values
  Trajectory trajectory;         // its equilibrium
  std::vector<std::string> labels;  // per entry of theta
  Vector theta_initial;          // the game's own values
  Vector theta_start;            // where the refinement started
  Vector theta;                  // fitted
  Vector standard_deviation;     // per entry (inf: not determined by the observations)
  Matrix covariance;             // p x p (inf on undetermined rows and columns)
  std::vector<bool> identifiable;
  std::string start;             // where the kept refinement started: "inverse_kkt", "inverse_kkt_reconstructed",
                                 // "scenario", "observed_branch" or "given"
  int starts = 1;                // refinements run: more when the first ended far from the observations
  // The kept refinement too ended more than twice as far from the observations as the reconstructed
  // trajectory (message says so): a local minimum, or a model that cannot follow the observations.
  bool far_from_observations = false;
  InverseKktResult inverse_kkt;  // the start's details (applicable or why not)
  int observations = 0;          // scalar rows
  double rms_initial = 0.0;      // observation residual (rms) at theta_initial ... (NaN if not solved)
  double rms_start = 0.0;        // ... at the start
  double rms = 0.0;              // ... at the fitted values
  double sigma = 0.0;            // the noise used for the covariance
  int iterations = 0;
  int solves = 0;                // equilibrium solves by the solver
  int continuations = 0;         // equilibria found by Newton's method from the first-order prediction instead
  int sensitivity_solves = 0;    // LQ / KKT solves for derivatives (one per parameter entry per iteration)
  int differenced_columns = 0;   // Jacobian columns by differences of re-solves where the equilibrium has none
  std::vector<int> differenced_per_entry;  // ... of each entry of theta (labels' order): which ones they were
  double time_ms = 0.0;
  SensitivityReport sensitivity;  // at the fitted equilibrium
  // With a prior: its mean and width per entry (width infinity: none on that entry), the noise it is weighed
  // against, and the two parts of the fitted objective: 1/2 |S tau* - y|^2 and the prior's
  // 1/2 sigma^2 sum ((theta - mean) / width)^2.
  bool has_prior = false;
  Vector prior_mean, prior_width;
  double prior_noise = 0.0;
  double observation_cost = 0.0, prior_cost = 0.0;
};

// Throws std::invalid_argument for observations outside the game or an empty parameter set.
FitResult fitGame(const Game& game, const ObservationSet& observations, const ParameterSet& params,
                  const FitOptions& options = {});

// A warm-started refit (online estimation): start at theta, solve from `warm` controls, skip the inverse-KKT start.
FitResult refitGame(const Game& game, const ObservationSet& observations, const ParameterSet& params,
                    const Vector& theta, const std::vector<Vector>& warm, const FitOptions& options = {});

}  // namespace pilqr
