#include "pilqr/bench/scaling.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "pilqr/bench/statistics.hpp"
#include "pilqr/solvers/decomposed_solve.hpp"
#include "pilqr/solvers/ilqgames.hpp"
#include "pilqr/solvers/ilqr.hpp"
#include "pilqr/solvers/local_certificate.hpp"
#include "pilqr/solvers/solve_game.hpp"

namespace pilqr {

std::optional<ScalingVariant> parseScalingVariant(const std::string& name) {
  if (name == "circle") return ScalingVariant::kCircle;
  if (name == "spread") return ScalingVariant::kSpread;
  if (name == "field") return ScalingVariant::kField;
  if (name == "crowd") return ScalingVariant::kCrowd;
  return std::nullopt;
}

std::string scalingVariantName(ScalingVariant variant) {
  switch (variant) {
    case ScalingVariant::kCircle: return "circle";
    case ScalingVariant::kSpread: return "spread";
    case ScalingVariant::kField: return "field";
    case ScalingVariant::kCrowd: return "crowd";
  }
  return "circle";
}

namespace {

Agent unicycle(int i, const Vector& start, const Vector& goal) {
  Agent a;
  a.name = "robot" + std::to_string(i);
  a.dynamics_name = "unicycle";
  a.dynamics = makeDynamics("unicycle");
  a.x0 = start;
  a.tracking.goal = goal;
  a.tracking.u_ref = Vector::Zero(2);
  a.tracking.Q = Vector((Vector(4) << 0.5, 0.5, 0.0, 1.0).finished()).asDiagonal();
  a.tracking.R = Vector((Vector(2) << 2.0, 1.0).finished()).asDiagonal();
  a.tracking.Qf = Vector((Vector(4) << 20.0, 20.0, 0.0, 5.0).finished()).asDiagonal();
  return a;
}

// Field: a jittered square grid `spacing` apart; each agent crosses 6-8 m in
// a random direction at the speed that takes it there over the horizon.
// Crowd: the same with spacing 2.5 m and 4-6 m crossings: everyone is near many.
void addGridAgents(Game& g, int agents, unsigned seed, double spacing, double jitter, double min_travel,
                   double max_travel) {
  std::mt19937 rng(seed * 7919u + 17u);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(agents))));
  const double duration = g.dt * g.horizon;
  for (int i = 0; i < agents; ++i) {
    const double px = spacing * (i % side) + jitter * (2.0 * unit(rng) - 1.0);
    const double py = spacing * (i / side) + jitter * (2.0 * unit(rng) - 1.0);
    const double heading = 2.0 * M_PI * unit(rng) - M_PI;
    const double travel = min_travel + (max_travel - min_travel) * unit(rng);
    const double speed = travel / duration;
    Vector start(4), goal(4);
    start << px, py, heading, speed;
    goal << px + travel * std::cos(heading), py + travel * std::sin(heading), heading, speed;
    g.agents.push_back(unicycle(i, start, goal));
  }
}

}  // namespace

Game scalingGame(int agents, int horizon, ScalingVariant variant, unsigned seed) {
  Game g;
  g.name = scalingVariantName(variant) + std::to_string(agents);
  g.dt = 0.1;
  g.horizon = horizon;
  if (variant == ScalingVariant::kField || variant == ScalingVariant::kCrowd) {
    if (variant == ScalingVariant::kField) addGridAgents(g, agents, seed, 7.0, 1.0, 6.0, 8.0);
    else addGridAgents(g, agents, seed, 2.5, 0.3, 4.0, 6.0);
  }
  const double radius = 10.0 * std::max(1.0, agents / 6.0);  // keeps neighbours ~d_prox apart on the circle
  for (int i = 0; i < agents && g.agents.size() < static_cast<std::size_t>(agents); ++i) {
    Agent a;
    a.name = "robot" + std::to_string(i);
    a.dynamics_name = "unicycle";
    a.dynamics = makeDynamics("unicycle");
    Vector start(4), goal(4);
    if (variant == ScalingVariant::kCircle) {
      const double angle = 2.0 * M_PI * i / agents;
      const double x = radius * std::cos(angle), y = radius * std::sin(angle);
      const double heading = std::atan2(-y, -x);
      start << x, y, heading, 2.0;
      goal << -x, -y, heading, 2.0;
    } else {
      // Lanes 5 m apart, all heading +x: only neighbours can come near (d_prox 2 m).
      start << 0.0, 5.0 * i, 0.0, 2.0;
      goal << 2.0 * radius, 5.0 * i + ((i % 2) ? 1.0 : -1.0), 0.0, 2.0;
    }
    a.x0 = start;
    a.tracking.goal = goal;
    a.tracking.u_ref = Vector::Zero(2);
    a.tracking.Q = Vector((Vector(4) << 0.5, 0.5, 0.0, 1.0).finished()).asDiagonal();
    a.tracking.R = Vector((Vector(2) << 2.0, 1.0).finished()).asDiagonal();
    a.tracking.Qf = Vector((Vector(4) << 20.0, 20.0, 0.0, 5.0).finished()).asDiagonal();
    g.agents.push_back(a);
  }
  for (int i = 0; i < agents; ++i)
    for (int j = i + 1; j < agents; ++j) {
      ProximityCoupling c;
      c.first = i;
      c.second = j;
      c.cost.d_prox = 2.0;
      c.cost.dim = 2;
      c.weight_first = c.weight_second = 100.0;
      g.couplings.push_back(c);
    }
  return g;
}

std::string scenarioYaml(const Game& game) {
  std::ostringstream out;
  out.precision(17);
  auto list = [&](const Vector& v) {
    out << "[";
    for (Eigen::Index e = 0; e < v.size(); ++e) out << (e ? ", " : "") << v(e);
    out << "]";
  };
  out << "# Generated by pilqr bench scaling --write-scenario\n";
  out << "name: " << game.name << "\ndt: " << game.dt << "\nhorizon: " << game.horizon
      << "\nintegrator: " << integratorName(game.integrator) << "\nagents:\n";
  for (const auto& a : game.agents) {
    out << "  - name: " << a.name << "\n    dynamics: " << a.dynamics_name << "\n    x0: ";
    list(a.x0);
    out << "\n    goal: ";
    list(a.tracking.goal);
    out << "\n    Q: ";
    list(a.tracking.Q.diagonal());
    out << "\n    R: ";
    list(a.tracking.R.diagonal());
    out << "\n    Qf: ";
    list(a.tracking.Qf.diagonal());
    out << "\n";
  }
  if (!game.couplings.empty()) {
    const auto& c = game.couplings.front();
    out << "couplings:\n  - type: proximity\n    agents: all\n    d_prox: " << c.cost.d_prox
        << "\n    weight: " << c.weight_first << "\n";
  }
  return out.str();
}

namespace {
// The log's last entry is the last iteration; the final gains solve comes after it.
double perIterationMs(const SolveResult& r) {
  if (r.log.empty() || r.log.back().iteration == 0) return r.solve_time_ms / std::max(1, r.iterations);
  return r.log.back().time_ms / r.log.back().iteration;
}
}  // namespace

namespace {

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // KiB on Linux
}

// Field and crowd: solveGame (the decomposed solve) and a certificate on an
// evenly spread sample of agents, each on its neighbourhood's sub-game.
// solveGame's path for an unconstrained potential game, with the bench's component cap.
GameSolution solveDecomposedPoint(const Game& game, const ScalingOptions& options) {
  GameSolution solution;
  DecompositionOptions d;
  d.threads = options.threads;
  d.max_gains_bytes = SolveRequest{}.max_joint_gains_bytes;
  d.max_component_agents = options.max_component_agents;
  if (auto split = solveDecomposedIfSplit(game, options.solver, d, {})) {
    solution.result = std::move(split->result);
    solution.decomposition = split->stats;
  } else {
    PotentialIlqr joint(game, options.solver);
    solution.result = joint.solve();
  }
  return solution;
}

ScalingRow runDecomposedPoint(const Game& game, const std::string& variant, const ScalingOptions& options) {
  ScalingRow row{game.agentCount(), "potential_ilqr", variant, 0.0, 0.0, 0, SolverStatus::kConverged};
  std::vector<double> per_iteration, per_solve;
  GameSolution solution;
  for (int r = 0; r < std::max(1, options.repeat); ++r) {
    solution = solveDecomposedPoint(game, options);
    per_iteration.push_back(perIterationMs(solution.result));
    per_solve.push_back(solution.result.solve_time_ms);
  }
  row.per_iteration_ms = stats::median(per_iteration);
  row.per_solve_ms = stats::median(per_solve);
  row.iterations = solution.result.iterations;
  row.status = solution.result.status;
  row.components = solution.decomposition ? solution.decomposition->components : 1;
  row.largest_component = solution.decomposition ? solution.decomposition->largest_component : game.agentCount();
  row.gauss_seidel_components = solution.decomposition ? solution.decomposition->gauss_seidel_components : 0;
  row.memory_mb = peakRssMb();  // the whole process: the game (N (N - 1) / 2 couplings) and the solves
  const int sample = std::min(options.certificate_sample, game.agentCount());
  if (sample > 0) {
    std::vector<int> agents;
    for (int s = 0; s < sample; ++s) agents.push_back(static_cast<int>((static_cast<long>(s) * game.agentCount()) / sample));
    SolverOptions certificate;
    certificate.tolerance = 1e-12;
    certificate.max_iterations = 500;
    const NashCertificate nash = certifyNashLocally(game, solution.result.trajectory, certificate, agents);
    row.certificate_gap = 0.0;
    for (const auto& a : nash.agents) row.certificate_gap = std::max(row.certificate_gap, a.passes(1e300) ? a.gap : INFINITY);
    row.certified_agents = static_cast<int>(nash.agents.size());
  }
  return row;
}

}  // namespace

std::vector<ScalingRow> runScaling(const ScalingOptions& options,
                                   const std::function<void(const ScalingRow&)>& progress) {
  std::vector<ScalingRow> rows;
  for (ScalingVariant variant : options.layouts) {
    const std::string variant_name = scalingVariantName(variant);
    for (int n : options.agents) {
      const Game game = scalingGame(n, options.horizon, variant, options.seed);
      if (variant == ScalingVariant::kField || variant == ScalingVariant::kCrowd) {
        rows.push_back(runDecomposedPoint(game, variant_name, options));
        if (progress) progress(rows.back());
        continue;
      }
      SolverOptions baseline = options.solver;
      if (n > options.baseline_full_solve_max_agents) baseline.max_iterations = options.baseline_probe_iterations;
      PotentialIlqr potential(game, options.solver);
      IlqGamesSolver game_solver(game, Equilibrium::kFeedback, baseline);
      for (const char* solver : {"potential_ilqr", "ilqgames"}) {
        std::vector<double> per_iteration, per_solve;
        ScalingRow row{n, solver, variant_name, 0.0, 0.0, 0, SolverStatus::kConverged};
        for (int r = 0; r < std::max(1, options.repeat); ++r) {
          const SolveResult& result = std::string(solver) == "potential_ilqr" ? potential.solve() : game_solver.solve();
          per_iteration.push_back(perIterationMs(result));
          per_solve.push_back(result.solve_time_ms);
          row.iterations = result.iterations;  // deterministic: the same every repeat
          row.status = result.status;
        }
        row.per_iteration_ms = stats::median(per_iteration);
        row.per_solve_ms = stats::median(per_solve);
        rows.push_back(row);
        if (progress) progress(row);
      }
    }
  }
  return rows;
}

std::string scalingCsv(const std::vector<ScalingRow>& rows) {
  std::string out =
      "agents,solver,variant,per_iteration_ms,per_solve_ms,iterations,status,components,largest_component,"
      "memory_mb,certificate_gap,gauss_seidel_components\n";
  char line[512];
  auto number = [](double v) { return std::isfinite(v) ? std::to_string(v) : std::string(std::isnan(v) ? "" : "inf"); };
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line, "%d,%s,%s,%.6f,%.6f,%d,%s,%s,%s,%s,", r.agents, r.solver.c_str(),
                  r.variant.c_str(), r.per_iteration_ms, r.per_solve_ms, r.iterations,
                  std::string(statusName(r.status)).c_str(),
                  r.components >= 0 ? std::to_string(r.components).c_str() : "",
                  r.largest_component >= 0 ? std::to_string(r.largest_component).c_str() : "",
                  number(r.memory_mb).c_str());
    out += line;
    if (std::isfinite(r.certificate_gap)) {
      std::snprintf(line, sizeof line, "%.3e", r.certificate_gap);
      out += line;
    } else {
      out += number(r.certificate_gap);
    }
    out += "," + (r.gauss_seidel_components >= 0 ? std::to_string(r.gauss_seidel_components) : std::string()) + "\n";
  }
  return out;
}

namespace {
// Log-log slope of one time column against N over the rows of that solver and variant.
double fittedSlope(const std::vector<ScalingRow>& rows, const std::string& solver, const std::string& variant,
                   double ScalingRow::*time) {
  std::vector<double> agents, times;
  for (const auto& r : rows) {
    if (r.solver != solver || r.variant != variant) continue;
    agents.push_back(r.agents);
    times.push_back(r.*time);
  }
  return stats::logLogSlope(agents, times);
}
}  // namespace

double fittedExponent(const std::vector<ScalingRow>& rows, const std::string& solver, const std::string& variant) {
  return fittedSlope(rows, solver, variant, &ScalingRow::per_iteration_ms);
}

double fittedSolveExponent(const std::vector<ScalingRow>& rows, const std::string& solver, const std::string& variant) {
  return fittedSlope(rows, solver, variant, &ScalingRow::per_solve_ms);
}

std::string scalingSummaryJson(const std::vector<ScalingRow>& rows, const ScalingOptions& options) {
  using nlohmann::json;
  auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json doc;
  doc["horizon"] = options.horizon;
  doc["repeat"] = options.repeat;
  doc["seed"] = options.seed;
  doc["threads"] = options.threads;
  doc["max_component_agents"] = options.max_component_agents;
  json layouts = json::object();
  for (const auto& r : rows) {
    json& entry = layouts[r.variant][r.solver];
    if (entry.is_null()) {
      entry["per_solve_exponent"] = finite(fittedSolveExponent(rows, r.solver, r.variant));
      entry["per_iteration_exponent"] = finite(fittedExponent(rows, r.solver, r.variant));
      entry["rows"] = json::array();
    }
    json row = {{"agents", r.agents},
                {"per_solve_ms", r.per_solve_ms},
                {"per_iteration_ms", r.per_iteration_ms},
                {"iterations", r.iterations},
                {"status", std::string(statusName(r.status))}};
    if (r.components >= 0) {
      row["components"] = r.components;
      row["largest_component"] = r.largest_component;
      row["memory_mb"] = finite(r.memory_mb);
      row["certificate_gap"] = finite(r.certificate_gap);
      row["certified_agents"] = r.certified_agents;
      row["gauss_seidel_components"] = r.gauss_seidel_components;
    }
    entry["rows"].push_back(row);
  }
  doc["layouts"] = layouts;
  return doc.dump(1) + "\n";
}

}  // namespace pilqr
