// SPDX-License-Identifier: BSD-3-Clause
// Packs results and runs into the viewer template (docs/viewer.md): arrays as
// base64 float32, thinned/decimated under a size cap, plus what the page
// cannot compute cheaply itself (closest approach, costs so far).
#include "pilqr/viewer/viewer_page.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pilqr/core/data_directory.hpp"
#include "pilqr/io/constraint_entries.hpp"
#include "pilqr/io/input_error.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/game/objective.hpp"

namespace pilqr {
namespace {

using nlohmann::json;
constexpr const char* kPlaceholder = "__PILQR_DATA__";

std::string base64(const std::vector<float>& values) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* bytes = reinterpret_cast<const unsigned char*>(values.data());
  const size_t n = values.size() * sizeof(float);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    const uint32_t b = (uint32_t(bytes[i]) << 16) | (i + 1 < n ? uint32_t(bytes[i + 1]) << 8 : 0u) |
                       (i + 2 < n ? uint32_t(bytes[i + 2]) : 0u);
    out += table[(b >> 18) & 63];
    out += table[(b >> 12) & 63];
    out += i + 1 < n ? table[(b >> 6) & 63] : '=';
    out += i + 2 < n ? table[b & 63] : '=';
  }
  return out;
}

// Rows of numbers: [[...], ...], every row `width` wide (width < 0: taken from the first row).
std::vector<std::vector<double>> readRows(const json& doc, const std::string& field, const std::string& source,
                                          int width = -1) {
  if (!doc.is_array()) throw InputError(source, 0, field, "must be an array of rows");
  std::vector<std::vector<double>> rows;
  for (size_t k = 0; k < doc.size(); ++k) {
    const json& row = doc[k];
    const std::string at = field + "[" + std::to_string(k) + "]";
    if (!row.is_array()) throw InputError(source, 0, at, "must be an array of numbers");
    if (width < 0) width = static_cast<int>(row.size());
    if (static_cast<int>(row.size()) != width)
      throw InputError(source, 0, at, "row has " + std::to_string(row.size()) + " entries, expected " +
                                          std::to_string(width));
    std::vector<double> r;
    for (size_t c = 0; c < row.size(); ++c) {
      if (!row[c].is_number())
        throw InputError(source, 0, at + "[" + std::to_string(c) + "]", "must be a number, got " + row[c].dump());
      r.push_back(row[c].get<double>());
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

double jsonNumber(const json& doc, const char* key, const std::string& source, double fallback = NAN) {
  if (!doc.contains(key) || doc[key].is_null()) return fallback;
  if (!doc[key].is_number()) throw InputError(source, 0, key, "must be a number, got " + doc[key].dump());
  return doc[key].get<double>();
}

int positionDim(const std::string& dynamics) { return dynamics == "quadrotor6d" ? 3 : 2; }

struct AgentData {
  std::string name, dynamics;
  std::vector<std::vector<double>> states, controls;
  double cost = NAN;
};

// One listed equilibrium of a `pilqr solve --equilibria` result: its agents in the layer's order.
struct Alternative {
  json meta;  // index, potential, status, certified, max_gap, origin, says
  std::vector<AgentData> agents;
};

struct Layer {
  std::string label, source;
  bool run = false;
  std::vector<Alternative> alternatives;
  int selected = -1;  // the alternative the result's top level is
  json meta;  // status, solver, iterations, potential, nash, ... as written in the file
  double dt = 0.1, step_dt = 0.1;  // plan dt; time between rows of `states`
  std::vector<AgentData> agents;
  json plans = json::array();  // runs: [{time, status, iterations, states: [[rows] per agent]}]
  // Runs: every replan that used a fallback plan, [{time, fallback, status}] (never decimated).
  json fallbacks = json::array();
};

// The `equilibria` list (docs/result-format.md), each entry's agents matched to the layer's by name.
void readAlternatives(const json& doc, Layer& layer) {
  const json& list = doc["equilibria"];
  if (!list.is_array()) throw InputError(layer.source, 0, "equilibria", "must be an array");
  for (size_t e = 0; e < list.size(); ++e) {
    const json& entry = list[e];
    const std::string at = "equilibria[" + std::to_string(e) + "]";
    if (!entry.is_object() || !entry.contains("agents") || !entry["agents"].is_array())
      throw InputError(layer.source, 0, at + ".agents", "must be an array of agents");
    Alternative alternative;
    alternative.meta = {{"index", e}};
    for (const char* key : {"potential", "status", "certified", "max_gap", "origin", "min_distance"})
      if (entry.contains(key)) alternative.meta[key] = entry[key];
    json says = json::array();
    if (entry.contains("topology") && entry["topology"].is_array())
      for (const json& pair : entry["topology"])
        if (pair.is_object() && pair.contains("says") && pair["says"].is_string()) says.push_back(pair["says"]);
    alternative.meta["says"] = says;
    alternative.agents.resize(layer.agents.size());
    std::vector<bool> seen(layer.agents.size(), false);
    for (size_t i = 0; i < entry["agents"].size(); ++i) {
      const json& a = entry["agents"][i];
      const std::string where = at + ".agents[" + std::to_string(i) + "]";
      if (!a.is_object() || !a.contains("name") || !a["name"].is_string())
        throw InputError(layer.source, 0, where + ".name", "must be a string");
      size_t slot = layer.agents.size();
      for (size_t j = 0; j < layer.agents.size(); ++j)
        if (layer.agents[j].name == a["name"].get<std::string>()) slot = j;
      if (slot == layer.agents.size() || seen[slot])
        throw InputError(layer.source, 0, where + ".name", "names no agent of the result (or one twice)");
      seen[slot] = true;
      AgentData agent = layer.agents[slot];
      if (!a.contains("states")) throw InputError(layer.source, 0, where + ".states", "is missing");
      agent.states = readRows(a["states"], where + ".states", layer.source,
                              static_cast<int>(layer.agents[slot].states[0].size()));
      if (agent.states.size() != layer.agents[slot].states.size())
        throw InputError(layer.source, 0, where + ".states", "has " + std::to_string(agent.states.size()) +
                                                                " rows, the result's agents have " +
                                                                std::to_string(layer.agents[slot].states.size()));
      agent.controls.clear();
      if (a.contains("controls")) agent.controls = readRows(a["controls"], where + ".controls", layer.source);
      agent.cost = a.contains("cost") && a["cost"].is_number() ? a["cost"].get<double>() : NAN;
      alternative.agents[slot] = std::move(agent);
    }
    for (size_t j = 0; j < seen.size(); ++j)
      if (!seen[j])
        throw InputError(layer.source, 0, at + ".agents", "has no agent '" + layer.agents[j].name + "'");
    layer.alternatives.push_back(std::move(alternative));
  }
  if (doc.contains("selection") && doc["selection"].is_object() && doc["selection"].contains("selected") &&
      doc["selection"]["selected"].is_number_integer())
    layer.selected = doc["selection"]["selected"].get<int>();
}

Layer readLayer(const ViewerLayerInput& in) {
  Layer layer;
  layer.source = in.source.empty() ? std::string("<input>") : in.source;
  json doc;
  try {
    doc = json::parse(in.json_text);
  } catch (const json::parse_error& e) {
    throw InputError(layer.source, 0, "", std::string("not valid JSON: ") + e.what());
  }
  if (!doc.is_object()) throw InputError(layer.source, 0, "", "must be a result or RUN.json object");
  layer.run = doc.value("mode", "") == "mpc";
  layer.dt = jsonNumber(doc, "dt", layer.source, 0.1);
  layer.step_dt = layer.run ? jsonNumber(doc, "plant_dt", layer.source, layer.dt) : layer.dt;
  if (!(layer.dt > 0) || !(layer.step_dt > 0)) throw InputError(layer.source, 0, "dt", "must be > 0");
  if (!doc.contains("agents") || !doc["agents"].is_array() || doc["agents"].empty())
    throw InputError(layer.source, 0, "agents", "must be a non-empty array");
  for (size_t i = 0; i < doc["agents"].size(); ++i) {
    const json& a = doc["agents"][i];
    const std::string at = "agents[" + std::to_string(i) + "]";
    if (!a.is_object() || !a.contains("name") || !a["name"].is_string())
      throw InputError(layer.source, 0, at + ".name", "must be a string");
    AgentData agent;
    agent.name = a["name"].get<std::string>();
    agent.dynamics = a.value("dynamics", "");
    if (!a.contains("states")) throw InputError(layer.source, 0, at + ".states", "is missing");
    agent.states = readRows(a["states"], at + ".states", layer.source);
    if (agent.states.empty() || static_cast<int>(agent.states[0].size()) < positionDim(agent.dynamics))
      throw InputError(layer.source, 0, at + ".states", "needs at least one row with the position entries");
    if (a.contains("controls")) agent.controls = readRows(a["controls"], at + ".controls", layer.source);
    if (a.contains("cost") && a["cost"].is_number()) agent.cost = a["cost"].get<double>();
    if (!layer.agents.empty() && agent.states.size() != layer.agents[0].states.size())
      throw InputError(layer.source, 0, at + ".states", "has " + std::to_string(agent.states.size()) +
                                                          " rows, agents[0] has " +
                                                          std::to_string(layer.agents[0].states.size()));
    layer.agents.push_back(std::move(agent));
  }
  for (const char* key : {"scenario", "solver", "status", "iterations", "solve_time_ms", "potential", "min_distance",
                          "nash", "equilibrium", "warm_start", "symmetrized", "failed_steps", "reached_goal",
                          "plan_horizon", "steps", "constraints", "stationarity", "fallbacks", "time_budget_steps",
                          "time_budget_ms", "plant_dt"})
    if (doc.contains(key)) layer.meta[key] = doc[key];
  if (layer.run && doc.contains("plans") && doc["plans"].is_array()) {
    for (size_t p = 0; p < doc["plans"].size(); ++p) {
      const json& plan = doc["plans"][p];
      const std::string at = "plans[" + std::to_string(p) + "]";
      json out = {{"time", jsonNumber(plan, "time", layer.source, 0.0)},
                  {"status", plan.value("status", "")},
                  {"iterations", plan.value("iterations", 0)}};
      const bool has_fallback = plan.contains("fallback") && plan["fallback"].is_string();
      const std::string fallback = has_fallback ? plan["fallback"].get<std::string>() : "none";
      if (fallback != "none")
        layer.fallbacks.push_back({{"time", out["time"]}, {"fallback", fallback}, {"status", out["status"]}});
      json per_agent = json::array();
      for (size_t i = 0; i < plan.value("agents", json::array()).size(); ++i)
        per_agent.push_back(readRows(plan["agents"][i]["states"], at + ".agents[" + std::to_string(i) + "].states",
                                     layer.source));
      out["states"] = per_agent;
      layer.plans.push_back(out);
    }
  }
  if (!layer.run && doc.contains("equilibria")) readAlternatives(doc, layer);
  layer.label = in.label;
  if (layer.label.empty())
    layer.label = doc.value("scenario", std::string("result")) + " · " +
                  (layer.run ? std::string("closed loop") : doc.value("solver", std::string("solve")));
  return layer;
}

// The scenario as the page needs it: per agent its goal position, the watched
// pairs with their d_prox, the `constraints` entries (pilqr/io/constraint_entries.hpp:
// as loaded, so a wall's normal is already a unit vector and "all" is spelled
// out; the page draws their "geometry", viewer/src/constraints2d.js).
struct ScenarioInfo {
  bool present = false;
  Game game;
  json page;
};

ScenarioInfo readScenario(const std::string& path) {
  ScenarioInfo info;
  if (path.empty()) return info;
  info.present = true;
  info.game = loadScenarioFile(path);
  json agents = json::array();
  for (const auto& a : info.game.agents) {
    const int dim = positionDim(a.dynamics_name);
    std::vector<double> goal(a.tracking.goal.data(), a.tracking.goal.data() + dim);
    agents.push_back({{"name", a.name}, {"dynamics", a.dynamics_name}, {"goal", goal}});
  }
  json pairs = json::array();
  for (const auto& c : info.game.couplings)
    pairs.push_back({{"a", info.game.agents[c.first].name},
                     {"b", info.game.agents[c.second].name},
                     {"d_prox", c.reach()},
                     {"dim", c.dim}});
  info.page = {{"name", info.game.name}, {"dt", info.game.dt}, {"agents", agents}, {"pairs", pairs},
               {"constraints", json::parse(constraintEntriesJson(info.game))}};
  return info;
}

int layerAgentIndex(const Layer& layer, const std::string& name) {
  for (size_t i = 0; i < layer.agents.size(); ++i)
    if (layer.agents[i].name == name) return static_cast<int>(i);
  return -1;
}

// Closest approach over the watched pairs (the scenario's, else all pairs):
// a result's over steps 0..K-1 (as its min_distance), a run's over all.
json layerClosestApproach(const Layer& layer, const ScenarioInfo& scenario) {
  struct Pair { int i, j, dim; };
  std::vector<Pair> pairs;
  if (scenario.present) {
    for (const auto& c : scenario.game.couplings) {
      const int i = layerAgentIndex(layer, scenario.game.agents[c.first].name);
      const int j = layerAgentIndex(layer, scenario.game.agents[c.second].name);
      if (i >= 0 && j >= 0) pairs.push_back({i, j, c.dim});
    }
  } else {
    for (size_t i = 0; i < layer.agents.size(); ++i)
      for (size_t j = i + 1; j < layer.agents.size(); ++j)
        pairs.push_back({int(i), int(j), std::min(positionDim(layer.agents[i].dynamics),
                                                  positionDim(layer.agents[j].dynamics))});
  }
  const size_t rows = layer.agents[0].states.size();
  const size_t last = layer.run || rows < 2 ? rows : rows - 1;
  double best = std::numeric_limits<double>::infinity();
  int bi = -1, bj = -1;
  size_t bk = 0;
  for (const Pair& p : pairs)
    for (size_t k = 0; k < last; ++k) {
      double sq = 0.0;
      for (int a = 0; a < p.dim; ++a) {
        const double d = layer.agents[p.i].states[k][a] - layer.agents[p.j].states[k][a];
        sq += d * d;
      }
      if (sq < best) best = sq, bi = p.i, bj = p.j, bk = k;
    }
  if (bi < 0) return nullptr;
  return {{"distance", std::sqrt(best)}, {"a", bi}, {"b", bj}, {"time", double(bk) * layer.step_dt}};
}

// J_i accumulated over the steps (the file's own cost at the end), for a
// result whose agents are the scenario's: the stage cost of step k counts from t_{k+1}.
std::vector<std::vector<double>> costsSoFar(const Layer& layer, const ScenarioInfo& scenario) {
  const Game& game = scenario.game;
  if (!scenario.present || layer.run || static_cast<int>(layer.agents.size()) != game.agentCount()) return {};
  std::vector<int> order;
  for (const auto& a : game.agents) order.push_back(layerAgentIndex(layer, a.name));
  const size_t rows = layer.agents[0].states.size();
  for (int i = 0; i < game.agentCount(); ++i) {
    const AgentData& a = layer.agents[order[i] < 0 ? 0 : order[i]];
    if (order[i] < 0 || a.states[0].size() != size_t(game.agents[i].x0.size()) || a.controls.size() + 1 != rows ||
        (!a.controls.empty() && a.controls[0].size() != size_t(game.agents[i].tracking.u_ref.size())))
      return {};
  }
  std::vector<Vector> x(rows, Vector(game.stateDim())), u(rows - 1, Vector(game.controlDim()));
  for (int i = 0; i < game.agentCount(); ++i) {
    const AgentData& a = layer.agents[order[i]];
    for (size_t k = 0; k < rows; ++k)
      for (size_t c = 0; c < a.states[k].size(); ++c) x[k](game.stateOffset(i) + int(c)) = a.states[k][c];
    for (size_t k = 0; k + 1 < rows; ++k)
      for (size_t c = 0; c < a.controls[k].size(); ++c) u[k](game.controlOffset(i) + int(c)) = a.controls[k][c];
  }
  std::vector<std::vector<double>> out(layer.agents.size());
  for (int i = 0; i < game.agentCount(); ++i) {
    const ObjectiveEvaluator cost(game, Objective::agentCost(game, i));
    std::vector<double>& so_far = out[order[i]];
    double total = 0.0;
    so_far.push_back(0.0);
    for (size_t k = 0; k + 1 < rows; ++k) {
      total += cost.stage(static_cast<int>(k), x[k], u[k]);
      so_far.push_back(total);
    }
    so_far.back() += cost.terminal(x.back());
  }
  return out;
}

std::vector<float> flatten(const std::vector<std::vector<double>>& rows, size_t stride) {
  std::vector<float> out;
  for (size_t k = 0; k < rows.size(); k += stride) out.insert(out.end(), rows[k].begin(), rows[k].end());
  if (stride > 1 && (rows.size() - 1) % stride != 0) out.insert(out.end(), rows.back().begin(), rows.back().end());
  return out;
}

size_t base64Bytes(size_t floats) { return (floats * 4 + 2) / 3 * 4; }

json packLayer(const Layer& layer, const ScenarioInfo& scenario, size_t budget_bytes) {
  const size_t rows = layer.agents[0].states.size();
  size_t per_row = 1;  // time
  for (const auto& a : layer.agents) per_row += a.states[0].size() + (a.controls.empty() ? 0 : a.controls[0].size()) + 1;
  per_row *= 1 + layer.alternatives.size();  // every listed equilibrium's rows too
  size_t plan_bytes = 0;
  for (const auto& p : layer.plans)
    for (const auto& s : p["states"]) plan_bytes += base64Bytes(s.size() * (s.empty() ? 0 : s[0].size()));
  // Plans take at most half of the budget (every m-th kept); the states the rest.
  size_t plan_stride = 1;
  if (plan_bytes > budget_bytes / 2) plan_stride = (plan_bytes + budget_bytes / 2 - 1) / (budget_bytes / 2);
  const size_t state_budget = budget_bytes - std::min(plan_bytes / plan_stride, budget_bytes / 2);
  size_t stride = 1;
  while (base64Bytes(per_row * ((rows + stride - 1) / stride + 1)) > state_budget && stride < rows) ++stride;

  std::vector<double> times;
  for (size_t k = 0; k < rows; k += stride) times.push_back(double(k) * layer.step_dt);
  if (stride > 1 && (rows - 1) % stride != 0) times.push_back(double(rows - 1) * layer.step_dt);
  const auto so_far = costsSoFar(layer, scenario);
  json agents = json::array();
  for (size_t i = 0; i < layer.agents.size(); ++i) {
    const AgentData& a = layer.agents[i];
    auto controls = a.controls;
    if (!controls.empty()) controls.push_back(controls.back());  // row K: the last control holds
    json out = {{"name", a.name}, {"dynamics", a.dynamics}, {"nx", a.states[0].size()},
                {"nu", a.controls.empty() ? 0 : a.controls[0].size()}, {"states", base64(flatten(a.states, stride))},
                {"cost", std::isfinite(a.cost) ? json(a.cost) : json(nullptr)}};
    if (!controls.empty() && controls.size() == rows) out["controls"] = base64(flatten(controls, stride));
    if (!so_far.empty()) {
      std::vector<std::vector<double>> column;
      for (double c : so_far[i]) column.push_back({c});
      out["cost_so_far"] = base64(flatten(column, stride));
    }
    agents.push_back(out);
  }
  json plans = json::array();
  for (size_t p = 0; p < layer.plans.size(); p += plan_stride) {
    const json& plan = layer.plans[p];
    json states = json::array();
    for (const auto& s : plan["states"]) states.push_back(base64(flatten(s.get<std::vector<std::vector<double>>>(), 1)));
    plans.push_back({{"time", plan["time"]}, {"status", plan["status"]}, {"iterations", plan["iterations"]},
                     {"states", states}});
  }
  // The listed equilibria: each one's states and controls as the layer's, its closest approach and meta.
  json alternatives = json::array();
  for (const Alternative& alternative : layer.alternatives) {
    Layer view = layer;
    view.agents = alternative.agents;
    json states = json::array(), controls = json::array(), costs = json::array();
    for (const AgentData& a : alternative.agents) {
      states.push_back(base64(flatten(a.states, stride)));
      auto c = a.controls;
      if (!c.empty()) c.push_back(c.back());
      controls.push_back(!c.empty() && c.size() == rows ? json(base64(flatten(c, stride))) : json(nullptr));
      costs.push_back(std::isfinite(a.cost) ? json(a.cost) : json(nullptr));
    }
    alternatives.push_back({{"meta", alternative.meta},
                            {"states", states},
                            {"controls", controls},
                            {"costs", costs},
                            {"closest", layerClosestApproach(view, scenario)}});
  }
  return {{"label", layer.label},
          {"kind", layer.run ? "run" : "result"},
          {"equilibria", alternatives},
          {"selected", layer.selected},
          {"meta", layer.meta},
          {"dt", layer.dt},
          {"times", base64(std::vector<float>(times.begin(), times.end()))},
          {"rows", times.size()},
          {"agents", agents},
          {"plans", plans},
          {"fallbacks", layer.fallbacks},
          {"closest", layerClosestApproach(layer, scenario)},
          {"decimation", {{"stride", stride}, {"plan_stride", plan_stride}, {"source_rows", rows},
                          {"source_plans", layer.plans.size()}}}};
}

std::string readTemplateText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

std::string renderViewerPage(const std::string& template_html, const std::vector<ViewerLayerInput>& inputs,
                             const ViewerPageOptions& options) {
  if (inputs.empty()) throw std::invalid_argument("the viewer needs at least one result or RUN.json");
  if (!(options.max_data_megabytes > 0)) throw std::invalid_argument("max data size: must be > 0 MB");
  const ScenarioInfo scenario = readScenario(options.scenario_path);
  std::vector<Layer> layers;
  for (const auto& in : inputs) layers.push_back(readLayer(in));
  const size_t budget = static_cast<size_t>(options.max_data_megabytes * 1e6 / double(layers.size()));
  json page = {{"format", 1}, {"max_data_bytes", size_t(options.max_data_megabytes * 1e6)},
               {"scenario", scenario.present ? scenario.page : json(nullptr)}, {"layers", json::array()}};
  for (const auto& layer : layers) page["layers"].push_back(packLayer(layer, scenario, budget));
  // "</" would end the script element that holds the data.
  std::string data = page.dump();
  for (size_t at = data.find("</"); at != std::string::npos; at = data.find("</", at + 3)) data.replace(at, 2, "<\\/");
  const size_t at = template_html.find(kPlaceholder);
  if (at == std::string::npos) throw std::runtime_error("the viewer template has no data placeholder");
  std::string html = template_html;
  html.replace(at, std::strlen(kPlaceholder), data);
  return html;
}

std::string findViewerTemplate() {
  namespace fs = std::filesystem;
  std::error_code ec;
  // An explicit path is the only one looked at.
  if (const char* env = std::getenv("PILQR_VIEWER_TEMPLATE"))
    return fs::is_regular_file(env, ec) ? std::string(env) : std::string();
  // The build tree's or the installed data directory (core/data_directory.hpp).
  for (const auto& dir : dataDirectoryCandidates())
    if (fs::is_regular_file(dir / "viewer/template.html", ec)) return (dir / "viewer/template.html").string();
  return {};
}

std::string viewerTemplateProblem() {
  if (!findViewerTemplate().empty()) return {};
  if (const char* env = std::getenv("PILQR_VIEWER_TEMPLATE"))
    return std::string("PILQR_VIEWER_TEMPLATE: no such file '") + env + "'";
  return "the viewer was not built (npm or its registry was unreachable at build time): "
         "rebuild with npm reachable, or set PILQR_VIEWER_TEMPLATE to a built template.html";
}

std::string buildViewerPage(const std::vector<ViewerLayerInput>& layers, const ViewerPageOptions& options) {
  const std::string problem = viewerTemplateProblem();
  if (!problem.empty()) throw std::runtime_error(problem);
  return renderViewerPage(readTemplateText(findViewerTemplate()), layers, options);
}

}  // namespace pilqr
