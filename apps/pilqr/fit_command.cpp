// SPDX-License-Identifier: BSD-3-Clause
// `pilqr fit SCENARIO OBSERVED --param PATH ...`: estimate parameters of a
// game from observed trajectories (the inverse game, docs/inverse.md) and
// write the scenario with the fitted values.
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "flag_checks.hpp"
#include "interrupts.hpp"
#include "output_paths.hpp"
#include "progress_line.hpp"
#include "scenario_input.hpp"
#include "solver_flags.hpp"
#include "pilqr/io/fit_report_json.hpp"
#include "pilqr/io/fitted_scenario.hpp"
#include "pilqr/io/io_error.hpp"
#include "pilqr/io/observations_reader.hpp"
#include "pilqr/io/result_json.hpp"
#include "pilqr/sensitivity/prior_width_flags.hpp"
#include "pilqr/solver/deadline.hpp"

namespace pilqr::cli {
namespace {

struct FitFlags {
  std::string scenario, observed, output, report;
  std::vector<std::string> params, prior_widths;
  bool prior = false;
  bool positions_only = false, no_kkt_start = false, open_loop = false, quiet = false;
  std::optional<double> noise;
  int iterations = 30;
  double time_budget = 0.0;
  std::shared_ptr<SolverFlagValues> solver_options = std::make_shared<SolverFlagValues>();
};

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot read the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The progress line's source: where the fit is, and against --time-budget how much of it is left at most.
Progress fitProgress(const FitProgress& at, int max_iterations, double budget_s, double elapsed_s) {
  Progress p;
  const int start = at.start.load(std::memory_order_relaxed);
  if (start > 0)
    p.detail = "start " + std::to_string(start) + ", iteration " +
               std::to_string(at.iteration.load(std::memory_order_relaxed)) + " of at most " +
               std::to_string(max_iterations) + ", ";
  p.detail += std::to_string(at.solves.load(std::memory_order_relaxed)) + " solves, " +
              std::to_string(at.continuations.load(std::memory_order_relaxed)) + " continuations";
  if (const int d = at.differenced.load(std::memory_order_relaxed); d > 0)
    p.detail += ", " + std::to_string(d) + " derivative columns by re-solves";
  if (budget_s > 0.0) {
    p.fraction = std::min(1.0, elapsed_s / budget_s);
    p.fraction_is_bound = true;
  }
  return p;
}

void printSummary(const Game& game, const ParameterSet& params, const FitResult& fit, std::ostream& out) {
  out << game.name << ": fit " << fitStatusName(fit.status) << " after " << fit.iterations << " iterations ("
      << fit.solves << " solves, " << fit.continuations << " by continuation"
      << (fit.differenced_columns > 0
              ? ", " + std::to_string(fit.differenced_columns) + " derivative columns by re-solves"
              : std::string())
      << "; " << std::fixed << std::setprecision(1)
      << fit.time_ms << " ms), start " << fit.start
      << (fit.starts > 1 ? " (the best of " + std::to_string(fit.starts) + " starts)" : std::string()) << "\n"
      << std::defaultfloat;
  if (!fit.message.empty()) out << "  " << fit.message << "\n";
  out << std::setprecision(4) << "observation rms " << fit.rms_initial << " -> " << fit.rms << " (" << fit.observations
      << " observed entries)\n";
  if (fit.has_prior) {
    const double total = fit.observation_cost + fit.prior_cost;
    out << "prior (noise " << fit.prior_noise << "): " << fit.prior_cost << " of the objective " << total << " ("
        << std::setprecision(3) << (total > 0.0 ? 100.0 * fit.prior_cost / total : 0.0) << " %)\n";
  }
  for (int j = 0; j < params.size(); ++j) {
    out << "  " << std::left << std::setw(28) << fit.labels[j] << std::right << std::setprecision(6) << std::setw(12)
        << fit.theta(j);
    if (!fit.identifiable[j] && !(fit.has_prior && std::isfinite(fit.prior_width(j))))
      out << "   not determined by the observations (kept)";
    else
      out << " +- " << std::setprecision(2) << fit.standard_deviation(j) << "   (was " << std::setprecision(6)
          << fit.theta_initial(j) << ")";
    if (fit.has_prior && std::isfinite(fit.prior_width(j)))
      out << "   prior " << std::setprecision(6) << fit.prior_mean(j) << " +- " << std::setprecision(3)
          << fit.prior_width(j) << (fit.identifiable[j] ? "" : ", not seen by the observations");
    out << "\n";
  }
  if (fit.sensitivity.status != SensitivityStatus::kOk && !fit.sensitivity.message.empty())
    out << "note: at the fitted equilibrium, " << fit.sensitivity.message << "\n";
}

}  // namespace

Command addFitCommand(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "fit", "Estimate parameters of a game from observed trajectories (inverse game) and write the fitted scenario");
  auto f = std::make_shared<FitFlags>();
  sub->add_option("scenario", f->scenario, "Scenario YAML file (the parameters' first guess)")->required();
  sub->add_option("observed", f->observed,
                  "Observations: a result JSON (agents' states, as pilqr solve writes) or a CSV with the header "
                  "agent,step,x,y; any subset of agents and knots")
      ->required();
  sub->add_option("--param", f->params,
                  "A parameter to fit, by its scenario path: agents[car2].goal, agents[car2].goal[3], agents[1].Q, "
                  "agents[car1].costs[0].NAME, couplings[0].weight, couplings[0].weight.car2, couplings[0].d_prox "
                  "(repeat the flag; docs/inverse.md)")
      ->required();
  sub->add_option("-o,--output", f->output,
                  "Write the fitted scenario here ('-': standard output, the summary then goes to standard error)");
  sub->add_option("--report", f->report, "Write the fit's report JSON here (values, deviations, covariance, solves)");
  sub->add_flag("--positions-only", f->positions_only, "Of a result JSON's states, observe the positions only");
  sub->add_option("--noise", f->noise,
                  "Standard deviation of the observation noise, for the uncertainty (default: from the residual)")
      ->check(flag_checks::positiveNumber());
  sub->add_flag("--prior", f->prior,
                "A Gaussian prior on every fitted entry, centred on the scenario's value (the maximum a posteriori "
                "fit): width half the entry's scale max(1, |value|) (a lane term's speed_trend: max(6, |value|)), "
                "no more than its distance to its lower bound; "
                "weighed against --noise (default 0.1)");
  sub->add_option("--prior-width", f->prior_widths,
                  "PATH=W[,W...]: the prior's width for one --param's entries (one for all or one each; 'inf': no "
                  "prior on it); implies --prior (repeat the flag)");
  sub->add_option("--fit-iterations", f->iterations, "Most Levenberg-Marquardt iterations (default 30)")
      ->check(flag_checks::integerAtLeast(0));
  sub->add_flag("--no-kkt-start", f->no_kkt_start, "Start from the scenario's values, not the inverse-KKT solution");
  sub->add_flag("--open-loop", f->open_loop,
                "Fit the open-loop Nash equilibrium (iLQGames) even for a potential game");
  sub->add_flag("-q,--quiet", f->quiet, "Print nothing but errors");
  addSolverOptionFlags(*sub, f->solver_options);
  // The solver's --time-budget would bound each solve; a fit's user means the whole fit (each solve stops at the
  // fit's deadline too). A scenario's solver.time_budget still bounds each solve.
  sub->remove_option(sub->get_option("--time-budget"));
  f->solver_options->erase("time_budget");
  sub->add_option("--time-budget", f->time_budget,
                  "Seconds of wall time the whole fit may take; on expiry it writes the best point evaluated by then "
                  "with status time_budget, exit 1 (default 0: no limit)")
      ->check(flag_checks::nonNegativeNumber());
  return [f]() {
    f->scenario = resolveScenarioArgument(f->scenario);
    OutputPaths()
        .input(f->scenario)
        .input(f->observed)
        .file("--output", f->output)
        .file("--report", f->report)
        .check();
    const std::string text = readText(f->scenario);
    const Game game = loadScenarioReportingWarnings(f->scenario, f->quiet);
    ParameterSet params;
    try {
      params = ParameterSet(game, f->params);
    } catch (const ParameterPathError& e) {
      throw std::invalid_argument(std::string("--param ") + e.what());
    }
    ObservationReadOptions read;
    read.positions_only = f->positions_only;
    const ObservationSet observations = readObservationsFile(f->observed, game, read);
    FitOptions options;
    options.solver = solverOptionsFor(game, *f->solver_options);
    options.max_iterations = f->iterations;
    options.inverse_kkt_start = !f->no_kkt_start;
    options.open_loop_game = f->open_loop;
    options.noise = f->noise.value_or(0.0);
    options.time_budget = f->time_budget;
    FitProgress counters;
    options.progress = &counters;
    if (f->prior || !f->prior_widths.empty()) {
      FitPrior prior;
      prior.width = defaultPriorWidths(game, params);
      applyPriorWidthFlags(params, f->prior_widths, "--prior-width", "--param", prior.width);
      if (f->noise) prior.noise = *f->noise;
      options.prior = prior;
    }
    const bool to_stdout = toStdout(f->output);
    std::ostream& log = to_stdout || toStdout(f->report) ? std::cerr : std::cout;
    const FitResult fit = [&] {
      const double started = monotonicSeconds();
      ProgressLine progress("fitting " + std::to_string(params.size()) + " parameter entries of " + game.name,
                            !f->quiet, [&counters, &f, started] {
                              return fitProgress(counters, f->iterations, f->time_budget,
                                                 monotonicSeconds() - started);
                            });
      return fitGame(game, observations, params, options);
    }();
    if (fit.status == FitStatus::kFailed) {
      std::cerr << "error: " << fit.message << "\n";
      return kExitNotConverged;
    }
    if (!f->output.empty()) {
      const std::string yaml = fittedScenarioYaml(text, f->scenario, game, params, fit.theta);
      HoldInterrupts hold;
      if (to_stdout) {
        std::cout << yaml << std::flush;
        checkStdout();
      } else {
        writeFileAtomically(f->output, yaml);
      }
    }
    if (!f->report.empty()) {
      const std::string json = fitReportJson(game, params, fit);
      HoldInterrupts hold;
      if (toStdout(f->report)) {
        std::cout << json << std::flush;
        checkStdout();
      } else {
        writeFileAtomically(f->report, json);
      }
    }
    if (!f->quiet) printSummary(game, params, fit, log);
    return fit.status == FitStatus::kConverged ? kExitOk : kExitNotConverged;
  };
}

}  // namespace pilqr::cli
