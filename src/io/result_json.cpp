// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/io/result_json.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "constraint_json.hpp"
#include "equilibria_json.hpp"
#include "json_rows.hpp"
#include "scene_origin_fields.hpp"
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <unistd.h>

#include "pilqr/io/io_error.hpp"
#include "pilqr/geometry/culled_costs.hpp"
#include "pilqr/game/objective.hpp"

namespace pilqr {
namespace {

using nlohmann::json;

using json_rows::rows;

using json_rows::finiteOrNull;

// The "constraints" block (docs/result-format.md): how the solution meets the
// bounds and hard constraints over k = 1..K, the multipliers, and the
// constraints themselves (entries: fields and geometry, for drawing). A solver
// that did not evaluate them (report.present false) leaves the figures null:
// unknown, not zero.
json constraintBlock(const Game& game, const ConstraintReport& report) {
  json by_type = json::object();
  for (const std::string& key : constraintReportTypes(game)) {
    const auto it = report.by_type.find(key);
    by_type[key] = !report.present ? json(nullptr) : finiteOrNull(it == report.by_type.end() ? 0.0 : it->second);
  }
  json worst = nullptr;
  if (!report.worst.type.empty()) {
    json names = json::array();
    for (int i : report.worst.agents)
      if (i >= 0 && i < game.agentCount()) names.push_back(game.agents[i].name);
    worst = {{"index", report.worst.index},
             {"type", report.worst.type},
             {"agents", std::move(names)},
             {"step", report.worst.step},
             {"violation", finiteOrNull(report.worst.violation)}};
    if (report.worst.entry >= 0) worst["entry"] = report.worst.entry;
  }
  json multipliers = json::array();
  for (const auto& per_step : report.multipliers) {
    json steps = json::array();
    for (const auto& values : per_step) {
      json row = json::array();
      for (double v : values) row.push_back(finiteOrNull(v));
      steps.push_back(std::move(row));
    }
    multipliers.push_back(std::move(steps));
  }
  return {{"max_violation", report.present ? finiteOrNull(report.max_violation) : json(nullptr)},
          {"tolerance", report.tolerance},
          {"by_type", std::move(by_type)},
          {"worst", std::move(worst)},
          {"multipliers", std::move(multipliers)},
          {"outer_iterations", report.outer_iterations},
          {"entries", constraint_json::entries(game)}};
}

json resultDocument(const Game& game, const SolveResult& result, const ResultJsonOptions& options) {
  const std::vector<double> costs = agentCostsCulled(game, result.trajectory);
  json doc;
  doc["scenario"] = game.name;
  doc["solver"] = options.solver;
  if (!options.equilibrium.empty()) doc["equilibrium"] = options.equilibrium;
  if (options.symmetrized) doc["symmetrized"] = true;
  if (!options.warm_start.empty()) doc["warm_start"] = options.warm_start;
  doc["status"] = std::string(statusName(result.status));
  doc["iterations"] = result.iterations;
  // iLQR's first-order measure at the returned iterate; null for a solver without one.
  doc["stationarity"] = finiteOrNull(result.stationarity);
  doc["solve_time_ms"] = result.solve_time_ms;
  doc["dt"] = game.dt;
  doc["horizon"] = game.horizon;
  doc["integrator"] = std::string(integratorName(game.integrator));
  if (game.origin) doc["commonroad"] = scene_origin_fields::toJson(*game.origin);
  // A non-potential game has no potential: null.
  doc["potential"] = checkPotential(game).is_potential ? finiteOrNull(potentialCostCulled(game, result.trajectory))
                                                       : json(nullptr);
  doc["min_distance"] = finiteOrNull(minPairDistanceCulled(game, result.trajectory.x));
  json agents = json::array();
  for (int i = 0; i < game.agentCount(); ++i) {
    const auto& a = game.agents[i];
    const int nx = a.dynamics->stateDim(), nu = a.dynamics->controlDim();
    json agent;
    agent["name"] = a.name;
    agent["dynamics"] = a.dynamics_name;
    agent["cost"] = finiteOrNull(costs[i]);
    agent["states"] = rows(result.trajectory.x, game.stateOffset(i), nx);
    agent["controls"] = rows(result.trajectory.u, game.controlOffset(i), nu);
    if (options.include_gains) {
      // Agent i's rows of K_k: u_i = u_i,k + K_i,k (x - x_k), over the joint state.
      json gains = json::array();
      for (const auto& K : result.gains) {
        json gk = json::array();
        for (int r = 0; r < nu; ++r) {
          json row = json::array();
          for (int c = 0; c < K.cols(); ++c) row.push_back(K(game.controlOffset(i) + r, c));
          gk.push_back(std::move(row));
        }
        gains.push_back(std::move(gk));
      }
      agent["gains"] = std::move(gains);
    }
    agents.push_back(std::move(agent));
  }
  doc["agents"] = std::move(agents);
  if (game.constrained()) doc["constraints"] = constraintBlock(game, result.constraints);
  if (options.nash) {
    const NashVerdict verdict = nashVerdict(game, *options.nash, options.nash_tolerance, options.nash_feedback);
    json gap = json::array(), grad = json::array(), ok = json::array();
    for (const auto& a : options.nash->agents) {
      gap.push_back(finiteOrNull(a.gap));  // null: no evidence (an abnormal best response)
      grad.push_back(finiteOrNull(a.gradient_norm));
      ok.push_back(a.best_response_ok);
    }
    doc["nash"] = {{"gap", std::move(gap)},
                   {"grad", std::move(grad)},
                   {"best_response_ok", std::move(ok)},
                   {"max_gap", finiteOrNull(verdict.max_gap)},
                   {"tolerance", verdict.tolerance},
                   {"holds", verdict.holds},
                   {"verdict", verdict.text}};
    // Under bounds or shared constraints the certificate is of a generalized Nash equilibrium.
    if (game.constrained()) doc["nash"]["generalized"] = true;
    if (options.nash_feedback) doc["nash"]["feedback"] = true;
  }
  if (options.decomposition) {
    const DecompositionStats& d = *options.decomposition;
    doc["decomposition"] = {{"components", d.components},       {"largest_component", d.largest_component},
                            {"rounds", d.rounds},               {"component_solves", d.component_solves},
                            {"merges", d.merges},               {"threads", d.threads},
                            {"joint_fallback", d.joint_fallback}, {"max_component_agents", d.max_component_agents},
                            {"gauss_seidel_components", d.gauss_seidel_components},
                            {"gauss_seidel_sweeps", d.gauss_seidel_sweeps}};
    // The largest local certificate gap over the swept components' agents.
    if (d.gauss_seidel_max_gap >= 0.0) doc["decomposition"]["gauss_seidel_max_gap"] = finiteOrNull(d.gauss_seidel_max_gap);
  }
  if (options.equilibria) {
    const EquilibriumSet& set = *options.equilibria;
    if (options.selected >= 0 && options.selected < static_cast<int>(set.equilibria.size()))
      doc["topology"] = equilibria_json::topology(game, set.equilibria[options.selected].topology);
    doc["selection"] = equilibria_json::selection(game, options.selection, options.selected);
    doc["enumeration"] = equilibria_json::enumeration(set);
    // Each entry is an ordinary result of its own (what any result reader
    // needs: scenario, dt, horizon, agents' states, controls and costs,
    // status, potential, constraints) with the enumeration's fields on top.
    ResultJsonOptions plain;
    plain.solver = options.solver;
    plain.symmetrized = options.symmetrized;
    plain.include_log = false;
    json entries = equilibria_json::equilibria(game, set);
    for (size_t e = 0; e < entries.size(); ++e) {
      json entry = resultDocument(game, set.equilibria[e].result, plain);
      entry.update(entries[e]);
      entries[e] = std::move(entry);
    }
    doc["equilibria"] = std::move(entries);
  }
  if (options.include_log) {
    json log = json::array();
    for (const auto& r : result.log)
      log.push_back({{"iteration", r.iteration},
                     {"cost", finiteOrNull(r.cost)},
                     {"regularization", r.regularization},
                     {"step_size", r.step_size},
                     {"expected_decrease", r.expected_decrease},
                     {"time_ms", r.time_ms}});
    doc["log"] = std::move(log);
  }
  return doc;
}

}  // namespace

std::string resultToJson(const Game& game, const SolveResult& result, const ResultJsonOptions& options) {
  return resultDocument(game, result, options).dump(1) + "\n";
}

void writeFileAtomically(const std::string& path, const std::string& contents) {
  // A name of its own per process, so concurrent runs never share one.
  const std::string temporary = path + ".tmp" + std::to_string(::getpid());
  auto fail = [&](int error) {
    std::remove(temporary.c_str());
    throw IoError(path, error != 0 ? std::strerror(error) : "write failed");
  };
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) fail(errno);
    out << contents;
    if (!out.flush()) fail(errno);
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) fail(errno);
}

}  // namespace pilqr
