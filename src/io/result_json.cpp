#include "pilqr/io/result_json.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "pilqr/objective.hpp"

namespace pilqr {
namespace {

using nlohmann::json;

json rows(const std::vector<Vector>& trajectory, int offset, int dim) {
  json out = json::array();
  for (const auto& v : trajectory) {
    json row = json::array();
    for (int a = 0; a < dim; ++a) row.push_back(v(offset + a));
    out.push_back(std::move(row));
  }
  return out;
}

json finiteOrNull(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

}  // namespace

std::string resultToJson(const Game& game, const SolveResult& result, const ResultJsonOptions& options) {
  const std::vector<double> costs = agentCosts(game, result.trajectory);
  json doc;
  doc["scenario"] = game.name;
  doc["solver"] = options.solver;
  doc["status"] = std::string(statusName(result.status));
  doc["iterations"] = result.iterations;
  doc["solve_time_ms"] = result.solve_time_ms;
  doc["dt"] = game.dt;
  doc["horizon"] = game.horizon;
  doc["integrator"] = std::string(integratorName(game.integrator));
  doc["potential"] = finiteOrNull(potentialCost(game, result.trajectory));
  doc["min_distance"] = finiteOrNull(minPairDistance(game, result.trajectory.x));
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
  return doc.dump(1) + "\n";
}

void writeFileAtomically(const std::string& path, const std::string& contents) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + path + "'");
    out << contents;
    if (!out.flush()) {
      std::remove(temporary.c_str());
      throw std::runtime_error("cannot write '" + path + "'");
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw std::runtime_error("cannot write '" + path + "'");
  }
}

}  // namespace pilqr
