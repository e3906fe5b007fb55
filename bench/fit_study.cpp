// SPDX-License-Identifier: BSD-3-Clause
// How well `pilqr fit` recovers unseen games (issue 29's synthetic targets):
// N games drawn around a scenario (every goal moved by up to 1 m, goal
// speeds from [0, 1] m/s, the coupling weight from [60, 160]; with --weights,
// each agent's Q diagonal scaled by [0.6, 1.5] too), each solved for its
// equilibrium, which is then observed and fitted from the unchanged scenario:
//   complete: every agent's whole state at every knot, no noise
//             (targets: goals within 0.05 m, weights within 5 %);
//   noisy:    every agent's position at every other knot, 0.1 m noise
//             (targets: 0.3 m and 20 %).
// Prints, per setting, how many fits meet the targets, the median and worst
// errors, the median time and solves per fit.
//
//   build/pilqr_fit_study [SCENARIO] [--games N] [--seed S] [--weights] [--param PATH ...]   (--help)
//
// --param fits those parameters only (drawn as above by kind: a goal's
// position or speed entry, a weight), e.g. the 4-parameter fit on
// a 3-agent game: --param 'agents[car2].goal[0,1,3]' --param 'couplings[0].weight'.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "pilqr/io/input_error.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/sensitivity/game_fit.hpp"

using namespace pilqr;

namespace {

struct Setting {
  std::string name;
  bool complete;
  double position_target, weight_target;
};

struct Tally {
  // as_likely: fits whose equilibrium meets the observations at least as well
  // as the true game's own (the truth is then no more likely: a miss there is
  // what the observations do not determine, not a fit that stopped short).
  int fits = 0, met = 0, converged = 0, as_likely = 0;
  std::vector<double> position_error, speed_error, weight_error, time_ms, solves;
};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double worst(const std::vector<double>& v) { return v.empty() ? NAN : *std::max_element(v.begin(), v.end()); }

}  // namespace

int main(int argc, char** argv) {
  std::string path = "scenarios/intersection3.yaml";
  int games = 20;
  unsigned seed = 1;
  bool weights = false, each = false;
  std::vector<std::string> chosen;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--help") {
      std::printf("usage: pilqr_fit_study [SCENARIO] [--games N] [--seed S] [--weights] [--each] [--param PATH ...]\n"
                  "  --each: a line per fit (game, setting, met, rms against the true game's, worst errors)\n");
      return 0;
    }
    if (arg == "--games" && a + 1 < argc) games = std::atoi(argv[++a]);
    else if (arg == "--seed" && a + 1 < argc) seed = static_cast<unsigned>(std::atoi(argv[++a]));
    else if (arg == "--weights") weights = true;
    else if (arg == "--each") each = true;
    else if (arg == "--param" && a + 1 < argc) chosen.push_back(argv[++a]);
    else if (arg[0] != '-') path = arg;
    else {
      std::fprintf(stderr, "error: unknown argument '%s' (--help)\n", arg.c_str());
      return 2;
    }
  }
  Game scenario;
  try {
    scenario = loadScenarioFile(path);
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  // Every agent's goal position and speed (the last state entry of a
  // unicycle or bicycle is its speed), the first coupling entry's weight.
  std::vector<std::string> paths;
  std::vector<int> position_entries, speed_entries, weight_entries;
  for (const auto& agent : scenario.agents) {
    const std::string a = "agents[" + agent.name + "]";
    paths.push_back(a + ".goal[0,1,3]");
    if (weights) paths.push_back(a + ".Q[0,1,3]");
  }
  paths.push_back("couplings[0].weight");
  if (!chosen.empty()) paths = chosen;
  ParameterSet params;
  try {
    params = ParameterSet(scenario, paths);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  for (int j = 0; j < params.size(); ++j) {
    const std::string label = params.label(j);
    if (label.find(".goal[0]") != std::string::npos || label.find(".goal[1]") != std::string::npos)
      position_entries.push_back(j);
    else if (label.find(".goal[3]") != std::string::npos)
      speed_entries.push_back(j);
    else
      weight_entries.push_back(j);
  }
  const std::vector<Setting> settings = {{"complete", true, 0.05, 0.05}, {"noisy", false, 0.3, 0.2}};
  std::vector<Tally> tally(settings.size());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), speed(0.0, 1.0), weight(60.0, 160.0), scale(0.6, 1.5);
  std::normal_distribution<double> noise(0.0, 0.1);
  const Vector theta0 = params.values(scenario);
  for (int g = 0; g < games; ++g) {
    Vector truth = theta0;
    for (int j : position_entries) truth(j) += unit(rng);
    for (int j : speed_entries) truth(j) = speed(rng);
    for (int j : weight_entries)
      truth(j) = params.label(j).find("couplings") != std::string::npos ? weight(rng) : truth(j) * scale(rng);
    const Game unseen = params.applied(scenario, truth);
    const EquilibriumSolution solution = solveEquilibrium(unseen, equilibriumKindOf(unseen), SolverOptions{});
    const EquilibriumSensitivity polished(unseen, solution.result.trajectory, {}, solution.multipliers);
    for (std::size_t s = 0; s < settings.size(); ++s) {
      ObservationSet obs;
      if (settings[s].complete) {
        obs = observe(unseen, polished.trajectory());
      } else {
        std::vector<int> knots;
        for (int k = 0; k <= scenario.horizon; k += 2) knots.push_back(k);
        obs = observe(unseen, polished.trajectory(), {}, knots, true);
        for (auto& o : obs.items)
          for (int e = 0; e < o.value.size(); ++e) o.value(e) += noise(rng);
      }
      const FitResult fit = fitGame(scenario, obs, params);
      const Vector truth_residual = observationResidual(unseen, obs, polished.trajectory());
      const double truth_rms =
          std::sqrt(truth_residual.squaredNorm() / std::max<Eigen::Index>(1, truth_residual.size()));
      Tally& t = tally[s];
      ++t.fits;
      t.as_likely += fit.rms <= truth_rms * (1.0 + 1e-9);
      t.converged += fit.status == FitStatus::kConverged;
      double position = 0.0, speed_err = 0.0, weight_err = 0.0;
      for (int j : position_entries) position = std::max(position, std::abs(fit.theta(j) - truth(j)));
      for (int j : speed_entries) speed_err = std::max(speed_err, std::abs(fit.theta(j) - truth(j)));
      for (int j : weight_entries) weight_err = std::max(weight_err, std::abs(fit.theta(j) - truth(j)) / truth(j));
      t.position_error.push_back(position);
      t.speed_error.push_back(speed_err);
      t.weight_error.push_back(weight_err);
      t.time_ms.push_back(fit.time_ms);
      t.solves.push_back(fit.solves + fit.continuations);
      const bool met = position <= settings[s].position_target && weight_err <= settings[s].weight_target;
      t.met += met;
      if (each)
        std::printf("game %d %-8s %-4s %-14s rms %.4g (true game %.4g), start %s, goal %.3g m, speed %.3g m/s, "
                    "weight %.1f %%, %d solves\n",
                    g, settings[s].name.c_str(), met ? "met" : "miss", fitStatusName(fit.status).data(), fit.rms,
                    truth_rms, fit.start.c_str(), position, speed_err, 100 * weight_err, fit.solves);
    }
  }
  std::string fitted;
  for (const auto& p : paths) fitted += (fitted.empty() ? "" : " ") + p;
  std::printf("%s: %d unseen games, %d parameter entries: %s\n", scenario.name.c_str(), games, params.size(),
              fitted.c_str());
  std::printf("%-9s %9s %9s %10s %12s %12s %12s %12s %12s %12s %9s %9s\n", "setting", "met", "converged",
              "as likely", "goal med m", "goal max m", "speed med", "speed max", "weight med", "weight max", "ms med",
              "solves");
  for (std::size_t s = 0; s < settings.size(); ++s) {
    const Tally& t = tally[s];
    // Without noise the truth meets the observations exactly: "as likely" says nothing there.
    const std::string as_likely =
        settings[s].complete ? "-" : std::to_string(t.as_likely) + "/" + std::to_string(t.fits);
    std::printf("%-9s %6d/%-2d %6d/%-2d %10s %12.3g %12.3g %12.3g %12.3g %11.1f%% %11.1f%% %9.1f %9.0f\n",
                settings[s].name.c_str(), t.met, t.fits, t.converged, t.fits, as_likely.c_str(),
                median(t.position_error),
                worst(t.position_error), median(t.speed_error), worst(t.speed_error), 100 * median(t.weight_error),
                100 * worst(t.weight_error), median(t.time_ms), median(t.solves));
  }
  std::printf("targets: complete goals <= 0.05 m and weights <= 5 %%; noisy 0.3 m and 20 %%\n");
  std::printf("as likely (noisy): the fitted equilibrium meets the observations at least as well as the true game's\n");
  return 0;
}
