// SPDX-License-Identifier: BSD-3-Clause
// Result JSON -> PlannedScene: what `pilqr evaluate commonroad` reads of a result.
#include <cmath>
#include <fstream>
#include <sstream>

#include "json_text.hpp"
#include "pilqr/io/commonroad_evaluation.hpp"
#include "pilqr/io/input_error.hpp"

namespace pilqr {
namespace {

using nlohmann::json;

std::string kindOf(const json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  return "an object";
}

class SceneReader {
 public:
  explicit SceneReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw InputError(source_, 0, field, message);
  }

  const json& member(const json& object, const char* key, const std::string& path) const {
    const auto it = object.find(key);
    if (it == object.end()) fail(path.empty() ? key : path + "." + key, "missing");
    return *it;
  }

  double number(const json& v, const std::string& field) const {
    if (!v.is_number()) fail(field, "must be a number, got " + kindOf(v));
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(field, "must be a finite number");
    return x;
  }

  double positive(const json& v, const std::string& field) const {
    const double x = number(v, field);
    if (!(x > 0.0)) fail(field, "must be > 0");
    return x;
  }

  PlannedScene read(const json& doc) {
    PlannedScene scene;
    scene.source = source_;
    if (!doc.is_object()) fail("", "a result must be a JSON object, got " + kindOf(doc));
    if (const auto it = doc.find("scenario"); it != doc.end() && it->is_string()) scene.scenario = it->get<std::string>();
    scene.dt = positive(member(doc, "dt", ""), "dt");
    if (const auto it = doc.find("solve_time_ms"); it != doc.end() && it->is_number()) scene.solve_time_ms = it->get<double>();
    const json& agents = member(doc, "agents", "");
    if (!agents.is_array()) fail("agents", "must be an array, got " + kindOf(agents));
    for (std::size_t i = 0; i < agents.size(); ++i) scene.agents.push_back(readAgent(agents[i], i));
    if (const auto it = doc.find("commonroad"); it != doc.end()) readBlock(*it, scene);
    return scene;
  }

 private:
  PlannedAgent readAgent(const json& a, std::size_t i) {
    const std::string path = "agents[" + std::to_string(i) + "]";
    if (!a.is_object()) fail(path, "must be an object, got " + kindOf(a));
    PlannedAgent agent;
    const json& name = member(a, "name", path);
    if (!name.is_string()) fail(path + ".name", "must be a string, got " + kindOf(name));
    agent.name = name.get<std::string>();
    if (const auto it = a.find("dynamics"); it != a.end() && it->is_string()) agent.dynamics = it->get<std::string>();
    const json& states = member(a, "states", path);
    if (!states.is_array() || states.empty()) fail(path + ".states", "must be a non-empty array of state rows");
    const bool heading_entry = agent.dynamics == "unicycle" || agent.dynamics == "bicycle";
    const bool velocity_entries = agent.dynamics == "double_integrator";
    std::vector<double> given;  // heading per knot when the state has one, else NaN
    for (std::size_t k = 0; k < states.size(); ++k) {
      const std::string row_path = path + ".states[" + std::to_string(k) + "]";
      const json& row = states[k];
      const std::size_t needed = heading_entry ? 3 : (velocity_entries ? 4 : 2);
      if (!row.is_array() || row.size() < needed)
        fail(row_path, "must be a row of at least " + std::to_string(needed) + " numbers (" +
                           (agent.dynamics.empty() ? std::string("px, py, ...") : agent.dynamics + "'s state") + ")");
      std::vector<double> x;
      for (std::size_t e = 0; e < row.size(); ++e) x.push_back(number(row[e], row_path + "[" + std::to_string(e) + "]"));
      agent.position.emplace_back(x[0], x[1]);
      agent.states.push_back(x);
      double h = NAN;
      if (heading_entry) h = x[2];
      if (velocity_entries && std::hypot(x[2], x[3]) > 1e-9) h = std::atan2(x[3], x[2]);
      given.push_back(h);
    }
    agent.heading = headings(agent.position, given);
    if (const auto it = a.find("controls"); it != a.end()) {
      if (!it->is_array()) fail(path + ".controls", "must be an array of control rows, got " + kindOf(*it));
      for (std::size_t k = 0; k < it->size(); ++k) {
        const std::string row_path = path + ".controls[" + std::to_string(k) + "]";
        const json& row = (*it)[k];
        if (!row.is_array()) fail(row_path, "must be a row of numbers, got " + kindOf(row));
        std::vector<double> u;
        for (std::size_t e = 0; e < row.size(); ++e) u.push_back(number(row[e], row_path + "[" + std::to_string(e) + "]"));
        agent.controls.push_back(std::move(u));
      }
    }
    return agent;
  }

  // The state's heading where it has one; else the direction of motion
  // (to the next knot, the previous one's at the end), carried over stops.
  static std::vector<double> headings(const std::vector<Eigen::Vector2d>& p, const std::vector<double>& given) {
    const std::size_t n = p.size();
    std::vector<double> h(n, NAN);
    for (std::size_t k = 0; k < n; ++k) {
      if (std::isfinite(given[k])) {
        h[k] = given[k];
        continue;
      }
      const std::size_t a = k + 1 < n ? k : (k > 0 ? k - 1 : k), b = a + 1 < n ? a + 1 : a;
      const Eigen::Vector2d d = p[b] - p[a];
      if (d.norm() > 1e-9) h[k] = std::atan2(d.y(), d.x());
    }
    double last = 0.0;
    for (std::size_t k = 0; k < n; ++k)
      if (std::isfinite(h[k])) {
        last = h[k];
        break;
      }
    for (std::size_t k = 0; k < n; ++k) {
      if (!std::isfinite(h[k])) h[k] = last;
      last = h[k];
    }
    return h;
  }

  void readBlock(const json& block, PlannedScene& scene) {
    if (!block.is_object()) fail("commonroad", "must be an object, got " + kindOf(block));
    if (const auto it = block.find("t0"); it != block.end()) {
      if (!it->is_number_integer() || it->get<long long>() < 0)
        fail("commonroad.t0", "must be a time step (an integer >= 0)");
      scene.t0 = static_cast<int>(it->get<long long>());
    }
    if (const auto it = block.find("planning_problem"); it != block.end()) {
      if (!it->is_number_integer() || it->get<long long>() < 0)
        fail("commonroad.planning_problem", "must be a planning problem's id (an integer >= 0)");
      scene.planning_problem = static_cast<int>(it->get<long long>());
    }
    for (const auto& [key, out] : {std::pair{"benchmark_id", &scene.benchmark_id}, std::pair{"version", &scene.version}})
      if (const auto it = block.find(key); it != block.end()) {
        if (!it->is_string()) fail(std::string("commonroad.") + key, "must be a string, got " + kindOf(*it));
        *out = it->get<std::string>();
      }
    if (const auto it = block.find("dt"); it != block.end()) scene.recording_dt = positive(*it, "commonroad.dt");
    if (const auto it = block.find("agents"); it != block.end()) {
      if (!it->is_object()) fail("commonroad.agents", "must be an object of agent names");
      for (const auto& [name, size] : it->items()) {
        const std::string path = "commonroad.agents." + name;
        if (!size.is_object()) fail(path, "must be an object with length and width");
        const auto l = size.find("length"), w = size.find("width");
        if (l == size.end() || w == size.end()) continue;  // other entries (an id, a route) are not sizes
        scene.sizes[name] = Eigen::Vector2d(positive(*l, path + ".length"), positive(*w, path + ".width"));
      }
    }
  }

  std::string source_;
};

}  // namespace

PlannedScene readPlannedSceneString(const std::string& json_text, const std::string& source) {
  return SceneReader(source).read(json_text::parse(json_text, source));
}

PlannedScene readPlannedScene(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return readPlannedSceneString(text.str(), path);
}

}  // namespace pilqr
