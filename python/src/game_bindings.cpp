// SPDX-License-Identifier: BSD-3-Clause
// Games and dynamics models: loading scenarios, inspecting games, built-in
// and Python-defined models.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <sstream>

#include "bindings.hpp"
#include "pilqr/constraints/constraint_registry.hpp"
#include "pilqr/solver/solver_option_table.hpp"
#include "pilqr/dynamics/registry.hpp"
#include "pilqr/io/input_error.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/io/scenario_warnings.hpp"
#include "pilqr/solve/solve_game.hpp"
#include "python_dynamics.hpp"

namespace pilqr::python {
namespace {

// The scenario loader's workspace limit, re-checked after a Python model
// replaces a stand-in, since the joint dimensions change.
void checkWorkspaceSize(const Game& game) {
  const std::string problem = workspaceSizeProblem(game);
  if (!problem.empty()) throw InputError("", 0, "horizon", problem);
}

std::shared_ptr<DynamicsModel> mutableModel(const std::shared_ptr<const DynamicsModel>& model) {
  return std::const_pointer_cast<DynamicsModel>(model);
}

void requireSize(const DynamicsModel& model, const Vector& v, int dim, const char* what) {
  if (v.size() != dim)
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(v.size()) + " entries, but dynamics '" +
                                std::string(model.name()) + "' has " + std::to_string(dim));
}

py::dict agentDict(const Game& game, int i) {
  const Agent& a = game.agents.at(i);
  py::dict d;
  d["name"] = a.name;
  d["dynamics"] = a.dynamics_name;
  d["params"] = a.params;
  d["model"] = mutableModel(a.dynamics);
  d["x0"] = a.x0;
  d["goal"] = a.tracking.goal;
  d["u_ref"] = a.tracking.u_ref;
  d["Q"] = a.tracking.Q;
  d["R"] = a.tracking.R;
  d["Qf"] = a.tracking.Qf;
  py::list cost_types;  // the types of the agent's `costs:` terms
  for (const auto& term : a.costs) cost_types.append(std::string(term->type()));
  d["costs"] = cost_types;
  d["state_dim"] = a.dynamics->stateDim();
  d["control_dim"] = a.dynamics->controlDim();
  d["position_dim"] = a.dynamics->positionDim();
  // Bounds: None when the scenario sets none, else full-length arrays (+-inf where unbounded).
  auto bound = [](const Vector& v) { return v.size() ? py::cast(v) : py::none(); };
  d["u_min"] = bound(a.u_min);
  d["u_max"] = bound(a.u_max);
  d["x_min"] = bound(a.x_min);
  d["x_max"] = bound(a.x_max);
  // The plant noise's factors per entry (scenario noise_scale): None where the scenario sets none.
  d["state_noise_scale"] = bound(a.state_noise_scale);
  d["input_noise_scale"] = bound(a.input_noise_scale);
  d["state_offset"] = game.stateOffset(i);
  d["control_offset"] = game.controlOffset(i);
  return d;
}

py::dict couplingDict(const Game& game, const Coupling& c) {
  py::dict d;
  d["type"] = "proximity";
  d["agents"] = py::make_tuple(game.agents[c.first].name, game.agents[c.second].name);
  d["first"] = c.first;
  d["second"] = c.second;
  d["d_prox"] = c.reach();
  d["dim"] = c.dim;
  d["weight_first"] = c.weight_first;
  d["weight_second"] = c.weight_second;
  d["symmetric"] = c.symmetric();
  return d;
}

// A field's value: a number, a name, a vector (a list of numbers, as an
// array) or a list of them.
py::object pythonValue(const TermValue& v) {
  switch (v.kind) {
    case TermValue::Kind::kNumber: return py::float_(v.number);
    case TermValue::Kind::kText: return py::str(v.text);
    case TermValue::Kind::kList: break;
  }
  bool numbers = true;
  for (const TermValue& e : v.list) numbers = numbers && e.kind == TermValue::Kind::kNumber;
  if (numbers) {
    Vector out(static_cast<Eigen::Index>(v.list.size()));
    for (std::size_t e = 0; e < v.list.size(); ++e) out(static_cast<Eigen::Index>(e)) = v.list[e].number;
    return py::cast(out);
  }
  py::list out;
  for (const TermValue& e : v.list) out.append(pythonValue(e));
  return out;
}

void addFields(py::dict& d, const TermArguments& args) {
  for (const std::string& key : args.keys()) d[key.c_str()] = pythonValue(args.value(key));
}

std::vector<std::string> agentNames(const Game& game, const std::vector<int>& agents) {
  std::vector<std::string> names;
  for (int i : agents) names.push_back(game.agents[i].name);
  return names;
}

// One entry of the scenario's `constraints:` list, in its own words (its
// fields as loaded), with the units of its violation and the geometry it
// declares for drawing (pilqr/constraints/constraint_shape.hpp).
py::dict constraintDict(const Game& game, const Constraint& c) {
  py::dict d;
  d["type"] = std::string(c.type());
  d["agents"] = agentNames(game, c.agents());
  d["agent_indices"] = c.agents();
  addFields(d, c.arguments());
  d["units"] = std::string(c.units());
  py::list geometry;
  for (const ConstraintShape& shape : c.geometry()) {
    py::dict g;
    g["shape"] = shape.kind;
    g["agents"] = agentNames(game, shape.agents);
    g["agent_indices"] = shape.agents;
    addFields(g, shape.fields);
    geometry.append(g);
  }
  d["geometry"] = geometry;
  return d;
}

template <class T>
py::object optionalObject(const std::optional<T>& v) {
  return v ? py::cast(*v) : py::none();
}

}  // namespace

void registerGame(py::module_& m) {
  py::class_<DynamicsModel, std::shared_ptr<DynamicsModel>>(
      m, "Dynamics", "A continuous-time dynamics model x' = f(x, u) (built-in or Python-defined)")
      .def_property_readonly("name", [](const DynamicsModel& d) { return std::string(d.name()); })
      .def_property_readonly("state_dim", &DynamicsModel::stateDim)
      .def_property_readonly("control_dim", &DynamicsModel::controlDim)
      .def_property_readonly("position_dim", &DynamicsModel::positionDim)
      .def_property_readonly("is_python",
                             [](const DynamicsModel& d) { return dynamic_cast<const PythonDynamics*>(&d) != nullptr; })
      .def(
          "evaluate",
          [](const DynamicsModel& d, const Vector& x, const Vector& u) {
            requireSize(d, x, d.stateDim(), "x");
            requireSize(d, u, d.controlDim(), "u");
            Vector xdot(d.stateDim());
            d.evaluate(x, u, xdot);
            return xdot;
          },
          py::arg("x"), py::arg("u"), "xdot = f(x, u)")
      .def(
          "jacobians",
          [](const DynamicsModel& d, const Vector& x, const Vector& u) {
            requireSize(d, x, d.stateDim(), "x");
            requireSize(d, u, d.controlDim(), "u");
            Matrix fx(d.stateDim(), d.stateDim()), fu(d.stateDim(), d.controlDim());
            d.jacobians(x, u, fx, fu);
            return py::make_tuple(fx, fu);
          },
          py::arg("x"), py::arg("u"), "(df/dx, df/du) at (x, u)")
      .def("__repr__", [](const DynamicsModel& d) {
        return "<pilqr.Dynamics '" + std::string(d.name()) + "' nx=" + std::to_string(d.stateDim()) +
               " nu=" + std::to_string(d.controlDim()) + ">";
      });

  py::class_<PythonDynamics, DynamicsModel, std::shared_ptr<PythonDynamics>>(
      m, "PythonDynamics",
      "A model given by Python callables f(x, u) -> xdot and optionally jacobians(x, u) -> (fx, fu)")
      .def(py::init<py::object, int, int, int, py::object, std::string>(), py::arg("f"), py::arg("state_dim"),
           py::arg("control_dim"), py::arg("position_dim") = 2, py::arg("jacobians") = py::none(),
           py::arg("name") = "python")
      .def_property_readonly("f", &PythonDynamics::function)
      .def_property_readonly("jacobians_function", &PythonDynamics::jacobianFunction);

  m.def(
      "make_dynamics",
      [](const std::string& name, const ModelParams& params) { return mutableModel(makeDynamics(name, params)); },
      py::arg("name"), py::arg("params") = ModelParams{});
  m.def("dynamics_names", &dynamicsNames);
  m.def(
      "constraint_types",
      [] {
        py::list out;
        for (const auto& t : constraintTypes()) {
          py::dict d;
          d["name"] = std::string(t.name);
          d["summary"] = std::string(t.summary);
          d["min_agents"] = t.min_agents;
          out.append(d);
        }
        return out;
      },
      "The registered constraint types (docs/constraints.md): name, summary, min_agents");
  m.def("dynamics_parameter_defaults", &dynamicsParameterDefaults, py::arg("name"));

  py::class_<Game>(m, "Game", "A multi-agent game (load_scenario, make_game or game_from_dict)")
      .def_property_readonly("name", [](const Game& g) { return g.name; })
      .def_property_readonly("dt", [](const Game& g) { return g.dt; })
      .def_property_readonly("horizon", [](const Game& g) { return g.horizon; })
      .def_property_readonly("integrator", [](const Game& g) { return std::string(integratorName(g.integrator)); })
      .def_property_readonly("agent_count", &Game::agentCount)
      .def_property_readonly("agent_names",
                             [](const Game& g) {
                               std::vector<std::string> names;
                               for (const auto& a : g.agents) names.push_back(a.name);
                               return names;
                             })
      .def_property_readonly("state_dim", &Game::stateDim)
      .def_property_readonly("control_dim", &Game::controlDim)
      .def_property_readonly("initial_state", &Game::jointInitialState)
      .def("agent", &agentDict, py::arg("index"))
      .def_property_readonly("couplings",
                             [](const Game& g) {
                               py::list out;
                               for (const auto& c : g.couplings) out.append(couplingDict(g, c));
                               return out;
                             })
      .def_property_readonly("constraints",
                             [](const Game& g) {
                               py::list out;
                               for (const auto& c : g.constraints) out.append(constraintDict(g, *c));
                               return out;
                             })
      .def_property_readonly("constrained", &Game::constrained,
                             "Any bound or hard constraint: a generalized Nash problem")
      .def_property_readonly("is_potential", [](const Game& g) { return checkPotential(g).is_potential; })
      .def_property_readonly("potential_violations", [](const Game& g) { return checkPotential(g).violations; })
      .def_property_readonly("has_python_dynamics", &hasPythonDynamics)
      .def_property_readonly("solver_defaults",
                             [](const Game& g) {
                               py::dict d;
                               d["max_iterations"] = optionalObject(g.solver_defaults.max_iterations);
                               d["tolerance"] = optionalObject(g.solver_defaults.tolerance);
                               // Every further option the scenario's solver block sets, typed.
                               for (const auto& [name, value] : g.solver_defaults.settings) {
                                 const SolverOptionSpec* spec = findSolverOption(name);
                                 if (!spec || name == "max_iterations" || name == "tolerance") continue;
                                 if (spec->kind == OptionKind::kFlag) d[name.c_str()] = value != 0.0;
                                 else if (spec->kind == OptionKind::kInteger) d[name.c_str()] = static_cast<int>(value);
                                 else d[name.c_str()] = value;
                               }
                               return d;
                             })
      .def_property_readonly("mpc_defaults",
                             [](const Game& g) {
                               const MpcDefaults& m = g.mpc_defaults;
                               py::dict d;
                               d["horizon_steps"] = optionalObject(m.horizon_steps);
                               d["duration"] = optionalObject(m.duration);
                               d["noise"] = optionalObject(m.noise);
                               d["noise_model"] = m.noise_model ? py::object(py::str(noiseModelName(*m.noise_model)))
                                                                : py::object(py::none());
                               d["seed"] = optionalObject(m.seed);
                               d["rate"] = optionalObject(m.rate);
                               d["goal_tolerance"] = optionalObject(m.goal_tolerance);
                               return d;
                             })
      .def("symmetrized", &symmetrized, "The game with each pair's two weights replaced by their mean")
      .def("__copy__", [](const Game& g) { return Game(g); })
      .def("__deepcopy__", [](const Game& g, py::dict) { return Game(g); }, py::arg("memo"))
      .def("__repr__", [](const Game& g) {
        std::ostringstream out;
        out << "<pilqr.Game '" << g.name << "': " << g.agentCount() << " agents, " << g.couplings.size()
            << " couplings, horizon " << g.horizon << " x dt " << g.dt << ", "
            << (checkPotential(g).is_potential ? "potential game" : "not a potential game") << ">";
        return out.str();
      });

  m.def("load_scenario_file", [](const std::string& path) { return loadScenarioFile(path); }, py::arg("path"));
  m.def(
      "load_scenario_string", [](const std::string& text, const std::string& source) { return loadScenarioString(text, source); },
      py::arg("text"), py::arg("source") = "<string>");
  m.def("scenario_warnings", &scenarioWarnings, py::arg("game"),
        "One line per start outside its bounds, inside an obstacle, behind a wall or closer than a min_distance");

  // A copy of `game` with agent `index`'s model (and its vectors and weights)
  // replaced: how games with Python models are assembled after the loader has
  // validated everything else with a built-in stand-in. The arguments are
  // validated by the Python side (pilqr/_game.py).
  m.def(
      "with_agent_model",
      [](const Game& game, int index, std::shared_ptr<DynamicsModel> model, const std::string& dynamics_name,
         const Vector& x0, const Vector& goal, const Vector& u_ref, const Matrix& Q, const Matrix& R,
         const Matrix& Qf, const Vector& u_min, const Vector& u_max, const Vector& x_min, const Vector& x_max) {
        if (index < 0 || index >= game.agentCount()) throw std::out_of_range("agent index out of range");
        if (!model) throw std::invalid_argument("model must not be None");
        const int nx = model->stateDim(), nu = model->controlDim();
        if (x0.size() != nx || goal.size() != nx || u_ref.size() != nu || Q.rows() != nx || Q.cols() != nx ||
            R.rows() != nu || R.cols() != nu || Qf.rows() != nx || Qf.cols() != nx)
          throw std::invalid_argument("with_agent_model: sizes do not match the model");
        // Bounds: empty (none) or of the model's sizes, both sides alike.
        if (u_min.size() != u_max.size() || x_min.size() != x_max.size() || (u_min.size() && u_min.size() != nu) ||
            (x_min.size() && x_min.size() != nx))
          throw std::invalid_argument("with_agent_model: bounds do not match the model");
        Game out = game;
        Agent& a = out.agents[index];
        a.dynamics = model;
        a.dynamics_name = dynamics_name;
        a.params.clear();
        a.x0 = x0;
        a.tracking.goal = goal;
        a.tracking.u_ref = u_ref;
        a.tracking.Q = Q;
        a.tracking.R = R;
        a.tracking.Qf = Qf;
        a.u_min = u_min;
        a.u_max = u_max;
        a.x_min = x_min;
        a.x_max = x_max;
        for (auto& c : out.couplings)
          c.dim = proximityDim(*out.agents[c.first].dynamics, *out.agents[c.second].dynamics);
        // The constraints on this agent, made again for its model (its dimensions).
        const ConstraintContext context = constraintContext(out);
        for (std::size_t c = 0; c < out.constraints.size(); ++c) {
          const ConstraintPtr& old_constraint = out.constraints[c];
          const auto& agents = old_constraint->agents();
          if (!std::binary_search(agents.begin(), agents.end(), index)) continue;
          try {
            out.constraints[c] =
                makeConstraint(old_constraint->type(), old_constraint->arguments(), agents, context);
          } catch (const TermArgumentError& e) {
            throw InputError("", 0, "constraints[" + std::to_string(c) + "]." + e.key(), e.what());
          }
        }
        checkWorkspaceSize(out);
        return out;
      },
      py::arg("game"), py::arg("index"), py::arg("model"), py::arg("dynamics_name"), py::arg("x0"), py::arg("goal"),
      py::arg("u_ref"), py::arg("Q"), py::arg("R"), py::arg("Qf"), py::arg("u_min") = Vector(),
      py::arg("u_max") = Vector(), py::arg("x_min") = Vector(), py::arg("x_max") = Vector());
}

}  // namespace pilqr::python
