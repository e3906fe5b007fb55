// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/io/run_json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <nlohmann/json.hpp>

#include "constraint_json.hpp"
#include "json_rows.hpp"
#include "scene_origin_fields.hpp"

namespace pilqr {
namespace {

using nlohmann::json;

using json_rows::rows;

using json_rows::finiteOrNull;

// Each agent's entry of a per-agent list, by name. A report that observed nothing (a run built by hand) has no
// peaks: null, not a read past the end.
json perAgent(const Game& game, const std::vector<double>& values) {
  json out = json::object();
  for (int i = 0; i < game.agentCount(); ++i)
    out[game.agents[i].name] = static_cast<std::size_t>(i) < values.size() ? json(values[i]) : json(nullptr);
  return out;
}

json plantBlock(const Game& game, const PlantReport& r) {
  json worst = nullptr;
  if (!r.worst.type.empty()) {
    json agents = json::array();
    for (int a : r.worst.agents) agents.push_back(game.agents[a].name);
    worst = {{"type", r.worst.type}, {"agents", agents}, {"step", r.worst.step}, {"violation", r.worst.violation}};
  }
  return {{"violated", r.violated()},
          {"steps", r.steps},
          {"collisions", r.collisions},
          {"min_swept_distance", finiteOrNull(r.min_swept_distance)},
          {"min_knot_distance", finiteOrNull(r.min_knot_distance)},
          {"max_violation", r.max_violation},
          {"violations", r.violations},
          {"tolerance", r.tolerance},
          {"worst", worst},
          {"peak_acceleration", perAgent(game, r.peak_acceleration)},
          {"peak_longitudinal_acceleration", perAgent(game, r.peak_longitudinal_acceleration)},
          {"peak_lateral_acceleration", perAgent(game, r.peak_lateral_acceleration)}};
}

}  // namespace

std::string plantReportJson(const Game& game, const PlantReport& report) { return plantBlock(game, report).dump(); }

SolveTimeSummary summarizeSolveTimes(const std::vector<double>& times_ms) {
  SolveTimeSummary s;
  if (times_ms.empty()) return s;
  std::vector<double> t = times_ms;
  std::sort(t.begin(), t.end());
  s.median = t.size() % 2 ? t[t.size() / 2] : 0.5 * (t[t.size() / 2 - 1] + t[t.size() / 2]);
  // Nearest-rank percentile: the smallest time with 99% of the replans at or below it.
  const size_t rank = static_cast<size_t>(std::ceil(0.99 * static_cast<double>(t.size())));
  s.p99 = t[std::max<size_t>(rank, 1) - 1];
  const size_t rank90 = static_cast<size_t>(std::ceil(0.90 * static_cast<double>(t.size())));
  s.p90 = t[std::max<size_t>(rank90, 1) - 1];
  s.max = t.back();
  return s;
}

std::string runToJson(const Game& game, const MpcRun& run) {
  json doc;
  doc["scenario"] = game.name;
  doc["mode"] = "mpc";
  doc["dt"] = run.dt;
  doc["plant_dt"] = run.plant_dt;
  doc["plan_horizon"] = run.plan_horizon;
  doc["steps"] = run.steps;
  // Where an imported scene came from, as a solve's result has it (docs/commonroad.md, "The scene's origin").
  if (game.origin) doc["commonroad"] = scene_origin_fields::toJson(*game.origin);
  json agents = json::array();
  for (int i = 0; i < game.agentCount(); ++i) {
    const auto& a = game.agents[i];
    agents.push_back({{"name", a.name},
                      {"dynamics", a.dynamics_name},
                      {"states", rows(run.states, game.stateOffset(i), a.dynamics->stateDim())},
                      {"controls", rows(run.controls, game.controlOffset(i), a.dynamics->controlDim())}});
  }
  doc["agents"] = std::move(agents);
  const auto planJson = [&](const MpcPlan& p) {
    json plan_agents = json::array();
    for (int i = 0; i < game.agentCount(); ++i)
      plan_agents.push_back({{"name", game.agents[i].name},
                             {"states", rows(p.states, game.stateOffset(i), game.agents[i].dynamics->stateDim())}});
    json plan = {{"step", p.step},
                 {"time", p.time},
                 {"status", std::string(statusName(p.status))},
                 {"iterations", p.iterations},
                 {"solve_time_ms", p.solve_time_ms},
                 {"cpu_time_ms", p.cpu_time_ms},
                 {"fallback", std::string(fallbackName(p.fallback))},
                 {"components", p.components},
                 {"largest_component", p.largest_component},
                 {"agents", std::move(plan_agents)}};
    if (run.topology_switches >= 0) {
      plan["switched_pairs"] = p.switched_pairs;
      plan["alternative"] = p.alternative;
    }
    return plan;
  };
  json plans = json::array();
  for (const auto& p : run.plans) plans.push_back(planJson(p));
  doc["plans"] = std::move(plans);
  // Each replan's budget (null: none), and the plan made at rest before the first step (null: none).
  doc["time_budget_ms"] = run.time_budget > 0.0 ? json(1000.0 * run.time_budget) : json(nullptr);
  doc["initial_plan"] = run.initial_plan ? planJson(*run.initial_plan) : json(nullptr);
  doc["noise"] = {{"std", run.noise}, {"model", noiseModelName(run.noise_model)}};  // the plant's, per plant step
  doc["constraint_backoff"] = run.constraint_backoff;  // m: how much tighter the hard constraints were planned
  const SolveTimeSummary t = summarizeSolveTimes(run.solve_times_ms);
  doc["solve_time_ms"] = {{"median", t.median}, {"p90", t.p90}, {"p99", t.p99}, {"max", t.max}};
  doc["fallbacks"] = {{"none", run.fallbacks[0]}, {"previous_plan", run.fallbacks[1]}, {"braking", run.fallbacks[2]}};
  // The executed motion against the scenario (docs/mpc.md, "The plant report").
  doc["plant"] = plantBlock(game, run.plant);
  // The real-time budget: replans slower than the period, and the partitions (docs/mpc.md).
  doc["over_budget_steps"] = run.over_budget_steps;
  doc["components"] = {
      {"max", run.components.empty() ? 0 : *std::max_element(run.components.begin(), run.components.end())},
      {"largest", run.largest_components.empty()
                      ? 0 : *std::max_element(run.largest_components.begin(), run.largest_components.end())},
      {"rebuilt", std::accumulate(run.rebuilt_components.begin(), run.rebuilt_components.end(), 0)}};
  doc["failed_steps"] = run.failed_steps;
  doc["time_budget_steps"] = run.time_budget_steps;
  // Topology tracking (docs/equilibria.md): plans whose passing order or side flipped.
  if (run.topology_switches >= 0)
    doc["topology"] = {{"switches", run.topology_switches},
                       {"switch_steps", run.switch_steps},
                       {"alternative_plans", run.alternative_plans},
                       {"alternatives", run.topology_alternatives},
                       {"switch_margin", run.switch_margin}};
  // Replans that came back constraint_violation (the shifted plan was kept).
  if (game.constrained()) doc["infeasible_steps"] = run.infeasible_steps;
  // The constraints themselves, as the result JSON's block has them (fields and geometry, for drawing).
  if (!game.constraints.empty()) doc["constraints"] = {{"entries", constraint_json::entries(game)}};
  doc["min_distance"] = std::isfinite(run.min_distance) ? json(run.min_distance) : json(nullptr);
  json reached = json::object();
  for (int i = 0; i < game.agentCount(); ++i) reached[game.agents[i].name] = static_cast<bool>(run.reached_goal[i]);
  doc["reached_goal"] = std::move(reached);
  if (!run.estimate_labels.empty()) {
    // Online estimation (docs/inverse.md): per replan the estimate after it; the refits' time.
    json estimation;
    estimation["parameters"] = run.estimate_labels;
    json truth = nullptr;
    if (run.estimate_truth.size() > 0) truth = std::vector<double>(run.estimate_truth.data(), run.estimate_truth.data() + run.estimate_truth.size());
    estimation["truth"] = truth;
    estimation["window"] = run.estimate_window;
    json prior = nullptr;
    if (const auto& p = run.estimate_prior) {
      json widths = json::array();  // null: no prior on that entry (an infinite width)
      for (double w : p->width) widths.push_back(std::isfinite(w) ? json(w) : json(nullptr));
      prior = {{"mean", p->mean == OnlinePriorMean::kScenario ? "scenario" : "previous"},
               {"width", std::move(widths)},
               {"noise", p->noise}};
    }
    estimation["prior"] = std::move(prior);
    json estimates = json::array();
    for (const auto& e : run.estimates) estimates.push_back(std::vector<double>(e.data(), e.data() + e.size()));
    estimation["final"] = run.estimates.empty() ? json(nullptr) : estimates.back();
    estimation["estimates"] = std::move(estimates);
    std::vector<double> times;
    for (std::size_t k = 0; k < run.estimation_times_ms.size(); ++k)
      if (run.estimation_ran[k]) times.push_back(run.estimation_times_ms[k]);
    const SolveTimeSummary et = summarizeSolveTimes(times);
    estimation["refits"] = times.size();
    estimation["time_ms"] = {{"median", et.median}, {"p99", et.p99}, {"max", et.max}};
    doc["estimation"] = std::move(estimation);
  }
  return doc.dump(1) + "\n";
}

std::string waypointCsvRow(const Game& game, const Waypoint& w) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, "%.4f,%s,%.6f,%.6f,%.6f,%.6f", w.time, game.agents[w.agent].name.c_str(), w.x,
                w.y, w.z, w.yaw);
  return buffer;
}

}  // namespace pilqr
