// SPDX-License-Identifier: BSD-3-Clause
// `pilqr evaluate commonroad SCENARIO.xml RESULT.json [-o EVAL.json]`: how
// well a result predicts a CommonRoad recording (docs/commonroad.md).
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "flag_checks.hpp"
#include "output_paths.hpp"
#include "pilqr/io/commonroad.hpp"
#include "pilqr/io/commonroad_evaluation.hpp"
#include "pilqr/io/result_json.hpp"

namespace pilqr::cli {
namespace {

using nlohmann::json;

struct EvaluateFlags {
  std::string scenario, result, output;
  long long t0 = -1;  // -1: not given
  std::vector<double> horizons{1, 2, 3};
  bool quiet = false;
};

json optional(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json errorsJson(const DisplacementErrors& d) {
  json ade = json::array(), fde = json::array();
  for (const auto& v : d.ade) ade.push_back(optional(v));
  for (const auto& v : d.fde) fde.push_back(optional(v));
  return {{"ade", ade}, {"fde", fde}, {"ade_all", optional(d.ade_all)}, {"fde_all", optional(d.fde_all)}};
}

json overlapsJson(const std::vector<Overlap>& list, bool with_recorded) {
  json out = json::array();
  for (const Overlap& o : list) {
    json entry = {{"agents", {o.a, o.b}}, {"first_knot", o.first_knot}, {"knots", o.knots}};
    if (with_recorded) entry["recorded_too"] = o.recorded_too;
    out.push_back(entry);
  }
  return out;
}

double fraction(int part, int whole) { return whole ? static_cast<double>(part) / whole : 0.0; }

json evaluationJson(const CommonRoadScenario& s, const EvaluateFlags& flags, const PlannedScene& result,
                    const CommonRoadEvaluation& ev) {
  json agents = json::array();
  for (const AgentEvaluation& a : ev.agents)
    agents.push_back({{"name", a.name},
                      {"obstacle_id", a.obstacle_id},
                      {"type", a.type},
                      {"knots", a.knots},
                      {"compared_s", a.compared_s},
                      {"plan", errorsJson(a.plan)},
                      {"constant_velocity", errorsJson(a.constant_velocity)},
                      {"off_road_fraction", a.off_road_fraction},
                      {"recorded_off_road_fraction", a.recorded_off_road_fraction}});
  json skipped = json::array();
  for (const auto& [name, why] : ev.not_compared) skipped.push_back({{"name", name}, {"reason", why}});
  int new_overlaps = 0;
  for (const Overlap& o : ev.planned_overlaps) new_overlaps += !o.recorded_too;
  return {{"scenario", s.benchmark_id},
          {"file", s.source},
          {"version", s.version},
          {"result", flags.result},
          {"scene",
           {{"lanelets", s.lanelets.size()},
            {"dynamic_obstacles", s.dynamic_obstacles.size()},
            {"static_obstacles", s.static_obstacles.size()},
            {"planning_problems", s.planning_problems.size()}}},
          {"t0", ev.t0},
          {"t0_from", ev.t0_from},
          {"result_dt", result.dt},
          {"recording_dt", s.dt},
          {"horizons_s", ev.horizons},
          {"agents", agents},
          {"not_compared", skipped},
          {"mean", {{"agents", ev.agents.size()},
                    {"plan", errorsJson(ev.mean_plan)},
                    {"constant_velocity", errorsJson(ev.mean_constant_velocity)}}},
          {"overlaps",
           {{"planned", overlapsJson(ev.planned_overlaps, true)},
            {"recorded", overlapsJson(ev.recorded_overlaps, false)},
            {"new", new_overlaps},
            {"unsized", ev.unsized}}},
          {"off_road",
           {{"planned_knots", ev.planned_knots},
            {"planned_off_road", ev.planned_off_road},
            {"planned_fraction", fraction(ev.planned_off_road, ev.planned_knots)},
            {"recorded_knots", ev.recorded_knots},
            {"recorded_off_road", ev.recorded_off_road},
            {"recorded_fraction", fraction(ev.recorded_off_road, ev.recorded_knots)}}},
          {"warnings", ev.warnings}};
}

std::string cell(const std::optional<double>& v) {
  if (!v) return "-";
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << *v;
  return out.str();
}

std::string seconds(double h) {
  std::ostringstream out;
  out << h << "s";
  return out.str();
}

std::string percent(double f) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << 100 * f << " %";
  return out.str();
}

void printTable(const CommonRoadScenario& s, const EvaluateFlags& flags, const PlannedScene& result,
                const CommonRoadEvaluation& ev) {
  std::cout << s.benchmark_id << " (" << s.version << ", " << s.lanelets.size()
            << (s.lanelets.size() == 1 ? " lanelet, " : " lanelets, ")
            << s.dynamic_obstacles.size() << " dynamic and " << s.static_obstacles.size() << " static obstacles, "
            << s.planning_problems.size() << " planning problem" << (s.planning_problems.size() == 1 ? "" : "s")
            << "): " << flags.result << "\n";
  std::cout << "knot 0 at step t0 = " << ev.t0 << " (" << ev.t0_from << "), result dt " << result.dt
            << " s, recording dt " << s.dt << " s; errors in m\n";
  std::size_t width = 6;
  for (const AgentEvaluation& a : ev.agents) width = std::max(width, a.name.size());
  std::cout << "  " << std::left << std::setw(width + 7) << "agent" << std::right;
  for (double h : ev.horizons) std::cout << std::setw(9) << ("ADE " + seconds(h));
  std::cout << std::setw(9) << "ADE all";
  for (double h : ev.horizons) std::cout << std::setw(9) << ("FDE " + seconds(h));
  std::cout << std::setw(9) << "FDE all" << std::setw(10) << "off road" << "\n";
  auto row = [&](const std::string& name, const char* kind, const DisplacementErrors& d, const std::string& off) {
    std::cout << "  " << std::left << std::setw(width + 1) << name << std::setw(6) << kind << std::right;
    for (const auto& v : d.ade) std::cout << std::setw(9) << cell(v);
    std::cout << std::setw(9) << cell(d.ade_all);
    for (const auto& v : d.fde) std::cout << std::setw(9) << cell(v);
    std::cout << std::setw(9) << cell(d.fde_all) << std::setw(10) << off << "\n";
  };
  for (const AgentEvaluation& a : ev.agents) {
    row(a.name, "plan", a.plan, percent(a.off_road_fraction));
    row("", "cv", a.constant_velocity, percent(a.recorded_off_road_fraction));
  }
  if (!ev.agents.empty()) {
    row("mean", "plan", ev.mean_plan, "");
    row("", "cv", ev.mean_constant_velocity, "");
  }
  std::cout << "(plan: the result; cv: constant velocity from the recorded state at t0; off road: of the plan's "
               "knots / of the recording)\n";
  for (const auto& [name, why] : ev.not_compared) std::cout << "not compared: " << name << ": " << why << "\n";
  int new_overlaps = 0;
  for (const Overlap& o : ev.planned_overlaps) new_overlaps += !o.recorded_too;
  std::cout << "overlaps: " << ev.planned_overlaps.size() << " planned (" << new_overlaps
            << " not in the recording), " << ev.recorded_overlaps.size() << " in the recording\n";
  for (const Overlap& o : ev.planned_overlaps)
    std::cout << "  planned " << o.a << " - " << o.b << ": from knot " << o.first_knot << ", " << o.knots
              << (o.knots == 1 ? " knot" : " knots") << (o.recorded_too ? ", recorded too" : "") << "\n";
  for (const Overlap& o : ev.recorded_overlaps)
    std::cout << "  recorded " << o.a << " - " << o.b << ": from knot " << o.first_knot << ", " << o.knots
              << (o.knots == 1 ? " knot" : " knots") << "\n";
  if (!ev.unsized.empty()) {
    std::cout << "no size known (left out of the overlaps):";
    for (const auto& n : ev.unsized) std::cout << " " << n;
    std::cout << "\n";
  }
  std::cout << "off road: " << ev.planned_off_road << " of " << ev.planned_knots << " planned knots ("
            << percent(fraction(ev.planned_off_road, ev.planned_knots)) << "), " << ev.recorded_off_road << " of "
            << ev.recorded_knots << " recorded (" << percent(fraction(ev.recorded_off_road, ev.recorded_knots))
            << ")\n";
}

}  // namespace

Command addEvaluateCommand(CLI::App& app) {
  auto* evaluate = app.add_subcommand("evaluate", "Compare a result with a recording: commonroad");
  evaluate->require_subcommand(1);
  auto* sub = evaluate->add_subcommand(
      "commonroad", "Displacement errors (ADE/FDE) of every agent named <type>_<id> against its CommonRoad "
                    "recording and a constant-velocity prediction, overlaps of the vehicles, knots off the road");
  auto flags = std::make_shared<EvaluateFlags>();
  sub->add_option("scenario", flags->scenario, "CommonRoad scenario (XML, 2018b or 2020a)")->required();
  sub->add_option("result", flags->result, "Result JSON of pilqr solve (docs/result-format.md)")->required();
  sub->add_option("-o,--output", flags->output, "Write the evaluation as JSON to this file");
  sub->add_option("--t0", flags->t0,
                  "Recording step of the result's knot 0 (default: the result's commonroad.t0, else 0; an error when "
                  "the two disagree)")
      ->check(flag_checks::integerAtLeast(0));
  sub->add_option("--horizons", flags->horizons, "Horizons of ADE and FDE in s, comma-separated (default 1,2,3)")
      ->delimiter(',')
      ->check(flag_checks::positiveNumber());
  sub->add_flag("-q,--quiet", flags->quiet, "Print nothing but errors and warnings");
  return [flags]() {
    OutputPaths().input(flags->scenario).input(flags->result).file("-o", flags->output, OutputPaths::Stdout::kRefused, "the evaluation JSON").check();
    const CommonRoadScenario scenario = readCommonRoadFile(flags->scenario);
    for (const std::string& w : scenario.warnings) std::cerr << "warning: " << w << "\n";
    const PlannedScene result = readPlannedScene(flags->result);
    EvaluationOptions options;
    if (flags->t0 >= 0) options.t0 = static_cast<int>(flags->t0);
    options.horizons = flags->horizons;
    const CommonRoadEvaluation ev = evaluateAgainstRecording(scenario, result, options);
    for (const std::string& w : ev.warnings) std::cerr << "warning: " << w << "\n";
    if (!flags->output.empty()) writeFileAtomically(flags->output, evaluationJson(scenario, *flags, result, ev).dump(1) + "\n");
    if (!flags->quiet) printTable(scenario, *flags, result, ev);
    return kExitOk;
  };
}

}  // namespace pilqr::cli
