// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/io/result_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "json_text.hpp"

namespace pilqr {
namespace {

using nlohmann::json;
using json_text::parse;

// Shortest text that reads back as `value`.
std::string number(double value) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return ec == std::errc() ? std::string(buffer, end) : std::to_string(value);
}

std::string typeName(const json& value) {
  if (value.is_number()) return "a number";
  if (value.is_null()) return "null";
  if (value.is_boolean()) return "a boolean";
  if (value.is_string()) return "a string";
  if (value.is_array()) return "an array";
  return "an object";
}

class Reader {
 public:
  // `prefix` comes before every field path (an entry of a list: "equilibria[2].").
  Reader(const Game& game, const std::string& source, std::string prefix = {})
      : game_(game), source_(source), prefix_(std::move(prefix)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    std::string where = prefix_ + field;
    if (!where.empty() && where.back() == '.') where.pop_back();
    throw InputError(source_, 0, where, message);
  }

  const json& child(const json& object, const std::string& path, const std::string& key) const {
    const auto it = object.find(key);
    if (it == object.end()) fail(path.empty() ? key : path + "." + key, "missing field '" + key + "'");
    return *it;
  }

  // Rows of `dim` finite numbers, `rows` of them.
  std::vector<Vector> rows(const json& value, const std::string& path, std::size_t expected_rows,
                           const std::string& what_rows, const std::string& why_rows, int dim,
                           const std::string& what_dim) const {
    if (!value.is_array()) fail(path, "must be an array of rows, got " + typeName(value));
    if (value.size() != expected_rows)
      fail(path, "result has " + std::to_string(value.size()) + " " + what_rows + " rows, " + why_rows);
    std::vector<Vector> out;
    out.reserve(expected_rows);
    for (std::size_t k = 0; k < value.size(); ++k) {
      const std::string row_path = path + "[" + std::to_string(k) + "]";
      const json& row = value[k];
      if (!row.is_array()) fail(row_path, "must be an array of " + std::to_string(dim) + " numbers, got " + typeName(row));
      if (row.size() != static_cast<std::size_t>(dim))
        fail(row_path, "row has " + std::to_string(row.size()) + " entries, " + what_dim + " is " +
                           std::to_string(dim));
      Vector v(dim);
      for (int a = 0; a < dim; ++a) {
        const std::string entry_path = row_path + "[" + std::to_string(a) + "]";
        const json& entry = row[a];
        if (!entry.is_number()) fail(entry_path, "must be a number, got " + typeName(entry));
        v(a) = entry.get<double>();
        if (!std::isfinite(v(a))) fail(entry_path, "must be finite, got " + number(v(a)));
      }
      out.push_back(std::move(v));
    }
    return out;
  }

  Trajectory read(const json& doc, std::vector<std::string>* warnings) const {
    if (!doc.is_object()) fail("", "a result must be a JSON object with an 'agents' array, got " + typeName(doc));
    checkHeader(doc, warnings);
    const json& agents = child(doc, "", "agents");
    if (!agents.is_array()) fail("agents", "must be an array of agents, got " + typeName(agents));

    std::map<std::string, int> scenario_index;
    std::string scenario_names;
    for (int i = 0; i < game_.agentCount(); ++i) {
      scenario_index[game_.agents[i].name] = i;
      scenario_names += (i ? ", " : "") + game_.agents[i].name;
    }
    const int K = game_.horizon;
    Trajectory t;
    t.x.assign(K + 1, Vector::Zero(game_.stateDim()));
    t.u.assign(K, Vector::Zero(game_.controlDim()));
    std::vector<int> seen_at(game_.agentCount(), -1);
    for (std::size_t r = 0; r < agents.size(); ++r) {
      const std::string path = "agents[" + std::to_string(r) + "]";
      const json& agent = agents[r];
      if (!agent.is_object()) fail(path, "must be an object with name, states and controls, got " + typeName(agent));
      const json& name_value = child(agent, path, "name");
      if (!name_value.is_string()) fail(path + ".name", "must be a string, got " + typeName(name_value));
      const std::string name = name_value.get<std::string>();
      const auto found = scenario_index.find(name);
      if (found == scenario_index.end())
        fail(path + ".name", "agent '" + name + "' is not in scenario '" + game_.name + "' (its agents: " +
                                 scenario_names + ")");
      const int i = found->second;
      if (seen_at[i] >= 0)
        fail(path + ".name", "duplicate agent '" + name + "' (also agents[" + std::to_string(seen_at[i]) + "])");
      seen_at[i] = static_cast<int>(r);
      const Agent& a = game_.agents[i];
      if (agent.contains("dynamics")) {
        const json& dyn = agent["dynamics"];
        if (!dyn.is_string()) fail(path + ".dynamics", "must be a string, got " + typeName(dyn));
        if (dyn.get<std::string>() != a.dynamics_name)
          fail(path + ".dynamics", "result says '" + dyn.get<std::string>() + "', scenario agent '" + name +
                                       "' has '" + a.dynamics_name + "'");
      }
      const int nx = a.dynamics->stateDim(), nu = a.dynamics->controlDim();
      const std::string horizon = "scenario horizon is " + std::to_string(K);
      const std::vector<Vector> states =
          rows(child(agent, path, "states"), path + ".states", K + 1, "state",
               horizon + " (needs " + std::to_string(K + 1) + ")", nx,
               "state dimension of " + a.dynamics_name + " agent '" + name + "'");
      const std::vector<Vector> controls =
          rows(child(agent, path, "controls"), path + ".controls", K, "control", horizon, nu,
               "control dimension of " + a.dynamics_name + " agent '" + name + "'");
      for (int k = 0; k <= K; ++k) t.x[k].segment(game_.stateOffset(i), nx) = states[k];
      for (int k = 0; k < K; ++k) t.u[k].segment(game_.controlOffset(i), nu) = controls[k];
    }
    for (int i = 0; i < game_.agentCount(); ++i)
      if (seen_at[i] < 0)
        fail("agents", "scenario agent '" + game_.agents[i].name + "' is missing from the result");
    return t;
  }

 private:
  void checkHeader(const json& doc, std::vector<std::string>* warnings) const {
    if (doc.contains("horizon")) {
      const json& h = doc["horizon"];
      const bool integer = h.is_number_integer() ||
                           (h.is_number_float() && std::floor(h.get<double>()) == h.get<double>());
      if (!integer) fail("horizon", "must be an integer, got " + (h.is_number() ? number(h.get<double>()) : typeName(h)));
      if (h.get<double>() != game_.horizon)
        fail("horizon", "result horizon is " + number(h.get<double>()) + ", scenario horizon is " +
                            std::to_string(game_.horizon));
    }
    if (doc.contains("dt")) {
      const json& dt = doc["dt"];
      if (!dt.is_number()) fail("dt", "must be a number, got " + typeName(dt));
      const double value = dt.get<double>();
      if (!(std::abs(value - game_.dt) <= 1e-12 * std::max(1.0, std::abs(game_.dt))))
        fail("dt", "result dt is " + number(value) + ", scenario dt is " + number(game_.dt));
    }
    if (doc.contains("integrator")) {
      const json& integ = doc["integrator"];
      if (!integ.is_string()) fail("integrator", "must be a string, got " + typeName(integ));
      const std::string expected(integratorName(game_.integrator));
      if (integ.get<std::string>() != expected)
        fail("integrator", "result integrator is '" + integ.get<std::string>() + "', scenario integrator is '" +
                               expected + "'");
    }
    if (warnings && doc.contains("scenario") && doc["scenario"].is_string() &&
        doc["scenario"].get<std::string>() != game_.name)
      warnings->push_back("result names scenario '" + doc["scenario"].get<std::string>() +
                          "', the scenario is '" + game_.name + "'");
  }

  const Game& game_;
  const std::string& source_;
  std::string prefix_;
};

}  // namespace

Trajectory readResultString(const std::string& json_text, const Game& game, const std::string& source,
                            std::vector<std::string>* warnings) {
  const json doc = parse(json_text, source);
  return Reader(game, source).read(doc, warnings);
}

namespace {

std::string readResultText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open result file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace

Trajectory readResultFile(const std::string& path, const Game& game, std::vector<std::string>* warnings) {
  return readResultString(readResultText(path), game, path, warnings);
}

std::vector<Trajectory> readListedEquilibriaString(const std::string& json_text, const Game& game,
                                                   const std::string& source) {
  const json doc = parse(json_text, source);
  std::vector<Trajectory> out;
  if (!doc.is_object() || !doc.contains("equilibria")) return out;
  const json& list = doc["equilibria"];
  if (!list.is_array()) throw InputError(source, 0, "equilibria", "must be an array of results, got " + typeName(list));
  for (std::size_t e = 0; e < list.size(); ++e)
    out.push_back(Reader(game, source, "equilibria[" + std::to_string(e) + "].").read(list[e], nullptr));
  return out;
}

std::vector<Trajectory> readListedEquilibria(const std::string& path, const Game& game) {
  return readListedEquilibriaString(readResultText(path), game, path);
}

}  // namespace pilqr
