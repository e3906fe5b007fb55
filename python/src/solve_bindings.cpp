// SPDX-License-Identifier: BSD-3-Clause
// Solving, certifying and running games in closed loop. Every C++ solve
// runs without the GIL; a Python model's callbacks take it for each call.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "bindings.hpp"
#include "pilqr/core/closest_name.hpp"
#include "pilqr/io/result_json.hpp"
#include "pilqr/io/result_reader.hpp"
#include "pilqr/io/run_json.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/games/local_certificate.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/solve/solve_game.hpp"
#include "pilqr/solver/solver_option_table.hpp"
#include "python_dynamics.hpp"
#include "signal_stop.hpp"

namespace pilqr::python {
namespace {

// Runs f without the GIL. A Python model's callbacks take it for each call
// (python_dynamics.cpp), so they also run from the decomposition's worker
// threads: holding it here would deadlock them against this thread's join.
template <class F>
auto withoutGil(const Game&, F&& f) {
  py::gil_scoped_release release;
  return f();
}

// Agent index check before any offset arithmetic (IndexError in Python).
int agentIndex(const Game& game, int i) {
  if (i < 0 || i >= game.agentCount())
    throw py::index_error("agent index " + std::to_string(i) + " out of range (" +
                          std::to_string(game.agentCount()) + " agents)");
  return i;
}

py::object finiteOrNone(double v) { return std::isfinite(v) ? py::cast(v) : py::none(); }

// Rows k of agent i's block of a joint trajectory, as a C-ordered (rows, dim) array.
py::array_t<double> agentRows(const std::vector<Vector>& rows, int offset, int dim) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(dim)});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t k = 0; k < rows.size(); ++k)
    for (int j = 0; j < dim; ++j) a(static_cast<py::ssize_t>(k), j) = rows[k](offset + j);
  return out;
}

py::array_t<double> jointRows(const std::vector<Vector>& rows, int dim) { return agentRows(rows, 0, dim); }

std::string scientific(double value, int digits = 2) {
  std::ostringstream out;
  out << std::scientific << std::setprecision(digits) << value;
  return out.str();
}

template <class Enum>
Enum parseChoice(const std::string& what, const std::string& value, std::optional<Enum> parsed, const char* known) {
  if (!parsed) throw std::invalid_argument(what + " must be one of " + known + ", got '" + value + "'");
  return *parsed;
}

struct Solution {
  GameSolution solution;
  std::optional<NashCertificate> nash;
  bool interrupted = false;  // Ctrl-C stopped the solve: Python raises pilqr.Interrupted with it
};

// One agent's part of a certificate, as Python sees it (gap None: no evidence).
py::dict agentCertificateDict(const std::string& name, const AgentCertificate& a, double tolerance) {
  py::dict d;
  d["name"] = name;
  d["cost"] = a.cost;
  d["best_response_cost"] = a.best_response_cost;
  d["gap"] = finiteOrNone(a.gap);
  d["gradient_norm"] = a.gradient_norm;
  d["best_response_status"] = std::string(statusName(a.best_response_status));
  d["best_response_ok"] = a.best_response_ok;
  d["ok"] = a.passes(tolerance);
  return d;
}

py::dict nashDict(const Game& game, const NashCertificate& nash) {
  const NashVerdict verdict = nashVerdict(game, nash);
  py::list gap, grad, agents;
  for (std::size_t i = 0; i < nash.agents.size(); ++i) {
    const AgentCertificate& a = nash.agents[i];
    gap.append(finiteOrNone(a.gap));
    grad.append(finiteOrNone(a.gradient_norm));
    agents.append(agentCertificateDict(game.agents[i].name, a, verdict.tolerance));
  }
  py::dict out;
  out["gap"] = gap;
  out["grad"] = grad;
  out["max_gap"] = finiteOrNone(verdict.max_gap);
  out["agents"] = agents;
  out["generalized"] = nash.generalized;
  out["holds"] = verdict.holds;
  out["tolerance"] = verdict.tolerance;
  out["verdict"] = verdict.text;
  return out;
}

// The CLI's `pilqr verify` on a parsed result: certify the rollout of the
// reported controls, warn about reported states that differ from it.
py::dict certify(const Game& game, const Trajectory& reported, std::vector<std::string> warnings, double tolerance,
                 const std::string& what) {
  constexpr double kStateMismatch = 1e-6;  // as `pilqr verify`
  if (!(tolerance >= 0.0)) throw std::invalid_argument("tolerance must be non-negative");
  struct Outcome {
    Trajectory trajectory;
    double deviation = 0.0;
    int deviation_agent = 0, deviation_step = 0, diverged_at = -1;
    std::optional<NashCertificate> certificate;
  };
  const Outcome o = withoutGil(game, [&] {
    Outcome o;
    o.trajectory.u = reported.u;
    o.trajectory.x = rollout(game, o.trajectory.u);
    for (std::size_t k = 0; k < reported.x.size(); ++k)
      for (int i = 0; i < game.agentCount(); ++i) {
        const int off = game.stateOffset(i), n = game.agents[i].dynamics->stateDim();
        const double e = (reported.x[k].segment(off, n) - o.trajectory.x[k].segment(off, n)).cwiseAbs().maxCoeff();
        if (!(e <= o.deviation) && !std::isnan(o.deviation)) {
          o.deviation = e;
          o.deviation_agent = i;
          o.deviation_step = static_cast<int>(k);
        }
      }
    for (std::size_t k = 0; k < o.trajectory.x.size() && o.diverged_at < 0; ++k)
      if (!o.trajectory.x[k].allFinite()) o.diverged_at = static_cast<int>(k);
    if (o.diverged_at < 0) o.certificate = certifyNashAtScale(game, o.trajectory, defaultCertificateOptions());
    return o;
  });
  if (!(o.deviation <= kStateMismatch)) {
    std::ostringstream line;
    line << "reported states differ from the rollout of the reported controls by " << scientific(o.deviation)
         << " (max abs, at agent '" << game.agents[o.deviation_agent].name << "' step " << o.deviation_step
         << "); the certificate uses the rollout";
    warnings.push_back(line.str());
  }
  py::dict out;
  out["tolerance"] = tolerance;
  out["warnings"] = warnings;
  out["generalized"] = game.constrained();  // bounds or shared constraints: a generalized Nash certificate
  // The certified trajectory: the rollout of the reported controls.
  py::list states, controls;
  for (int i = 0; i < game.agentCount(); ++i) {
    states.append(agentRows(o.trajectory.x, game.stateOffset(i), game.agents[i].dynamics->stateDim()));
    controls.append(agentRows(o.trajectory.u, game.controlOffset(i), game.agents[i].dynamics->controlDim()));
  }
  out["states"] = states;
  out["controls"] = controls;
  out["source"] = what;
  if (o.diverged_at >= 0) {
    out["diverged_at"] = o.diverged_at;
    out["agents"] = py::list();
    out["max_gap"] = py::none();
    out["failing"] = py::list();
    out["is_nash"] = false;
    out["verdict"] = "not verified: the rollout of the reported controls is not finite at step " +
                     std::to_string(o.diverged_at);
    return out;
  }
  out["diverged_at"] = py::none();
  const NashCertificate& c = *o.certificate;
  const NashVerdict verdict = nashVerdict(game, c, tolerance);
  py::list agents, failing;
  for (int i = 0; i < game.agentCount(); ++i) agents.append(agentCertificateDict(game.agents[i].name, c.agents[i], tolerance));
  for (int i : verdict.failing) failing.append(game.agents[i].name);
  out["agents"] = agents;
  out["max_gap"] = finiteOrNone(verdict.max_gap);
  out["failing"] = failing;
  out["is_nash"] = verdict.holds;
  out["verdict"] = verdict.text;
  return out;
}

struct ClosedLoopRun {
  Game game;
  MpcRun run;
};

}  // namespace

// Defaults < the scenario's solver block < max_iterations / tolerance <
// `options` (a dict keyed by the solver option table's names).
SolverOptions solverOptions(const Game& game, std::optional<int> max_iterations, std::optional<double> tolerance,
                            const py::object& extra) {
  SolverOptions o;
  applySolverSettings(game.solver_defaults.settings, o);
  SolverSettings given;
  if (max_iterations) given["max_iterations"] = *max_iterations;
  if (tolerance) given["tolerance"] = *tolerance;
  if (!extra.is_none()) {
    if (!py::isinstance<py::dict>(extra)) throw py::type_error("options must be a dict of solver options");
    for (const auto& [key_handle, value] : extra.cast<py::dict>()) {
      const std::string key = py::str(key_handle);
      const SolverOptionSpec* spec = findSolverOption(key);
      if (!spec) {
        std::set<std::string> names;
        std::string known;
        for (const auto& s : solverOptionTable()) {
          names.insert(s.name);
          known += (known.empty() ? "" : ", ") + std::string(s.name);
        }
        const std::string hint = closestName(key, names);
        throw std::invalid_argument("unknown solver option '" + key + "'" +
                                    (hint.empty() ? "" : " (did you mean '" + hint + "'?)") + " (known: " + known + ")");
      }
      const bool is_bool = py::isinstance<py::bool_>(value);
      if ((spec->kind == OptionKind::kFlag) != is_bool || (!py::isinstance<py::float_>(value) && !py::isinstance<py::int_>(value)))
        throw std::invalid_argument(key + ": expected " + solverOptionProblem(*spec, NAN) + ", got " +
                                    std::string(py::repr(value)));
      given[key] = value.cast<double>();
    }
  }
  for (const auto& [key, value] : given) {
    const std::string problem = solverOptionProblem(*findSolverOption(key), value);
    if (!problem.empty()) {
      std::ostringstream got;
      got << value;
      throw std::invalid_argument(key + ": expected " + problem + ", got " + got.str());
    }
  }
  applySolverSettings(given, o);
  return o;
}

void registerSolve(py::module_& m) {
  py::class_<Solution>(m, "Solution", "The outcome of solve(): the solved game, the trajectory and its figures")
      .def_property_readonly("game", [](const Solution& s) { return s.solution.game; })
      .def_property_readonly("status", [](const Solution& s) { return std::string(statusName(s.solution.result.status)); })
      .def_property_readonly("converged", [](const Solution& s) { return s.solution.result.converged(); })
      .def_property_readonly("interrupted", [](const Solution& s) { return s.interrupted; })
      .def_property_readonly("iterations", [](const Solution& s) { return s.solution.result.iterations; })
      .def_property_readonly("stationarity",
                             [](const Solution& s) { return finiteOrNone(s.solution.result.stationarity); })
      .def_property_readonly("solve_time_ms", [](const Solution& s) { return s.solution.result.solve_time_ms; })
      .def_property_readonly("objective", [](const Solution& s) { return s.solution.result.cost; })
      .def_property_readonly("backward_passes", [](const Solution& s) { return s.solution.result.backward_passes; })
      .def_property_readonly("forward_passes", [](const Solution& s) { return s.solution.result.forward_passes; })
      .def_property_readonly("separable_steps", [](const Solution& s) { return s.solution.result.separable_steps; })
      .def_property_readonly("solver", [](const Solution& s) { return s.solution.solver; })
      .def_property_readonly("equilibrium",
                             [](const Solution& s) -> py::object {
                               if (!s.solution.equilibrium) return py::none();
                               return py::str(std::string(equilibriumName(*s.solution.equilibrium)));
                             })
      .def_property_readonly("symmetrized", [](const Solution& s) { return s.solution.symmetrized; })
      .def_property_readonly("has_equilibria", [](const Solution& s) { return s.solution.equilibria.has_value(); })
      .def_property_readonly("warm_start",
                             [](const Solution& s) -> py::object {
                               if (s.solution.warm_start == WarmStart::kPotential) return py::str("potential");
                               return py::none();
                             })
      .def_property_readonly("warm_start_time_ms", [](const Solution& s) { return s.solution.warm_start_time_ms; })
      .def_property_readonly("potential",
                             [](const Solution& s) -> py::object {
                               const Game& g = s.solution.game;
                               if (!checkPotential(g).is_potential) return py::none();
                               return py::cast(potentialCost(g, s.solution.result.trajectory));
                             })
      .def_property_readonly("min_distance",
                             [](const Solution& s) {
                               return finiteOrNone(minPairDistance(s.solution.game, s.solution.result.trajectory.x));
                             })
      .def_property_readonly("agent_costs",
                             [](const Solution& s) { return agentCosts(s.solution.game, s.solution.result.trajectory); })
      .def(
          "states",
          [](const Solution& s, int i) {
            const Game& g = s.solution.game;
            agentIndex(g, i);
            return agentRows(s.solution.result.trajectory.x, g.stateOffset(i), g.agents.at(i).dynamics->stateDim());
          },
          py::arg("agent"))
      .def(
          "controls",
          [](const Solution& s, int i) {
            const Game& g = s.solution.game;
            agentIndex(g, i);
            return agentRows(s.solution.result.trajectory.u, g.controlOffset(i),
                             g.agents.at(i).dynamics->controlDim());
          },
          py::arg("agent"))
      .def(
          "gains",
          [](const Solution& s, int i) {
            const Game& g = s.solution.game;
            agentIndex(g, i);
            const int nu = g.agents.at(i).dynamics->controlDim(), n = g.stateDim(), o = g.controlOffset(i);
            const auto& gains = s.solution.result.gains;
            py::array_t<double> out({static_cast<py::ssize_t>(gains.size()), static_cast<py::ssize_t>(nu),
                                     static_cast<py::ssize_t>(n)});
            auto a = out.mutable_unchecked<3>();
            for (std::size_t k = 0; k < gains.size(); ++k)
              for (int r = 0; r < nu; ++r)
                for (int c = 0; c < n; ++c) a(static_cast<py::ssize_t>(k), r, c) = gains[k](o + r, c);
            return out;
          },
          py::arg("agent"))
      .def_property_readonly("joint_states",
                             [](const Solution& s) {
                               return jointRows(s.solution.result.trajectory.x, s.solution.game.stateDim());
                             })
      .def_property_readonly("joint_controls",
                             [](const Solution& s) {
                               return jointRows(s.solution.result.trajectory.u, s.solution.game.controlDim());
                             })
      .def_property_readonly("log",
                             [](const Solution& s) {
                               py::list out;
                               for (const auto& r : s.solution.result.log) {
                                 py::dict d;
                                 d["iteration"] = r.iteration;
                                 d["cost"] = r.cost;
                                 d["regularization"] = r.regularization;
                                 d["step_size"] = r.step_size;
                                 d["expected_decrease"] = r.expected_decrease;
                                 d["time_ms"] = r.time_ms;
                                 out.append(d);
                               }
                               return out;
                             })
      .def_property_readonly("nash",
                             [](const Solution& s) -> py::object {
                               if (!s.nash) return py::none();
                               return nashDict(s.solution.game, *s.nash);
                             })
      .def(
          "to_json",
          [](const Solution& s, bool gains, bool log) {
            ResultJsonOptions o;  // as `pilqr solve -o`
            o.solver = s.solution.solver;
            if (s.solution.equilibrium) o.equilibrium = equilibriumName(*s.solution.equilibrium);
            o.symmetrized = s.solution.symmetrized;
            if (s.solution.warm_start == WarmStart::kPotential) o.warm_start = "potential";
            o.include_gains = gains;
            o.include_log = log;
            o.nash = s.nash ? &*s.nash : nullptr;
            o.decomposition = s.solution.decomposition ? &*s.solution.decomposition : nullptr;
            if (s.solution.equilibria) {  // as `pilqr solve --equilibria`
              o.equilibria = &*s.solution.equilibria;
              o.selection = s.solution.selection;
              o.selected = s.solution.selected;
            }
            return resultToJson(s.solution.game, s.solution.result, o);
          },
          py::arg("gains") = false, py::arg("log") = true);

  m.def(
      "solver_option_table",
      [] {
        py::list rows;
        for (const auto& spec : solverOptionTable()) {
          py::dict row;
          row["name"] = spec.name;
          row["description"] = spec.description;
          row["kind"] = spec.kind == OptionKind::kFlag ? "bool" : spec.kind == OptionKind::kInteger ? "int" : "float";
          const double d = getSolverOption(spec, SolverOptions{});
          if (spec.kind == OptionKind::kFlag) row["default"] = d != 0.0;
          else if (spec.kind == OptionKind::kInteger) row["default"] = static_cast<int>(d);
          else row["default"] = d;
          row["flag"] = solverOptionFlag(spec);
          rows.append(row);
        }
        return rows;
      },
      "Every solver option: name, description, kind, default, CLI flag");

  m.def(
      "solve",
      [](const Game& game, const std::string& solver, const std::string& equilibrium,
         const std::optional<std::string>& warm_start, bool symmetrize, bool verify,
         std::optional<int> max_iterations, std::optional<double> tolerance, const py::object& options,
         const std::optional<Matrix>& initial_controls, const std::string& mode, bool joint_step, int equilibria,
         const std::string& select, int select_agent, const std::optional<Matrix>& previous_states) {
        SolveRequest request;
        request.joint_step = joint_step;
        if (equilibria < 0) throw std::invalid_argument("equilibria must be a positive count (0: one solve), got " +
                                                        std::to_string(equilibria));
        request.equilibria = equilibria;
        request.selection.rule = parseChoice("select", select, parseSelectionRule(select),
                                             "lowest_potential, total_cost, agent:NAME, closest");
        request.selection.agent = select_agent;
        if (previous_states) {
          const Matrix& X = *previous_states;
          if (X.cols() != game.stateDim())
            throw InputError("", 0, "previous", "expected joint states of " + std::to_string(game.stateDim()) +
                                                    " entries per row, got " + std::to_string(X.cols()));
          if (!X.allFinite()) throw InputError("", 0, "previous", "states must be finite");
          for (Eigen::Index k = 0; k < X.rows(); ++k) request.selection.previous.push_back(X.row(k).transpose());
        }
        request.mode = parseChoice("mode", mode, parseSolveMode(mode), "centralized, decentralized");
        if (initial_controls) {
          const Matrix& U = *initial_controls;
          if (U.rows() != game.horizon || U.cols() != game.controlDim())
            throw InputError("", 0, "warm_start",
                             "expected " + std::to_string(game.horizon) + " x " + std::to_string(game.controlDim()) +
                                 " controls (horizon x joint control dimension), got " + std::to_string(U.rows()) +
                                 " x " + std::to_string(U.cols()));
          if (!U.allFinite()) throw InputError("", 0, "warm_start", "controls must be finite");
          for (Eigen::Index k = 0; k < U.rows(); ++k) request.initial_controls.push_back(U.row(k).transpose());
        }
        request.solver = parseChoice("solver", solver, parseSolverChoice(solver), "auto, potential_ilqr, ilqgames");
        request.equilibrium =
            parseChoice("equilibrium", equilibrium, parseEquilibrium(equilibrium), "open_loop, feedback");
        if (warm_start)
          request.warm_start = parseChoice("warm_start", *warm_start, parseWarmStart(*warm_start), "none, potential");
        request.symmetrize = symmetrize;
        request.options = solverOptions(game, max_iterations, tolerance, options);
        SignalStop stop;  // Ctrl-C ends the solve with its best iterate
        request.options->stop_request = &stop;
        Solution solved = withoutGil(game, [&] {
          Solution s;
          s.solution = solveGame(game, request);
          s.interrupted = stop.interrupted();
          if (verify && !s.interrupted)
            s.nash = certifyNashAtScale(s.solution.game, s.solution.result.trajectory, defaultCertificateOptions());
          return s;
        });
        stop.rethrowOther();
        return solved;
      },
      py::arg("game"), py::arg("solver") = "auto", py::arg("equilibrium") = "open_loop",
      py::arg("warm_start") = py::none(), py::arg("symmetrize") = false, py::arg("verify") = false,
      py::arg("max_iterations") = py::none(), py::arg("tolerance") = py::none(), py::arg("options") = py::none(),
      py::arg("initial_controls") = py::none(), py::arg("mode") = "centralized", py::arg("joint_step") = false,
      py::arg("equilibria") = 0, py::arg("select") = "lowest_potential", py::arg("select_agent") = -1,
      py::arg("previous_states") = py::none());

  m.def(
      "verify_file",
      [](const Game& game, const std::string& path, double tolerance) {
        std::vector<std::string> warnings;
        const Trajectory reported = readResultFile(path, game, &warnings);
        return certify(game, reported, warnings, tolerance, path);
      },
      py::arg("game"), py::arg("path"), py::arg("tolerance") = 1e-6);
  m.def(
      "verify_string",
      [](const Game& game, const std::string& text, const std::string& source, double tolerance) {
        std::vector<std::string> warnings;
        const Trajectory reported = readResultString(text, game, source, &warnings);
        return certify(game, reported, warnings, tolerance, source);
      },
      py::arg("game"), py::arg("text"), py::arg("source") = "<result>", py::arg("tolerance") = 1e-6);

  py::class_<ClosedLoopRun>(m, "ClosedLoopRun", "The outcome of mpc(): executed trajectory, plans and timings")
      .def_property_readonly("game", [](const ClosedLoopRun& r) { return r.game; })
      .def_property_readonly("dt", [](const ClosedLoopRun& r) { return r.run.dt; })
      .def_property_readonly("plant_dt", [](const ClosedLoopRun& r) { return r.run.plant_dt; })
      .def_property_readonly("plan_horizon", [](const ClosedLoopRun& r) { return r.run.plan_horizon; })
      .def_property_readonly("steps", [](const ClosedLoopRun& r) { return r.run.steps; })
      .def(
          "states",
          [](const ClosedLoopRun& r, int i) {
            agentIndex(r.game, i);
            return agentRows(r.run.states, r.game.stateOffset(i), r.game.agents.at(i).dynamics->stateDim());
          },
          py::arg("agent"))
      .def(
          "controls",
          [](const ClosedLoopRun& r, int i) {
            agentIndex(r.game, i);
            return agentRows(r.run.controls, r.game.controlOffset(i), r.game.agents.at(i).dynamics->controlDim());
          },
          py::arg("agent"))
      .def_property_readonly("joint_states",
                             [](const ClosedLoopRun& r) { return jointRows(r.run.states, r.game.stateDim()); })
      .def_property_readonly("joint_controls",
                             [](const ClosedLoopRun& r) { return jointRows(r.run.controls, r.game.controlDim()); })
      .def_property_readonly("plans",
                             [](const ClosedLoopRun& r) {
                               py::list out;
                               for (const auto& p : r.run.plans) {
                                 py::dict d;
                                 d["step"] = p.step;
                                 d["time"] = p.time;
                                 d["status"] = std::string(statusName(p.status));
                                 d["iterations"] = p.iterations;
                                 d["solve_time_ms"] = p.solve_time_ms;
                                 py::list states;
                                 for (int i = 0; i < r.game.agentCount(); ++i)
                                   states.append(agentRows(p.states, r.game.stateOffset(i),
                                                           r.game.agents[i].dynamics->stateDim()));
                                 d["states"] = states;
                                 out.append(d);
                               }
                               return out;
                             })
      .def_property_readonly("initial_plan",
                             [](const ClosedLoopRun& r) -> py::object {
                               if (!r.run.initial_plan) return py::none();
                               const MpcPlan& p = *r.run.initial_plan;
                               py::dict d;
                               d["status"] = std::string(statusName(p.status));
                               d["iterations"] = p.iterations;
                               d["solve_time_ms"] = p.solve_time_ms;
                               d["fallback"] = std::string(fallbackName(p.fallback));
                               return d;
                             })
      .def_property_readonly("constraint_backoff", [](const ClosedLoopRun& r) { return r.run.constraint_backoff; })
      .def_property_readonly("noise", [](const ClosedLoopRun& r) { return r.run.noise; })
      .def_property_readonly("noise_model", [](const ClosedLoopRun& r) { return noiseModelName(r.run.noise_model); })
      .def_property_readonly("solve_times_ms", [](const ClosedLoopRun& r) { return r.run.solve_times_ms; })
      .def_property_readonly("iterations", [](const ClosedLoopRun& r) { return r.run.iterations; })
      .def_property_readonly("failed_steps", [](const ClosedLoopRun& r) { return r.run.failed_steps; })
      .def_property_readonly("topology_switches", [](const ClosedLoopRun& r) { return r.run.topology_switches; })
      .def_property_readonly("infeasible_steps", [](const ClosedLoopRun& r) { return r.run.infeasible_steps; })
      .def_property_readonly("min_distance", [](const ClosedLoopRun& r) { return finiteOrNone(r.run.min_distance); })
      .def_property_readonly("reached_goal",
                             [](const ClosedLoopRun& r) {
                               std::vector<bool> out(r.run.reached_goal.begin(), r.run.reached_goal.end());
                               return out;
                             })
      .def_property_readonly("solve_time_summary",
                             [](const ClosedLoopRun& r) {
                               const SolveTimeSummary t = summarizeSolveTimes(r.run.solve_times_ms);
                               py::dict d;
                               d["median"] = t.median;
                               d["p99"] = t.p99;
                               d["max"] = t.max;
                               return d;
                             })
      .def("to_json", [](const ClosedLoopRun& r) { return runToJson(r.game, r.run); });

  m.def(
      "run_closed_loop",
      [](const Game& game, int plan_horizon, double duration, std::optional<double> rate, double noise,
         unsigned seed, double goal_tolerance, bool record_plans, bool warm_start, double plant_time_scale,
         std::optional<int> max_iterations, std::optional<double> tolerance, const py::object& options,
         const py::object& on_waypoint, const py::object& progress, int equilibria, double switch_margin,
         bool initial_plan, double initial_time_budget, std::optional<double> constraint_backoff,
         const std::string& noise_model) {
        MpcOptions o;
        const std::optional<NoiseModel> model = noiseModelFromName(noise_model);
        if (!model) throw std::invalid_argument(std::string("noise_model must be ") + kNoiseModelChoices + ", got '" +
                                                noise_model + "'");
        o.noise_model = *model;
        if (!(initial_time_budget >= 0.0) || !std::isfinite(initial_time_budget))
          throw std::invalid_argument("initial_time_budget must be a non-negative number of seconds");
        if (constraint_backoff && (!(*constraint_backoff >= 0.0) || !std::isfinite(*constraint_backoff)))
          throw std::invalid_argument("constraint_backoff must be a non-negative distance (m)");
        o.initial_plan = initial_plan;
        o.initial_time_budget = initial_time_budget;
        o.constraint_backoff = constraint_backoff;
        if (equilibria < 0) throw std::invalid_argument("equilibria must be a positive count, got " + std::to_string(equilibria));
        if (!(switch_margin >= 0.0)) throw std::invalid_argument("switch_margin must be non-negative");
        o.consistency.alternatives = equilibria;
        o.consistency.switch_margin = switch_margin;
        if (equilibria > 0) o.decompose = false;  // the consistent replan is the dense one
        o.plan_horizon = plan_horizon;
        o.duration = duration;
        o.rate = rate;
        o.noise = noise;
        o.seed = seed;
        o.goal_tolerance = goal_tolerance;
        o.record_plans = record_plans;
        o.warm_start = warm_start;
        o.plant_time_scale = plant_time_scale;
        o.solver = solverOptions(game, max_iterations, tolerance, options);
        // The callbacks borrow the Python objects (kept alive by this frame)
        // and take the GIL for each call.
        const py::handle waypoint_fn = on_waypoint, progress_fn = progress;
        std::function<void(const Waypoint&)> waypoint_cb;
        std::function<void(double, double)> progress_cb;
        if (!on_waypoint.is_none())
          waypoint_cb = [waypoint_fn, &game](const Waypoint& w) {
            py::gil_scoped_acquire gil;
            py::dict d;
            d["time"] = w.time;
            d["agent"] = game.agents[w.agent].name;
            d["x"] = w.x;
            d["y"] = w.y;
            d["z"] = w.z;
            d["yaw"] = w.yaw;
            waypoint_fn(d);
          };
        if (!progress.is_none())
          progress_cb = [progress_fn](double t, double total) {
            py::gil_scoped_acquire gil;
            progress_fn(t, total);
          };
        return withoutGil(game, [&] {
          ClosedLoopRun r{game, {}};
          r.run = runClosedLoop(game, o, waypoint_cb, progress_cb);
          return r;
        });
      },
      py::arg("game"), py::arg("plan_horizon"), py::arg("duration"), py::arg("rate"), py::arg("noise"),
      py::arg("seed"), py::arg("goal_tolerance"), py::arg("record_plans"), py::arg("warm_start"),
      py::arg("plant_time_scale"), py::arg("max_iterations"), py::arg("tolerance"), py::arg("options"),
      py::arg("on_waypoint"), py::arg("progress"), py::arg("equilibria") = 0,
      py::arg("switch_margin") = TopologyConsistencyOptions{}.switch_margin, py::arg("initial_plan") = true,
      py::arg("initial_time_budget") = 0.0, py::arg("constraint_backoff") = py::none(),
      py::arg("noise_model") = "state");
}

}  // namespace pilqr::python
