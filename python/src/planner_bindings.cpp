// SPDX-License-Identifier: BSD-3-Clause
// pilqr.Planner: the C++ Planner (warm-started replans from measured state)
// for Python. update() runs without the GIL (unless the game has a Python
// model); a lock per planner serializes its calls, so Python threads may
// share one planner.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>

#include "bindings.hpp"
#include "pilqr/mpc/planner.hpp"
#include "python_dynamics.hpp"

namespace pilqr::python {
namespace {

// A copy of one update's Plan, owned by Python (the Planner's own is reused).
struct PlanSnapshot {
  std::shared_ptr<const Game> game;
  Plan plan;
};

struct PlannerHandle {
  std::shared_ptr<const Game> game;  // the game as given (names, sizes)
  std::unique_ptr<Planner> planner;
  std::mutex mutex;

  // Runs f holding the planner's lock, without the GIL (a Python model's
  // callbacks take it for each call, from whichever thread runs them).
  template <class F>
  auto locked(F&& f) {
    py::gil_scoped_release release;  // before locking: a waiting thread must not hold the GIL
    std::lock_guard<std::mutex> lock(mutex);
    return f();
  }
};

int agentOf(const Game& game, const py::object& agent) {
  if (py::isinstance<py::str>(agent)) {
    const std::string name = agent.cast<std::string>();
    for (int i = 0; i < game.agentCount(); ++i)
      if (game.agents[i].name == name) return i;
    throw py::key_error("no agent named '" + name + "'");
  }
  const int i = agent.cast<int>();
  if (i < 0 || i >= game.agentCount())
    throw py::index_error("agent index " + std::to_string(i) + " out of range (" + std::to_string(game.agentCount()) +
                          " agents)");
  return i;
}

py::array_t<double> rows(const std::vector<Vector>& v, int offset, int dim) {
  py::array_t<double> out({static_cast<py::ssize_t>(v.size()), static_cast<py::ssize_t>(dim)});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t k = 0; k < v.size(); ++k)
    for (int j = 0; j < dim; ++j) a(static_cast<py::ssize_t>(k), j) = v[k](offset + j);
  return out;
}

// Gains K_k of agents first..last-1 (their rows, (K, dim, n)), by Plan::gain:
// the dense gains, or the rows assembled from a decomposed plan's blocks.
py::array_t<double> gainRows(const PlanSnapshot& s, int first, int last) {
  const Game& g = *s.game;
  const int n = g.stateDim();
  int dim = 0;
  for (int i = first; i < last; ++i) dim += g.agents[i].dynamics->controlDim();
  const auto K = static_cast<py::ssize_t>(s.plan.controls.size());
  py::array_t<double> out({K, static_cast<py::ssize_t>(dim), static_cast<py::ssize_t>(n)});
  auto a = out.mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < K; ++k)
    for (int i = first, row = 0; i < last; row += g.agents[i].dynamics->controlDim(), ++i) {
      const Matrix rows = s.plan.gain(g, i, static_cast<int>(k));
      for (int r = 0; r < rows.rows(); ++r)
        for (int c = 0; c < n; ++c) a(k, row + r, c) = rows(r, c);
    }
  return out;
}

py::dict agentPlan(const PlanSnapshot& s, int i) {
  const Game& g = *s.game;
  const int nx = g.agents[i].dynamics->stateDim(), nu = g.agents[i].dynamics->controlDim();
  py::dict d;
  d["name"] = g.agents[i].name;
  d["states"] = rows(s.plan.states, g.stateOffset(i), nx);
  d["controls"] = rows(s.plan.controls, g.controlOffset(i), nu);
  d["gains"] = gainRows(s, i, i + 1);
  d["command"] = Vector(s.plan.command(g, i));
  return d;
}

}  // namespace

void registerPlanner(py::module_& m) {
  py::class_<PlanSnapshot>(m, "Plan", "One Planner.update(): the plan in use and each agent's next command")
      .def_property_readonly("time", [](const PlanSnapshot& s) { return s.plan.time; })
      .def_property_readonly("status", [](const PlanSnapshot& s) { return std::string(statusName(s.plan.status)); })
      .def_property_readonly("iterations", [](const PlanSnapshot& s) { return s.plan.iterations; })
      .def_property_readonly("solve_time_ms", [](const PlanSnapshot& s) { return s.plan.solve_time_ms; })
      .def_property_readonly("estimated", [](const PlanSnapshot& s) { return s.plan.estimated; },
                             "Online estimation: this update refitted the parameters")
      .def_property_readonly("estimation_time_ms", [](const PlanSnapshot& s) { return s.plan.estimation_time_ms; })
      .def_property_readonly("replanned", [](const PlanSnapshot& s) { return s.plan.replanned; },
                             "False when the solve was unusable and the shifted previous plan is kept")
      .def_property_readonly("states",
                             [](const PlanSnapshot& s) { return rows(s.plan.states, 0, s.game->stateDim()); },
                             "Joint planned states, (plan_horizon + 1, n)")
      .def_property_readonly("controls",
                             [](const PlanSnapshot& s) { return rows(s.plan.controls, 0, s.game->controlDim()); },
                             "Joint planned controls, (plan_horizon, m)")
      .def_property_readonly(
          "gains",
          [](const PlanSnapshot& s) { return gainRows(s, 0, s.game->agentCount()); },
          "Feedback gains K_k, (plan_horizon, m, n): u = u_k + K_k (x - x_k)")
      .def_property_readonly("agents",
                             [](const PlanSnapshot& s) {
                               py::list out;
                               for (int i = 0; i < s.game->agentCount(); ++i) out.append(agentPlan(s, i));
                               return out;
                             },
                             "Per agent: dict of name, states, controls, gains (rows of the agent), command")
      .def_property_readonly("commands",
                             [](const PlanSnapshot& s) {
                               py::list out;
                               for (int i = 0; i < s.game->agentCount(); ++i)
                                 out.append(Vector(s.plan.command(*s.game, i)));
                               return out;
                             },
                             "Each agent's next command (its first planned control)");

  py::class_<PlannerHandle>(m, "Planner",
                            "Warm-started receding-horizon replans from measured state (docs/python.md)")
      .def(py::init([](const Game& game, std::optional<int> plan_horizon, std::optional<double> rate,
                       bool warm_start, std::optional<int> max_iterations, std::optional<double> tolerance,
                       const py::object& options, const std::vector<std::string>& estimate,
                       const std::vector<py::object>& observe, int window, double initial_time_budget,
                       double constraint_backoff, const std::optional<std::string>& estimate_prior,
                       const std::optional<Vector>& estimate_prior_width, double estimate_noise) {
             if (plan_horizon && *plan_horizon <= 0) throw py::value_error("plan_horizon must be positive");
             if (rate && !(*rate > 0.0)) throw py::value_error("rate must be positive");
             PlannerOptions o;
             o.plan_horizon = plan_horizon.value_or(game.mpc_defaults.horizon_steps.value_or(game.horizon));
             o.rate = rate ? rate : game.mpc_defaults.rate;
             o.warm_start = warm_start;
             o.solver = solverOptions(game, max_iterations, tolerance, options);
             if (!(initial_time_budget >= 0.0) || !std::isfinite(initial_time_budget))
               throw py::value_error("initial_time_budget must be a non-negative number of seconds");
             o.initial_time_budget = initial_time_budget;
             if (!(constraint_backoff >= 0.0) || !std::isfinite(constraint_backoff))
               throw py::value_error("constraint_backoff must be a non-negative distance (m)");
             o.constraint_backoff = constraint_backoff;
             if (!estimate.empty()) {
               // Online estimation (docs/inverse.md, "Online").
               OnlineEstimationOptions e;
               e.parameters = estimate;
               e.window = window;
               e.min_window = std::min(3, window);
               for (const auto& agent : observe) e.observed_agents.push_back(agentOf(game, agent));
               if (estimate_prior) {
                 e.prior->mean = onlinePriorMeanFromName(*estimate_prior);
                 if (estimate_prior_width) e.prior->width = *estimate_prior_width;
                 e.prior->noise = estimate_noise;
               } else {
                 if (estimate_prior_width) throw py::value_error("estimate_prior_width needs estimate_prior");
                 e.prior.reset();
               }
               o.estimation = std::move(e);
             } else if (!observe.empty()) {
               throw py::value_error("observe is for estimate");
             } else if (estimate_prior_width) {
               throw py::value_error("estimate_prior_width is for estimate");
             }
             auto handle = std::make_unique<PlannerHandle>();
             handle->game = std::make_shared<const Game>(game);
             handle->planner = std::make_unique<Planner>(game, o);
             return handle;
           }),
           py::arg("game"), py::kw_only(), py::arg("plan_horizon") = py::none(), py::arg("rate") = py::none(),
           py::arg("warm_start") = true, py::arg("max_iterations") = py::none(), py::arg("tolerance") = py::none(),
           py::arg("options") = py::none(), py::arg("estimate") = std::vector<std::string>{},
           py::arg("observe") = std::vector<py::object>{}, py::arg("window") = 10,
           py::arg("initial_time_budget") = 0.0, py::arg("constraint_backoff") = 0.0,
           py::arg("estimate_prior") = std::optional<std::string>("scenario"),
           py::arg("estimate_prior_width") = py::none(), py::arg("estimate_noise") = OnlineEstimationPrior{}.noise)
      .def_property_readonly(
          "estimates",
          [](PlannerHandle& h) {
            return h.locked([&] {
              std::vector<std::pair<std::string, double>> out;
              if (const OnlineEstimator* e = h.planner->estimator())
                for (int j = 0; j < e->parameters().size(); ++j) out.emplace_back(e->parameters().label(j), e->theta()(j));
              return out;
            });
          },
          "Online estimation: (label, value) of every estimated entry, now (empty without estimate=)")
      .def(
          "update",
          [](PlannerHandle& h, double t, const Vector& measured_state) {
            return h.locked([&] { return PlanSnapshot{h.game, h.planner->update(t, measured_state)}; });
          },
          py::arg("t"), py::arg("measured_state"),
          "One warm-started replan from the measured joint state (n entries) at time t (s); returns a Plan")
      .def(
          "initial_plan",
          [](PlannerHandle& h, double t, const Vector& state) {
            return h.locked([&] { return PlanSnapshot{h.game, h.planner->initialPlan(t, state)}; });
          },
          py::arg("t"), py::arg("state"),
          "The initial plan, before the robots move (at rest): one solve without the replan budget (its own: "
          "initial_time_budget=, 0 none) that the next update() continues; returns a Plan")
      .def(
          "set_goal",
          [](PlannerHandle& h, const py::object& agent, const Vector& goal) {
            const int i = agentOf(*h.game, agent);
            h.locked([&] { h.planner->setGoal(i, goal); });
          },
          py::arg("agent"), py::arg("goal"), "A new goal state (nx entries) for an agent (index or name)")
      .def(
          "set_active",
          [](PlannerHandle& h, const py::object& agent, bool active) {
            const int i = agentOf(*h.game, agent);
            h.locked([&] { h.planner->setActive(i, active); });
          },
          py::arg("agent"), py::arg("active"), "Drop an agent out of the game (False) or back in (True)")
      .def(
          "active",
          [](PlannerHandle& h, const py::object& agent) {
            const int i = agentOf(*h.game, agent);
            return h.locked([&] { return h.planner->active(i); });
          },
          py::arg("agent"))
      .def(
          "state_ahead",
          [](PlannerHandle& h, double seconds) {
            return h.locked([&] {
              Vector out(h.game->stateDim());
              h.planner->stateAhead(seconds, out);
              return out;
            });
          },
          py::arg("seconds"), "The planned joint state this long after the last update (interpolated)")
      .def_property_readonly("game", [](const PlannerHandle& h) { return *h.game; })
      .def_property_readonly("plan_horizon", [](const PlannerHandle& h) { return h.planner->options().plan_horizon; })
      .def_property_readonly("period", [](const PlannerHandle& h) { return h.planner->period(); },
                             "1 / rate (s)")
      .def_property_readonly("goals", [](PlannerHandle& h) {
        return h.locked([&] {
          std::vector<Vector> out;
          for (const auto& a : h.planner->game().agents) out.push_back(a.tracking.goal);
          return out;
        });
      });
}

}  // namespace pilqr::python
