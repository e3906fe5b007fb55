// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/decomposition/decomposed_solve.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "pilqr/solver/solver_option_table.hpp"
#include "pilqr/games/ilqgames.hpp"
#include "pilqr/io/scenario_warnings.hpp"
#include "pilqr/costs/cost_registry.hpp"
#include "scenario_map.hpp"
#include "scenario_constraints.hpp"
#include "scene_origin_fields.hpp"
#include "term_fields.hpp"
#include "yaml_fields.hpp"

namespace pilqr {
namespace {

using yaml_fields::Field;

// Refuse horizons whose solver workspace alone would exceed this.
constexpr double kMaxWorkspaceBytes = 8.0 * (1ull << 30);

void checkSymmetric(const Field& f, const Matrix& M) {
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  for (int r = 0; r < M.rows(); ++r)
    for (int c = r + 1; c < M.cols(); ++c)
      if (std::abs(M(r, c) - M(c, r)) > 1e-9 * scale) {
        std::ostringstream msg;
        msg << "must be symmetric, but entry [" << r << "][" << c << "] = " << M(r, c) << " and [" << c
            << "][" << r << "] = " << M(c, r);
        f.fail(msg.str());
      }
}

// Q and Qf: symmetric positive semidefinite; R: symmetric positive definite.
Matrix weightMatrix(const Field& f, int dim, bool definite) {
  const Matrix M = f.asSquareMatrix(dim);
  checkSymmetric(f, M);
  const Matrix sym = 0.5 * (M + M.transpose());
  const double min_eig = dim == 0 ? 0.0 : Eigen::SelfAdjointEigenSolver<Matrix>(sym).eigenvalues().minCoeff();
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  std::ostringstream eig;
  eig << min_eig;
  if (definite && !(min_eig > 1e-12 * scale))
    f.fail("must be positive definite (smallest eigenvalue " + eig.str() + ")");
  if (!definite && min_eig < -1e-12 * scale)
    f.fail("must be positive semidefinite (smallest eigenvalue " + eig.str() + ")");
  return 0.5 * (M + M.transpose());
}

Vector sizedVector(const Field& f, int dim, const std::string& what) {
  const Vector v = f.asVector();
  if (v.size() != dim)
    f.fail("has " + std::to_string(v.size()) + " entries, but " + what + " has " + std::to_string(dim));
  return v;
}

// An agent's `noise_scale: {state: [...], input: [...]}`: the plant noise's factor per entry.
void parseNoiseScale(const Field& f, Agent& agent) {
  f.requireMap();
  f.rejectUnknownKeys({"state", "input"});
  auto factors = [&](const char* key, int dim, const std::string& what, Vector& out) {
    if (!f.has(key)) return;
    const Field entry = f.child(key);
    out = sizedVector(entry, dim, what);
    for (int k = 0; k < out.size(); ++k)
      if (!std::isfinite(out(k)) || out(k) < 0.0)
        entry.fail("entry " + std::to_string(k) + " must be a finite non-negative factor");
  };
  const std::string dynamics = "dynamics '" + agent.dynamics_name + "'";
  factors("state", agent.dynamics->stateDim(), dynamics + " state", agent.state_noise_scale);
  factors("input", agent.dynamics->controlDim(), dynamics + " control", agent.input_noise_scale);
}

// An agent's `costs:` list: one term per entry, by its `type`.
void parseAgentCosts(const Field& f, Agent& agent, const Game& game, std::shared_ptr<const AgentRoute> route) {
  if (f.node.IsNull()) return;
  f.requireSequence();
  std::set<std::string> names;
  for (const auto& t : agentTermTypes()) names.insert(std::string(t.name));
  AgentTermContext context;
  context.state_dim = agent.dynamics->stateDim();
  context.control_dim = agent.dynamics->controlDim();
  context.position_dim = agent.dynamics->positionDim();
  context.dt = game.dt;
  context.horizon = game.horizon;
  context.dynamics = agent.dynamics_name;
  context.params = dynamicsParameterDefaults(agent.dynamics_name);
  for (const auto& [key, value] : agent.params) context.params[key] = value;
  context.route = std::move(route);
  for (std::size_t e = 0; e < f.node.size(); ++e) {
    const Field entry = f.element(e);
    entry.requireMap();
    const std::string type = term_fields::typeOf(entry, names, "cost term");
    agent.costs.push_back(term_fields::build(entry, [&] {
      return findAgentTermType(type)->make(term_fields::argumentsOf(entry, {"type"}), context);
    }));
  }
}

Agent parseAgent(const Field& f, const Game& game, const scenario_map::RoadMap& map) {
  f.requireMap();
  f.rejectUnknownKeys(
      {"name", "dynamics", "params", "x0", "goal", "u_ref", "Q", "R", "Qf", "u_min", "u_max", "x_min", "x_max", "costs",
       "route", "noise_scale"});
  Agent agent;
  agent.name = f.child("name").asString();
  if (agent.name.empty()) f.child("name").fail("must not be empty");
  const Field dyn = f.child("dynamics");
  agent.dynamics_name = dyn.asString();
  if (f.has("params")) {
    const Field params = f.child("params");
    if (!params.node.IsNull()) {
      params.requireMap();
      for (const auto& entry : params.node) {
        const std::string key = entry.first.Scalar();
        agent.params[key] = Field{entry.second, params.path + "." + key, params.source}.asNumber();
      }
    }
  }
  const std::vector<std::string> names = dynamicsNames();
  if (std::find(names.begin(), names.end(), agent.dynamics_name) == names.end()) {
    const std::string hint = yaml_fields::closestName(agent.dynamics_name, {names.begin(), names.end()});
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    dyn.fail("unknown dynamics '" + agent.dynamics_name + "'" +
             (hint.empty() ? "" : " (did you mean '" + hint + "'?)") + "; known: " + known);
  }
  try {
    agent.dynamics = makeDynamics(agent.dynamics_name, agent.params);
  } catch (const std::invalid_argument& e) {
    f.child("params").fail(e.what());
  }
  const int nx = agent.dynamics->stateDim(), nu = agent.dynamics->controlDim();
  const std::string model = "dynamics '" + agent.dynamics_name + "' state";
  const std::string control = "dynamics '" + agent.dynamics_name + "' control";
  agent.x0 = sizedVector(f.child("x0"), nx, model);
  auto& t = agent.tracking;
  t.goal = sizedVector(f.child("goal"), nx, model);
  t.u_ref = f.has("u_ref") ? sizedVector(f.child("u_ref"), nu, control) : Vector::Zero(nu);
  t.Q = weightMatrix(f.child("Q"), nx, false);
  t.R = weightMatrix(f.child("R"), nu, true);
  t.Qf = f.has("Qf") ? weightMatrix(f.child("Qf"), nx, false) : t.Q;
  scenario_constraints::parseBounds(f, agent);
  if (f.has("noise_scale")) parseNoiseScale(f.child("noise_scale"), agent);
  std::shared_ptr<const AgentRoute> route;
  if (f.has("route")) route = scenario_map::parseRoute(f.child("route"), map);
  agent.route = route;
  if (f.has("costs")) parseAgentCosts(f.child("costs"), agent, game, route);
  return agent;
}

// Resolves a coupling's agent list ("all" or names) to indices.
std::vector<int> couplingMembers(const Field& f, const std::map<std::string, int>& index) {
  std::vector<int> members = scenario_constraints::agentIndices(f, index);
  if (members.size() < 2) f.fail("a coupling needs at least two agents");
  return members;
}

std::set<std::string> pairTypeNames() {
  std::set<std::string> names;
  for (const auto& t : pairTermTypes()) names.insert(std::string(t.name));
  return names;
}

void parseCoupling(const Field& f, Game& game, const std::map<std::string, int>& index) {
  f.requireMap();
  const std::string type = term_fields::typeOf(f, pairTypeNames(), "coupling");
  const std::vector<int> members = couplingMembers(f.child("agents"), index);
  // One term for every pair of the entry (shared, immutable).
  const PairCostTermPtr term = term_fields::build(
      f, [&] { return findPairTermType(type)->make(term_fields::argumentsOf(f, {"type", "agents", "weight"})); });
  if (term->needsHeading())
    for (int m : members) {
      const std::string& dyn = game.agents[m].dynamics_name;
      if (dyn != "unicycle" && dyn != "bicycle")
        f.child("agents").fail("a " + type + " coupling needs agents with a heading (unicycle, bicycle); '" +
                               game.agents[m].name + "' is a " + dyn);
    }

  const Field weight = f.child("weight");
  std::map<int, double> own_weight;  // per agent
  if (weight.node.IsMap()) {
    for (const auto& entry : weight.node) {
      const std::string name = entry.first.Scalar();
      const Field w{entry.second, weight.path + "." + name, weight.source};
      const auto it = index.find(name);
      if (it == index.end() || std::find(members.begin(), members.end(), it->second) == members.end())
        w.fail("'" + name + "' is not an agent of this coupling");
      own_weight[it->second] = w.asNumber();
      if (own_weight[it->second] < 0.0) w.fail("must be non-negative");
    }
    for (int m : members)
      if (!own_weight.count(m)) weight.fail("no weight given for agent '" + game.agents[m].name + "'");
  } else {
    const double w = weight.asNumber();
    if (w < 0.0) weight.fail("must be non-negative");
    for (int m : members) own_weight[m] = w;
  }

  // `agents: all` over N agents is N (N - 1) / 2 pairs: no map lookups or virtual calls per pair.
  std::vector<double> weight_of(game.agents.size(), 0.0);
  std::vector<char> three_d(game.agents.size(), 0);
  for (int m : members) {
    weight_of[m] = own_weight[m];
    three_d[m] = game.agents[m].dynamics->positionDim() == 3;
  }
  game.couplings.reserve(game.couplings.size() + members.size() * (members.size() - 1) / 2);
  for (std::size_t a = 0; a < members.size(); ++a)
    for (std::size_t b = a + 1; b < members.size(); ++b) {
      Coupling c;
      c.first = std::min(members[a], members[b]);
      c.second = std::max(members[a], members[b]);
      c.dim = three_d[c.first] && three_d[c.second] ? 3 : 2;  // proximityDim
      c.term = term;
      c.weight_first = weight_of[c.first];
      c.weight_second = weight_of[c.second];
      game.couplings.push_back(c);
    }
}

// Every key is an option of the solver option table.
void parseSolverBlock(const Field& f, Game& game) {
  if (f.node.IsNull()) return;
  std::set<std::string> names;
  for (const auto& spec : solverOptionTable()) names.insert(spec.name);
  f.rejectUnknownKeys(names);
  for (const auto& spec : solverOptionTable()) {
    if (!f.has(spec.name)) continue;
    const Field v = f.child(spec.name);
    const double value = spec.kind == OptionKind::kFlag      ? (v.asBool() ? 1.0 : 0.0)
                         : spec.kind == OptionKind::kInteger ? v.asInteger()
                                                             : v.asNumber();
    const std::string problem = solverOptionProblem(spec, value);
    if (!problem.empty()) v.fail("expected " + problem + ", got '" + v.node.Scalar() + "'");
    game.solver_defaults.settings[spec.name] = value;
  }
  const auto& settings = game.solver_defaults.settings;
  if (settings.count("max_iterations")) game.solver_defaults.max_iterations = static_cast<int>(settings.at("max_iterations"));
  if (settings.count("tolerance")) game.solver_defaults.tolerance = settings.at("tolerance");
}

void parseMpcBlock(const Field& f, Game& game) {
  if (f.node.IsNull()) return;
  f.rejectUnknownKeys({"horizon_steps", "duration", "noise", "noise_model", "seed", "rate", "goal_tolerance"});
  auto& m = game.mpc_defaults;
  auto positive = [&](const char* key, auto& out, bool integer) {
    if (!f.has(key)) return;
    const Field v = f.child(key);
    const double value = integer ? v.asInteger() : v.asNumber();
    if (!(value > 0.0)) v.fail("must be positive");
    out = value;
  };
  positive("horizon_steps", m.horizon_steps, true);
  positive("duration", m.duration, false);
  positive("rate", m.rate, false);
  positive("goal_tolerance", m.goal_tolerance, false);
  if (f.has("noise")) {
    const Field v = f.child("noise");
    m.noise = v.asNumber();
    if (*m.noise < 0.0) v.fail("must be non-negative");
  }
  if (f.has("noise_model")) {
    const Field v = f.child("noise_model");
    m.noise_model = noiseModelFromName(v.asString());
    if (!m.noise_model) v.fail(std::string("must be ") + kNoiseModelChoices + ", got '" + v.node.Scalar() + "'");
  }
  if (f.has("seed")) m.seed = f.child("seed").asInteger();
}

void checkWorkspaceSize(const Field& horizon, const Game& game) {
  const std::string problem = workspaceSizeProblem(game);
  if (!problem.empty()) horizon.fail(problem);
}

Game parseGame(const YAML::Node& root, const std::string& source) {
  const Field top{root, "", &source};
  if (!root.IsMap()) top.fail("a scenario must be a YAML mapping with dt, horizon and agents");
  top.rejectUnknownKeys(
      {"name", "dt", "horizon", "integrator", "agents", "couplings", "constraints", "solver", "mpc", "map", "commonroad"});
  Game game;
  game.name = top.has("name") ? top.child("name").asString() : "scenario";
  const Field dt = top.child("dt");
  game.dt = dt.asNumber();
  if (!(game.dt > 0.0)) dt.fail("must be positive");
  const Field horizon = top.child("horizon");
  game.horizon = horizon.asInteger();
  if (game.horizon <= 0) horizon.fail("must be a positive number of steps");
  if (top.has("integrator")) {
    const Field integ = top.child("integrator");
    const auto parsed = parseIntegrator(integ.asString());
    if (!parsed) integ.fail("unknown integrator '" + integ.asString() + "' (known: rk4, euler)");
    game.integrator = *parsed;
  }

  const scenario_map::RoadMap map =
      top.has("map") ? scenario_map::parseMap(top.child("map")) : scenario_map::RoadMap{};
  const Field agents = top.child("agents");
  agents.requireSequence();
  if (agents.node.size() == 0) agents.fail("at least one agent is required");
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < agents.node.size(); ++i) {
    const Field f = agents.element(i);
    game.agents.push_back(parseAgent(f, game, map));
    const std::string& name = game.agents.back().name;
    if (index.count(name)) f.child("name").fail("duplicate agent name '" + name + "'");
    index[name] = static_cast<int>(i);
  }
  if (top.has("commonroad")) game.origin = scene_origin_fields::parse(top.child("commonroad"), index);
  if (top.has("couplings")) {
    const Field couplings = top.child("couplings");
    if (!couplings.node.IsNull()) {
      couplings.requireSequence();
      for (std::size_t c = 0; c < couplings.node.size(); ++c) parseCoupling(couplings.element(c), game, index);
    }
  }
  if (top.has("constraints")) {
    const Field constraints = top.child("constraints");
    if (!constraints.node.IsNull()) {
      constraints.requireSequence();
      for (std::size_t c = 0; c < constraints.node.size(); ++c)
        scenario_constraints::parseConstraint(constraints.element(c), game, index);
    }
  }
  if (top.has("solver")) parseSolverBlock(top.child("solver"), game);
  if (top.has("mpc")) parseMpcBlock(top.child("mpc"), game);
  checkWorkspaceSize(horizon, game);
  return game;
}

}  // namespace

static std::string sizeProblem(double bytes) {
  std::ostringstream msg;
  msg.precision(3);
  msg << "is too large: the solver would need about " << bytes / (1ull << 30) << " GiB (limit "
      << kMaxWorkspaceBytes / (1ull << 30) << " GiB)";
  return msg.str();
}

std::string workspaceSizeProblem(const Game& game) {
  const double n = game.stateDim(), m = game.controlDim();
  // Per step: gains, dynamics blocks (the nominal's and, linearizing in
  // rollouts, the candidate's), trajectories and derivatives (x3 for nominal,
  // candidate and result copies), plus a few dense n x n buffers.
  const double per_step = 8.0 * (m * n + 4.0 * n * n / std::max(1, game.agentCount()) + 3.0 * (n + m));
  // Plus iLQGames' own workspace: `pilqr solve` runs it on games that are not
  // potential games, `bench montecarlo` on every instance.
  double bytes = per_step * game.horizon + 8.0 * 8.0 * n * n + ilqGamesWorkspaceBytes(game);
  if (bytes <= kMaxWorkspaceBytes) return "";
  // A game solved group by group (pilqr/decomposition/decomposed_solve.hpp, docs/scaling.md) needs its largest group's workspace.
  // (The joint trajectories it keeps, and the rollout this check makes, must fit first.)
  const double joint_trajectories = 8.0 * 4.0 * (n + m) * game.horizon;
  if (joint_trajectories > kMaxWorkspaceBytes) return sizeProblem(bytes);
  if (const std::vector<int> group = largestInitialComponent(game); !group.empty()) {
    double gn = 0.0, gm = 0.0;
    for (int a : group) gn += game.agents[a].dynamics->stateDim(), gm += game.agents[a].dynamics->controlDim();
    bytes = joint_trajectories + 8.0 * (gm * gn + 2.0 * gn * gn / group.size() + 3.0 * (gn + gm)) * game.horizon +
            64.0 * gn * gn;
    if (bytes <= kMaxWorkspaceBytes) return "";
  }
  return sizeProblem(bytes);
}

Game loadScenarioString(const std::string& yaml_text, const std::string& source,
                        std::vector<std::string>* warnings) {
  Game game = loadScenarioString(yaml_text, source);
  if (warnings) *warnings = scenarioWarnings(game);
  return game;
}

Game loadScenarioFile(const std::string& path, std::vector<std::string>* warnings) {
  Game game = loadScenarioFile(path);
  if (warnings) *warnings = scenarioWarnings(game);
  return game;
}

Game loadScenarioString(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source, e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
  if (root.IsNull())
    throw InputError(source, 0, "", "the scenario is empty (expected a YAML mapping with dt, horizon and agents)");
  try {
    yaml_fields::rejectDuplicateKeys(root, source);
    return parseGame(root, source);
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.mark.line + 1, "", "malformed YAML: " + e.msg);
  }
}

Game loadScenarioFile(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error))
    throw InputError(path, 0, "", "is a directory, not a scenario file");
  if (!std::filesystem::exists(path, error)) throw InputError(path, 0, "", "no such scenario file");
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open scenario file (permission denied?)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return loadScenarioString(buffer.str(), path);
}

}  // namespace pilqr
