// SPDX-License-Identifier: BSD-3-Clause
// pilqr.sensitivity and pilqr.fit (docs/inverse.md): an equilibrium's
// derivatives by the scenario's parameter paths, and the inverse game from
// observed states given as a NumPy array (NaN: not observed).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <string>

#include "bindings.hpp"
#include "pilqr/game/trajectory.hpp"
#include "pilqr/sensitivity/equilibrium_sensitivity.hpp"
#include "pilqr/sensitivity/game_fit.hpp"

namespace pilqr::python {
namespace {

// (K+1, n) joint states, or (K, m) joint controls.
std::vector<Vector> rowsOf(const py::array_t<double>& a, int count, int dim, const char* what) {
  if (a.ndim() != 2 || a.shape(0) != count || a.shape(1) != dim)
    throw std::invalid_argument(std::string(what) + " must have shape (" + std::to_string(count) + ", " +
                                std::to_string(dim) + ")");
  const auto v = a.unchecked<2>();
  std::vector<Vector> out(count, Vector(dim));
  for (int k = 0; k < count; ++k)
    for (int j = 0; j < dim; ++j) out[k](j) = v(k, j);
  return out;
}

// Observations from joint states: every finite entry is observed.
ObservationSet observationsOf(const Game& game, const py::array_t<double>& observed) {
  const std::vector<Vector> x = rowsOf(observed, game.horizon + 1, game.stateDim(), "observed");
  ObservationSet obs;
  for (int k = 0; k <= game.horizon; ++k)
    for (int i = 0; i < game.agentCount(); ++i) {
      Observation o;
      o.agent = i;
      o.knot = k;
      std::vector<double> values;
      for (int e = 0; e < game.agents[i].dynamics->stateDim(); ++e) {
        const double v = x[k](game.stateOffset(i) + e);
        if (std::isinf(v)) throw std::invalid_argument("observed: an infinite entry (use NaN for not observed)");
        if (std::isnan(v)) continue;
        o.entries.push_back(e);
        values.push_back(v);
      }
      if (o.entries.empty()) continue;
      o.value = Eigen::Map<const Vector>(values.data(), static_cast<Eigen::Index>(values.size()));
      obs.items.push_back(std::move(o));
    }
  if (obs.items.empty()) throw std::invalid_argument("observed: no finite entry");
  return obs;
}

// p columns of (count, dim) rows as an array (count, dim, p).
py::array_t<double> columnsArray(const std::vector<Matrix>& c) {
  const py::ssize_t K = static_cast<py::ssize_t>(c.size()), d = K ? c[0].rows() : 0, p = K ? c[0].cols() : 0;
  py::array_t<double> out({K, d, p});
  auto a = out.mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < K; ++k)
    for (py::ssize_t r = 0; r < d; ++r)
      for (py::ssize_t j = 0; j < p; ++j) a(k, r, j) = c[k](r, j);
  return out;
}

py::array_t<double> jointArray(const std::vector<Vector>& rows) {
  const py::ssize_t K = static_cast<py::ssize_t>(rows.size()), d = K ? rows[0].size() : 0;
  py::array_t<double> out({K, d});
  auto a = out.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < K; ++k)
    for (py::ssize_t j = 0; j < d; ++j) a(k, j) = rows[k](j);
  return out;
}

struct SensitivityHandle {
  std::unique_ptr<Game> game;  // the sensitivity keeps a pointer to it
  ParameterSet params;
  std::unique_ptr<EquilibriumSensitivity> sensitivity;
};

}  // namespace

void registerInverse(py::module_& m) {
  py::class_<SensitivityHandle>(m, "Sensitivity", "An equilibrium's derivatives by parameters (pilqr.sensitivity)")
      .def_property_readonly("status",
                             [](const SensitivityHandle& h) {
                               return std::string(sensitivityStatusName(h.sensitivity->report().status));
                             })
      .def_property_readonly("message", [](const SensitivityHandle& h) { return h.sensitivity->report().message; })
      .def_property_readonly("usable", [](const SensitivityHandle& h) { return h.sensitivity->report().usable(); })
      .def_property_readonly(
          "kind", [](const SensitivityHandle& h) { return std::string(equilibriumKindName(h.sensitivity->report().kind)); })
      .def_property_readonly("labels",
                             [](const SensitivityHandle& h) {
                               std::vector<std::string> out;
                               for (int j = 0; j < h.params.size(); ++j) out.push_back(h.params.label(j));
                               return out;
                             })
      .def_property_readonly("values", [](const SensitivityHandle& h) { return h.params.values(*h.game); })
      .def_property_readonly("joint_states",
                             [](const SensitivityHandle& h) { return jointArray(h.sensitivity->trajectory().x); })
      .def_property_readonly("joint_controls",
                             [](const SensitivityHandle& h) { return jointArray(h.sensitivity->trajectory().u); })
      .def(
          "jacobian",
          [](const SensitivityHandle& h) {
            const TrajectoryColumns d = h.sensitivity->jacobian(h.params);
            return py::make_tuple(columnsArray(d.x), columnsArray(d.u));
          },
          "Forward mode: (d states / d theta (K+1, n, p), d controls / d theta (K, m, p))")
      .def(
          "loss_gradient",
          [](const SensitivityHandle& h, const py::array_t<double>& d_states, const py::object& d_controls) {
            const Game& g = *h.game;
            TrajectoryColumns loss = TrajectoryColumns::zeros(g.horizon, g.stateDim(), g.controlDim(), 1);
            const auto x = rowsOf(d_states, g.horizon + 1, g.stateDim(), "d_states");
            for (int k = 0; k <= g.horizon; ++k) loss.x[k].col(0) = x[k];
            if (!d_controls.is_none()) {
              const auto u = rowsOf(d_controls.cast<py::array_t<double>>(), g.horizon, g.controlDim(), "d_controls");
              for (int k = 0; k < g.horizon; ++k) loss.u[k].col(0) = u[k];
            }
            return h.sensitivity->lossGradient(loss, h.params);
          },
          py::arg("d_states"), py::arg("d_controls") = py::none(),
          "Adjoint mode: dL/dtheta (p,) of a loss with gradient dL/dx (K+1, n) and dL/du (K, m)");

  m.def(
      "sensitivity",
      [](const Game& game, const std::vector<std::string>& params, const py::object& controls, bool open_loop_game,
         const py::object& options) {
        const SolverOptions solver = solverOptions(game, std::nullopt, std::nullopt, options);
        auto h = std::make_unique<SensitivityHandle>();
        h->game = std::make_unique<Game>(game);
        h->params = ParameterSet(*h->game, params);
        const EquilibriumKind kind = equilibriumKindOf(*h->game, open_loop_game);
        Trajectory t;
        std::vector<Vector> multipliers;
        if (controls.is_none()) {
          EquilibriumSolution s = solveEquilibrium(*h->game, kind, solver);
          t = std::move(s.result.trajectory);
          multipliers = std::move(s.multipliers);
        } else {
          t.u = rowsOf(controls.cast<py::array_t<double>>(), h->game->horizon, h->game->controlDim(), "controls");
          t.x = rollout(*h->game, t.u);
        }
        SensitivityOptions o;
        o.open_loop_game = open_loop_game;
        h->sensitivity = std::make_unique<EquilibriumSensitivity>(*h->game, t, o, multipliers);
        return h;
      },
      py::arg("game"), py::arg("params"), py::arg("controls"), py::arg("open_loop_game"), py::arg("options"));

  py::class_<FitResult>(m, "FitResult", "An inverse game's fit (pilqr.fit)")
      .def_property_readonly("status", [](const FitResult& r) { return std::string(fitStatusName(r.status)); })
      .def_readonly("message", &FitResult::message)
      .def_readonly("game", &FitResult::game)
      .def_readonly("labels", &FitResult::labels)
      .def_readonly("theta_initial", &FitResult::theta_initial)
      .def_readonly("theta_start", &FitResult::theta_start)
      .def_readonly("theta", &FitResult::theta)
      .def_readonly("standard_deviation", &FitResult::standard_deviation)
      .def_readonly("covariance", &FitResult::covariance)
      .def_readonly("start", &FitResult::start)
      .def_readonly("starts", &FitResult::starts)
      .def_readonly("far_from_observations", &FitResult::far_from_observations)
      .def_readonly("observations", &FitResult::observations)
      .def_readonly("rms_initial", &FitResult::rms_initial)
      .def_readonly("rms_start", &FitResult::rms_start)
      .def_readonly("rms", &FitResult::rms)
      .def_readonly("sigma", &FitResult::sigma)
      .def_readonly("iterations", &FitResult::iterations)
      .def_readonly("solves", &FitResult::solves)
      .def_readonly("sensitivity_solves", &FitResult::sensitivity_solves)
      .def_readonly("continuations", &FitResult::continuations)
      .def_readonly("differenced_columns", &FitResult::differenced_columns)
      .def_readonly("differenced_per_entry", &FitResult::differenced_per_entry)
      .def_readonly("time_ms", &FitResult::time_ms)
      .def_readonly("has_prior", &FitResult::has_prior)
      .def_readonly("prior_mean", &FitResult::prior_mean)
      .def_readonly("prior_width", &FitResult::prior_width)
      .def_readonly("prior_cost", &FitResult::prior_cost)
      .def_readonly("observation_cost", &FitResult::observation_cost)
      .def_property_readonly("joint_states", [](const FitResult& r) { return jointArray(r.trajectory.x); })
      .def_property_readonly("values",
                             [](const FitResult& r) {
                               py::dict d;
                               for (std::size_t j = 0; j < r.labels.size(); ++j)
                                 d[py::str(r.labels[j])] = r.theta(static_cast<Eigen::Index>(j));
                               return d;
                             })
      .def("__repr__", [](const FitResult& r) {
        return "<pilqr.FitResult " + std::string(fitStatusName(r.status)) + ", rms " + std::to_string(r.rms) + ", " +
               std::to_string(r.solves) + " solves>";
      });

  m.def(
      "fit",
      [](const Game& game, const py::array_t<double>& observed, const std::vector<std::string>& params,
         double noise, bool open_loop_game, bool inverse_kkt_start, int max_iterations, const py::object& options,
         bool prior, const std::optional<Vector>& prior_width, double time_budget) {
        if (max_iterations < 1) throw std::invalid_argument("max_iterations must be at least 1");
        if (!(time_budget >= 0.0) || !std::isfinite(time_budget))
          throw std::invalid_argument("time_budget must be a number of seconds >= 0 (0: no limit)");
        const SolverOptions solver = solverOptions(game, std::nullopt, std::nullopt, options);
        const ParameterSet set(game, params);
        const ObservationSet obs = observationsOf(game, observed);
        FitOptions o;
        o.solver = solver;
        o.noise = noise;
        o.open_loop_game = open_loop_game;
        o.inverse_kkt_start = inverse_kkt_start;
        o.max_iterations = max_iterations;
        o.time_budget = time_budget;
        if (prior || prior_width) {
          // As pilqr fit --prior: centred on the game's values, weighed against the observations' noise.
          FitPrior p;
          p.noise = noise > 0.0 ? noise : p.noise;
          if (prior_width) {
            if (prior_width->size() != set.size())
              throw std::invalid_argument("prior_width: expected " + std::to_string(set.size()) +
                                          " widths (one per fitted entry), got " +
                                          std::to_string(prior_width->size()));
            for (Eigen::Index j = 0; j < prior_width->size(); ++j)
              if (!((*prior_width)(j) > 0.0))
                throw std::invalid_argument("prior_width[" + std::to_string(j) +
                                            "]: a width must be positive (inf: no prior on the entry)");
            p.width = *prior_width;
          }
          o.prior = p;
        }
        py::gil_scoped_release release;
        return fitGame(game, obs, set, o);
      },
      py::arg("game"), py::arg("observed"), py::arg("params"), py::arg("noise"), py::arg("open_loop_game"),
      py::arg("inverse_kkt_start"), py::arg("max_iterations"), py::arg("options"), py::arg("prior") = false,
      py::arg("prior_width") = py::none(), py::arg("time_budget") = 0.0);
}

}  // namespace pilqr::python
