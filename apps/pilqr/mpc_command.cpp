// SPDX-License-Identifier: BSD-3-Clause
// `pilqr mpc SCENARIO`: receding-horizon planning in closed loop, RUN.json
// and a waypoint stream.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <numeric>
#include <sstream>
#include <cstdio>
#include <cstring>
#include <optional>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "flag_checks.hpp"
#include "interrupts.hpp"
#include "output_paths.hpp"
#include "progress_line.hpp"
#include "solver_flags.hpp"
#include "pilqr/io/io_error.hpp"
#include "pilqr/io/result_json.hpp"
#include "pilqr/io/run_json.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/sensitivity/parameter_set.hpp"
#include "pilqr/sensitivity/online_estimation_settings.hpp"
#include "scenario_input.hpp"
#include "view_option.hpp"

namespace pilqr::cli {
namespace {

struct MpcFlags {
  std::string scenario, output, waypoints;
  std::optional<int> horizon_steps, seed;
  std::optional<double> duration, noise, constraint_backoff, rate, goal_tolerance, collision_distance, plant_tolerance;
  int threads = 0;
  int equilibria = 0;
  double switch_margin = TopologyConsistencyOptions{}.switch_margin;
  bool no_plans = false, quiet = false, joint = false, no_initial_plan = false, follow_kept_plan = false;
  double initial_time_budget = 0.0;
  // Online estimation with a hidden truth (docs/inverse.md, "Online").
  std::vector<std::string> estimate, ego, observe, true_params;
  std::string truth;
  int window = 10;
  std::string estimate_prior = "scenario";
  std::optional<std::string> noise_model;
  std::vector<std::string> estimate_prior_widths;
  std::optional<double> estimate_noise;
  std::shared_ptr<SolverFlagValues> solver_options = std::make_shared<SolverFlagValues>();
};


// The executed motion's peak accelerations along and across each agent's heading (the plant report's), on one
// line; a large game gets the largest of each and whose it is.
void printPeakAccelerations(std::ostream& log, const Game& game, const PlantReport& p) {
  const int N = game.agentCount();
  if (N == 0 || p.peak_lateral_acceleration.size() != static_cast<std::size_t>(N)) return;
  const std::streamsize precision = log.precision();
  log << std::fixed << std::setprecision(2) << "peak acceleration longitudinal / lateral (m/s^2):";
  if (N <= 12) {
    for (int i = 0; i < N; ++i)
      log << (i ? ", " : " ") << game.agents[i].name << " " << p.peak_longitudinal_acceleration[i] << " / "
          << p.peak_lateral_acceleration[i];
  } else {
    const auto largest = [&](const std::vector<double>& v) {
      return static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());
    };
    const int lon = largest(p.peak_longitudinal_acceleration), lat = largest(p.peak_lateral_acceleration);
    log << " largest " << p.peak_longitudinal_acceleration[lon] << " (" << game.agents[lon].name << ") / "
        << p.peak_lateral_acceleration[lat] << " (" << game.agents[lat].name << ")";
  }
  log << "\n" << std::defaultfloat << std::setprecision(static_cast<int>(precision));
}

}  // namespace

// --true-param PATH=V1,V2,...: the values of the entries the path selects.
static void applyTrueParameter(Game& truth, const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos)
    throw std::invalid_argument("--true-param " + spec + ": expected PATH=VALUE[,VALUE...]");
  const std::string path = spec.substr(0, eq);
  ResolvedParameter p;
  try {
    p = resolveParameter(truth, path);
  } catch (const ParameterPathError& e) {
    throw std::invalid_argument(std::string("--true-param ") + e.what());
  }
  std::vector<double> values;
  std::stringstream list(spec.substr(eq + 1));
  for (std::string item; std::getline(list, item, ',');) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v))
      throw std::invalid_argument("--true-param " + spec + ": '" + item + "' is not a number");
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) != p.size())
    throw std::invalid_argument("--true-param " + spec + ": " + path + " has " + std::to_string(p.size()) +
                                " entries, " + std::to_string(values.size()) + " values given");
  try {
    setParameterValue(truth, p, Eigen::Map<const Vector>(values.data(), p.size()));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--true-param " + spec + ": " + e.what());
  }
}

Command addMpcCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("mpc", "Receding-horizon planning in closed loop (simulated plant)");
  auto f = std::make_shared<MpcFlags>();
  sub->add_option("scenario", f->scenario, "Scenario YAML file")->required();
  sub->add_option("-o,--output", f->output, "Write RUN.json here ('-': standard output, the summary then goes to "
                                            "standard error)");
  sub->add_option("--horizon-steps", f->horizon_steps, "Plan horizon in steps (default: mpc.horizon_steps, else horizon)")
      ->check(flag_checks::positiveInteger());
  sub->add_option("--duration", f->duration, "Simulated seconds (default: mpc.duration, else 3 x horizon time)")
      ->check(flag_checks::positiveNumber());
  sub->add_option("--noise", f->noise, "Plant noise std. dev. per plant step, in the units of what --noise-model "
                                      "disturbs (default: mpc.noise, else 0)")
      ->check(flag_checks::nonNegativeNumber());
  sub->add_option("--noise-model", f->noise_model,
                  "Where the noise enters: 'state' (every state entry after each step) or 'input' (every control "
                  "entry, within its bounds, before the plant integrates it); default: mpc.noise_model, else state")
      ->check(CLI::IsMember({"state", "input"}));
  sub->add_option("--constraint-backoff", f->constraint_backoff,
                  "Plan obstacles and walls this much tighter (pair distances sqrt(2) times), so that noise does not "
                  "push the motion into them (m; default: 3 std. dev. of one step's noise in position: 3 x --noise "
                  "for state noise)")
      ->check(flag_checks::nonNegativeNumber());
  sub->add_option("--seed", f->seed, "Noise seed (default 1)")->check(flag_checks::integerAtLeast(0));
  sub->add_option("--rate", f->rate, "Replans per second; the plant advances 1/rate between them (default 1/dt)")
      ->check(flag_checks::positiveNumber());
  sub->add_option("--goal-tolerance", f->goal_tolerance, "Stop when every agent is this close to its goal (m, default 0.1)")
      ->check(flag_checks::positiveNumber());
  sub->add_option("--collision-distance", f->collision_distance,
                  "Plant report: pairs closer than this collide (m; default: only pairs with a hard min_distance)")
      ->check(flag_checks::nonNegativeNumber());
  sub->add_option("--plant-tolerance", f->plant_tolerance,
                  "Plant report: a hard constraint or bound exceeded by more than this is violated (default 1e-3)")
      ->check(flag_checks::nonNegativeNumber());
  sub->add_option("--waypoints", f->waypoints, "Write t,agent,x,y,z,yaw rows here ('-': stream to stdout); a file appears, whole, when the run ends");
  sub->add_option("--threads", f->threads, "Threads of the decomposed replan (default: every core)")
      ->check(flag_checks::integerAtLeast(0));
  sub->add_flag("--joint", f->joint, "Replan the whole game with one dense solver, never by decomposition");
  sub->add_flag("--no-plans", f->no_plans, "Leave the per-step plans out of RUN.json");
  sub->add_flag("--no-initial-plan", f->no_initial_plan,
                "Do not plan once at rest before the first step: the first replan starts from zero controls");
  sub->add_option("--initial-time-budget", f->initial_time_budget,
                  "Seconds the initial plan (at rest, before the first step) may take (default 0: no limit)")
      ->check(flag_checks::nonNegativeNumber());
  sub->add_flag("--follow-kept-plan", f->follow_kept_plan,
                "A replan that falls back to the previous plan follows it from the measured state by its feedback gains");
  sub->add_option("--equilibria", f->equilibria,
                  "Keep each close pair's passing order and side across replans: solve up to N other topology "
                  "classes per replan and switch only to one better by --switch-margin (docs/equilibria.md)")
      ->check(flag_checks::positiveInteger());
  sub->add_option("--switch-margin", f->switch_margin,
                  "With --equilibria: the relative potential improvement that justifies a switch (default 0.05)")
      ->check(flag_checks::nonNegativeNumber());
  sub->add_flag("-q,--quiet", f->quiet, "Print nothing but errors");
  sub->add_option("--estimate", f->estimate,
                  "Estimate this parameter online, every replan, from the last measured states (a scenario path such as "
                  "agents[car2].goal; repeat the flag; docs/inverse.md)");
  sub->add_option("--truth", f->truth,
                  "Hidden truth: a scenario of the same agents with the true parameters; the agents other than --ego act "
                  "by it (each replan, the first controls of its own plan)");
  sub->add_option("--true-param", f->true_params,
                  "Hidden truth as PATH=V1,V2,...: the scenario with this parameter changed (repeat; with or instead of "
                  "--truth, e.g. agents[car2].goal[0,1]=-7,0.6)");
  sub->add_option("--ego", f->ego, "With --truth: an agent the planner commands (repeat the flag)");
  sub->add_option("--observe", f->observe,
                  "An agent whose states the estimation observes (repeat; default: the agents other than --ego, or all)");
  sub->add_option("--window", f->window, "Measured states in the estimation window (default 10)")
      ->check(flag_checks::integerAtLeast(3));
  sub->add_option("--estimate-prior", f->estimate_prior,
                  "The estimation's Gaussian prior while its window fills: centred on the scenario's values "
                  "('scenario', the default), on the estimate before each refit ('previous'), or none ('none')")
      ->check(CLI::IsMember({"previous", "scenario", "none"}));
  sub->add_option("--estimate-prior-width", f->estimate_prior_widths,
                  "PATH=W[,W...]: the estimation prior's width for one --estimate's entries (one for all or one each; "
                  "'inf': no prior on it; default half of max(1, |value|)); repeat the flag");
  sub->add_option("--estimate-noise", f->estimate_noise,
                  "The residuals' standard deviation the estimation prior is weighed against (default 1; larger: a "
                  "stronger prior)")
      ->check(flag_checks::positiveNumber());
  addSolverOptionFlags(*sub, f->solver_options);
  const auto view = addViewOption(sub);
  return [f, view]() {
    requireViewerIfAsked(*view);
    f->scenario = resolveScenarioArgument(f->scenario);
    if (!f->truth.empty()) f->truth = resolveScenarioArgument(f->truth);
    OutputPaths()
        .input(f->scenario)
        .input(f->truth)
        .file("--output", f->output)
        .file("--waypoints", f->waypoints)
        .file("--view", *view)
        .check();
    const Game game = loadScenarioReportingWarnings(f->scenario, f->quiet);
    const auto& d = game.mpc_defaults;
    MpcOptions options;
    options.plan_horizon = f->horizon_steps.value_or(d.horizon_steps.value_or(game.horizon));
    options.duration = f->duration.value_or(d.duration.value_or(3.0 * game.horizon * game.dt));
    options.noise = f->noise.value_or(d.noise.value_or(0.0));
    options.noise_model = f->noise_model ? *noiseModelFromName(*f->noise_model) : d.noise_model.value_or(NoiseModel::kState);
    options.constraint_backoff = f->constraint_backoff;
    options.seed = static_cast<unsigned>(f->seed.value_or(d.seed.value_or(1)));
    if (f->rate || d.rate) options.rate = f->rate ? *f->rate : *d.rate;
    options.goal_tolerance = f->goal_tolerance.value_or(d.goal_tolerance.value_or(options.goal_tolerance));
    options.record_plans = !f->no_plans;
    options.initial_plan = !f->no_initial_plan;
    options.initial_time_budget = f->initial_time_budget;
    options.follow_kept_plan = f->follow_kept_plan;
    options.decompose = !f->joint;
    options.decomposition.threads = f->threads;
    options.consistency.alternatives = f->equilibria;
    options.consistency.switch_margin = f->switch_margin;
    if (f->equilibria > 0) options.decompose = false;  // the consistent replan is the dense one
    options.solver = solverOptionsFor(game, *f->solver_options, options.solver);
    // A robot is commanded every period: without a budget of its own (flag or
    // the scenario's solver block), each replan gets the period.
    const auto budget_flag = f->solver_options->find("time_budget");
    const bool budget_given = (budget_flag != f->solver_options->end() && budget_flag->second) ||
                              game.solver_defaults.settings.count("time_budget");
    if (!budget_given) options.solver.time_budget = 1.0 / options.rate.value_or(1.0 / game.dt);
    if (f->collision_distance) options.plant.collision_distance = *f->collision_distance;
    if (f->plant_tolerance) options.plant.tolerance = *f->plant_tolerance;
    const auto agentIndex = [&game](const std::string& flag, const std::string& name) {
      for (int i = 0; i < game.agentCount(); ++i)
        if (game.agents[i].name == name) return i;
      std::string known;
      for (const auto& a : game.agents) known += (known.empty() ? "" : ", ") + a.name;
      throw std::invalid_argument(flag + " " + name + ": no such agent (agents: " + known + ")");
    };
    if (!f->truth.empty() || !f->true_params.empty()) {
      if (f->ego.empty())
        throw std::invalid_argument(std::string(f->truth.empty() ? "--true-param" : "--truth") +
                                    " needs --ego: the agents the planner commands");
      Game truth = f->truth.empty() ? game : loadScenarioReportingWarnings(f->truth, f->quiet);
      for (const std::string& spec : f->true_params) applyTrueParameter(truth, spec);
      if (truth.agentCount() != game.agentCount())
        throw std::invalid_argument("--truth " + f->truth + ": has " + std::to_string(truth.agentCount()) +
                                    " agents, the scenario " + std::to_string(game.agentCount()));
      for (int i = 0; i < game.agentCount(); ++i)
        if (truth.agents[i].name != game.agents[i].name || truth.agents[i].dynamics_name != game.agents[i].dynamics_name)
          throw std::invalid_argument("--truth " + f->truth + ": agent " + std::to_string(i) + " is '" +
                                      truth.agents[i].name + "' (" + truth.agents[i].dynamics_name +
                                      "), the scenario's '" + game.agents[i].name + "' (" +
                                      game.agents[i].dynamics_name + ")");
      options.truth = std::move(truth);
    } else if (!f->ego.empty()) {
      throw std::invalid_argument("--ego is for --truth or --true-param");
    }
    for (const auto& name : f->ego) options.ego.push_back(agentIndex("--ego", name));
    if (!f->estimate.empty()) {
      OnlineEstimationSettings estimation{f->estimate, {}, f->window, f->estimate_prior, f->estimate_prior_widths,
                                          f->estimate_noise};
      for (const auto& name : f->observe) estimation.observed_agents.push_back(agentIndex("--observe", name));
      if (estimation.observed_agents.empty() && !options.ego.empty())
        for (int i = 0; i < game.agentCount(); ++i)
          if (std::find(options.ego.begin(), options.ego.end(), i) == options.ego.end())
            estimation.observed_agents.push_back(i);
      options.estimation = onlineEstimationOptions(game, estimation, options.solver);
    } else if (!f->observe.empty() || f->window != 10 || f->estimate_prior != "scenario" ||
               !f->estimate_prior_widths.empty() || f->estimate_noise) {
      throw std::invalid_argument("--observe, --window and --estimate-prior* are for --estimate");
    }

    // Waypoints: stdout line-buffered while the run goes on (the summary then
    // goes to stderr so the stream stays clean), or a temporary file renamed
    // over the target when the run ends, so a file is never half a run.
    const bool stream = f->waypoints == "-";
    const std::string waypoint_temporary = f->waypoints + ".partial" + std::to_string(::getpid());
    std::ofstream waypoint_file;
    std::optional<RemoveOnInterrupt> remove_partial;
    if (!f->waypoints.empty() && !stream) {
      remove_partial.emplace(waypoint_temporary);
      waypoint_file.open(waypoint_temporary);
      if (!waypoint_file) throw IoError(f->waypoints, std::strerror(errno));
    }
    std::ostream* waypoint_out = stream ? &std::cout : (waypoint_file.is_open() ? &waypoint_file : nullptr);
    auto checkWaypoints = [&] {
      if (stream) {
        std::cout.flush();
        checkStdout();
      } else if (waypoint_out && !*waypoint_out) {
        std::remove(waypoint_temporary.c_str());
        throw IoError(f->waypoints, "write failed");
      }
    };
    if (waypoint_out) *waypoint_out << kWaypointHeader << "\n";
    const bool run_to_stdout = toStdout(f->output);
    std::ostream& log = stream || run_to_stdout || toStdout(*view) ? std::cerr : std::cout;

    // Simulated time against the run's duration: the estimate of the time left.
    std::atomic<double> simulated{0.0};
    const double total = options.duration;
    MpcRun run;
    try {
      ProgressLine progress(game.name + " closed loop", !f->quiet, [&simulated, total] {
        Progress p;
        const double t = simulated.load();
        char detail[64];
        std::snprintf(detail, sizeof detail, "t = %.2f of %.2f s simulated", t, total);
        p.detail = detail;
        p.fraction = std::min(1.0, t / total);
        return p;
      });
      run = runClosedLoop(
          game, options,
          [&](const Waypoint& w) {
            if (!waypoint_out) return;
            *waypoint_out << waypointCsvRow(game, w) << "\n";
            checkWaypoints();
          },
          [&](double t, double) { simulated.store(t); });
      if (waypoint_file.is_open()) {
        waypoint_file.close();
        if (!waypoint_file) throw IoError(f->waypoints, "write failed");
        HoldInterrupts hold;
        if (std::rename(waypoint_temporary.c_str(), f->waypoints.c_str()) != 0)
          throw IoError(f->waypoints, std::strerror(errno));
      }
    } catch (...) {
      if (waypoint_file.is_open() || !f->waypoints.empty()) std::remove(waypoint_temporary.c_str());
      throw;
    }
    if (!f->output.empty()) {
      HoldInterrupts hold;
      if (run_to_stdout) {
        std::cout << runToJson(game, run) << std::flush;
        checkStdout();
      } else {
        writeFileAtomically(f->output, runToJson(game, run));
      }
    }
    if (!view->empty()) writeViewIfAsked(*view, runToJson(game, run), f->scenario);

    if (!f->quiet) {
      const SolveTimeSummary t = summarizeSolveTimes(run.solve_times_ms);
      const double budget_ms = 1000.0 * run.plant_dt;
      log << game.name << ": " << run.steps << " steps of " << run.plant_dt << " s (plan " << run.plan_horizon
          << " x " << run.dt << " s), " << run.failed_steps << " failed solves\n"
          << std::fixed << std::setprecision(3) << "solve time median " << t.median << " ms, p99 " << t.p99
          << " ms, max " << t.max << " ms (budget " << budget_ms << " ms per replan, " << run.over_budget_steps
          << " over)\n"
          << "min distance " << run.min_distance << " m\n" << std::defaultfloat;
      const PlantReport& p = run.plant;
      log << "fallbacks: " << run.fallbacks[1] << " previous plan, " << run.fallbacks[2] << " braking; "
          << run.time_budget_steps << " replans out of time\n"
          << "plant: " << p.collisions << " collisions, min swept distance " << p.min_swept_distance << " m";
      for (const auto& [type, count] : p.violations)
        if (count > 0) log << ", " << type << " violated " << count << "x (max " << p.max_violation.at(type) << ")";
      log << (p.violated() ? " -- the executed motion violated a hard constraint\n" : ", every hard constraint held\n");
      if (run.topology_switches >= 0)
        log << "topology switches " << run.topology_switches << " (pairs whose passing order or side a replan flipped"
            << (run.topology_alternatives > 0 ? "; " + std::to_string(run.topology_alternatives) +
                                                    " other classes solved per replan, " +
                                                    std::to_string(run.alternative_plans) + " plans taken from them"
                                              : std::string())
            << ")\n";
      if (!run.largest_components.empty() && *std::max_element(run.components.begin(), run.components.end()) > 1)
        log << "components per replan up to " << *std::max_element(run.components.begin(), run.components.end())
            << ", largest " << *std::max_element(run.largest_components.begin(), run.largest_components.end())
            << " agents; " << std::accumulate(run.rebuilt_components.begin(), run.rebuilt_components.end(), 0)
            << " component solvers built\n";
      if (game.constrained())  // replans that came back constraint_violation used a fallback plan
        log << run.infeasible_steps << " replans with a constraint violated (a fallback plan was used)\n";
      for (int i = 0; i < game.agentCount(); ++i)
        log << "  " << std::left << std::setw(12) << game.agents[i].name
            << (run.reached_goal[i] ? " reached its goal\n" : " did not reach its goal\n");
      printPeakAccelerations(log, game, p);
      if (!run.estimate_labels.empty()) {
        std::vector<double> times;
        for (std::size_t k = 0; k < run.estimation_times_ms.size(); ++k)
          if (run.estimation_ran[k]) times.push_back(run.estimation_times_ms[k]);
        const SolveTimeSummary et = summarizeSolveTimes(times);
        log << std::fixed << std::setprecision(3) << "online estimation: " << times.size() << " refits, median "
            << et.median << " ms, p99 " << et.p99 << " ms, max " << et.max << " ms per replan (on top of the solve)\n"
            << std::defaultfloat << std::setprecision(6);
        for (std::size_t j = 0; j < run.estimate_labels.size(); ++j) {
          log << "  " << std::left << std::setw(28) << run.estimate_labels[j] << std::right << " "
              << (run.estimates.empty() ? NAN : run.estimates.back()(j));
          if (run.estimate_truth.size() > 0) log << "   (truth " << run.estimate_truth(j) << ")";
          log << "\n";
        }
      }
    }
    bool all = true;
    for (bool r : run.reached_goal) all = all && r;
    return all && run.failed_steps == 0 && !run.plant.violated() ? kExitOk : kExitNotConverged;
  };
}

}  // namespace pilqr::cli
