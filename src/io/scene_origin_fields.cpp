// SPDX-License-Identifier: BSD-3-Clause
#include "scene_origin_fields.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

namespace pilqr::scene_origin_fields {
namespace {

using yaml_fields::Field;

int nonNegativeInteger(const Field& f) {
  const int v = f.asInteger();
  if (v < 0) f.fail("must be an integer >= 0");
  return v;
}

double positiveNumber(const Field& f) {
  const double v = f.asNumber();
  if (!(v > 0.0)) f.fail("must be positive");
  return v;
}

// The id after the last underscore of an agent's name (car_363 -> 363), when there is one.
std::optional<int> idInName(const std::string& name) {
  const auto at = name.rfind('_');
  if (at == std::string::npos || at + 1 == name.size()) return std::nullopt;
  const std::string digits = name.substr(at + 1);
  if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  return std::stoi(digits);
}

SceneOriginAgent parseAgent(const Field& f, const std::string& name) {
  f.requireMap();
  f.rejectUnknownKeys({"obstacle_id", "planning_problem", "type", "length", "width"});
  SceneOriginAgent a;
  a.name = name;
  if (f.has("obstacle_id")) {
    const Field id = f.child("obstacle_id");
    a.obstacle_id = nonNegativeInteger(id);
    // The evaluation finds an agent's recording by the id in its name: the two must not tell different stories.
    if (const auto named = idInName(name); named && *named != *a.obstacle_id)
      id.fail("obstacle " + std::to_string(*a.obstacle_id) + " disagrees with the id " + std::to_string(*named) +
              " in the agent's name '" + name + "'");
  }
  if (f.has("planning_problem")) a.planning_problem = nonNegativeInteger(f.child("planning_problem"));
  if (a.obstacle_id && a.planning_problem)
    f.fail("an agent is either a recorded obstacle (obstacle_id) or a planning problem's vehicle, not both");
  if (f.has("type")) a.type = f.child("type").asString();
  if (f.has("length") != f.has("width")) f.fail("length and width come together (the vehicle's rectangle)");
  if (f.has("length")) a.length = positiveNumber(f.child("length")), a.width = positiveNumber(f.child("width"));
  return a;
}

}  // namespace

SceneOrigin parse(const Field& f, const std::map<std::string, int>& agents) {
  f.requireMap();
  f.rejectUnknownKeys(
      {"benchmark_id", "file", "version", "others", "planning_problem", "t0", "t0_s", "dt", "agents"});
  SceneOrigin o;
  if (f.has("benchmark_id")) o.benchmark_id = f.child("benchmark_id").asString();
  if (f.has("file")) o.file = f.child("file").asString();
  if (f.has("version")) o.version = f.child("version").asString();
  if (f.has("others")) {
    const Field others = f.child("others");
    o.others = others.asString();
    if (o.others != "interactive" && o.others != "recorded")
      others.fail("must be 'interactive' or 'recorded', got '" + o.others + "'");
  }
  if (f.has("planning_problem")) o.planning_problem = nonNegativeInteger(f.child("planning_problem"));
  o.t0 = nonNegativeInteger(f.child("t0"));
  o.dt = positiveNumber(f.child("dt"));
  o.t0_s = o.t0 * o.dt;
  if (f.has("t0_s")) {
    const Field t0_s = f.child("t0_s");
    const double given = t0_s.asNumber();
    if (std::abs(given - o.t0_s) > 1e-9 * std::max(1.0, o.t0_s)) {
      std::ostringstream msg;
      msg << "is " << given << " s, but step t0 = " << o.t0 << " at dt = " << o.dt << " s is " << o.t0_s << " s";
      t0_s.fail(msg.str());
    }
  }
  if (f.has("agents")) {
    const Field list = f.child("agents");
    list.requireMap();
    for (const auto& entry : list.node) {
      const std::string name = entry.first.Scalar();
      const Field a{entry.second, list.path + "." + name, list.source};
      if (!agents.count(name)) a.fail("no agent of the scenario is named '" + name + "'");
      o.agents.push_back(parseAgent(a, name));
    }
  }
  return o;
}

nlohmann::json toJson(const SceneOrigin& o) {
  nlohmann::json out = nlohmann::json::object();
  if (!o.benchmark_id.empty()) out["benchmark_id"] = o.benchmark_id;
  if (!o.file.empty()) out["file"] = o.file;
  if (!o.version.empty()) out["version"] = o.version;
  if (!o.others.empty()) out["others"] = o.others;
  if (o.planning_problem) out["planning_problem"] = *o.planning_problem;
  out["t0"] = o.t0;
  out["t0_s"] = o.t0_s;
  out["dt"] = o.dt;
  nlohmann::json agents = nlohmann::json::object();
  for (const SceneOriginAgent& a : o.agents) {
    nlohmann::json entry = nlohmann::json::object();
    if (a.obstacle_id) entry["obstacle_id"] = *a.obstacle_id;
    if (a.planning_problem) entry["planning_problem"] = *a.planning_problem;
    if (!a.type.empty()) entry["type"] = a.type;
    if (a.length) entry["length"] = *a.length, entry["width"] = *a.width;
    agents[a.name] = std::move(entry);
  }
  out["agents"] = std::move(agents);
  return out;
}

}  // namespace pilqr::scene_origin_fields
