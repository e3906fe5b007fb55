// SPDX-License-Identifier: BSD-3-Clause
// One finite-difference and contract test over every registered cost term
// type (crocoddyl's numdiff habit): each type has an example below, and a
// registered type without one fails. For agent terms: gradient and exact
// Hessian against central differences at knots where the term is active,
// the Gauss-Newton model positive semidefinite, a constant Hessian where the
// term says so, the terminal knot where it has one, parameters read back and
// replaced. For pair terms: the difference form's gradient and exact Hessian
// against differences of its value, zero beyond reach.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>

#include "pilqr/costs/cost_registry.hpp"
#include "pilqr/costs/lane_term.hpp"
#include "pilqr/pilqr.hpp"

namespace {

using pilqr::AgentCostTerm;
using pilqr::AgentDerivatives;
using pilqr::AgentTermContext;
using pilqr::Matrix;
using pilqr::TermArguments;
using pilqr::TermKnot;
using pilqr::TermValue;
using pilqr::Vector;

TermValue numbers(std::initializer_list<double> values) {
  std::vector<TermValue> list;
  for (double v : values) list.push_back(TermValue::ofNumber(v));
  return TermValue::ofList(list);
}

// An example of each type for a unicycle-sized agent (nx 4, nu 2), chosen so
// that the sampled points below are active as well as inactive.
struct AgentExample {
  std::vector<std::pair<std::string, TermValue>> arguments;
};

const std::map<std::string, std::vector<AgentExample>>& agentExamples() {
  static const std::map<std::string, std::vector<AgentExample>> examples = {
      {"tracking",
       {{{{"goal", numbers({1.0, -2.0, 0.5, 1.0})},
          {"Q", numbers({1.0, 2.0, 0.5, 3.0})},
          {"R", numbers({0.5, 0.25})},
          {"u_ref", numbers({0.1, -0.2})},
          {"Qf", numbers({4.0, 4.0, 1.0, 2.0})}}}}},
      {"soft_bound",
       {{{{"state", TermValue::ofNumber(3)}, {"max", TermValue::ofNumber(0.2)}, {"weight", TermValue::ofNumber(7)}}},
        {{{"control", TermValue::ofNumber(1)},
          {"min", TermValue::ofNumber(-0.3)},
          {"max", TermValue::ofNumber(0.4)},
          {"weight", TermValue::ofNumber(2.5)}}}}},
      {"lane",
       {{{{"centre", pilqr::TermValue::ofList({numbers({-10, -1}), numbers({0, 0}), numbers({3, 1}), numbers({10, 6})})},
          {"nominal_speed", TermValue::ofNumber(0.5)},
          {"weight_heading", TermValue::ofNumber(2)},
          {"offset", TermValue::ofNumber(-0.3)}}},
        {{{"centre", pilqr::TermValue::ofList({numbers({-10, -1}), numbers({0, 0}), numbers({10, 6})})},
          {"nominal_speed", TermValue::ofNumber(0.8)},
          {"speed_trend", TermValue::ofNumber(-0.4)},
          {"weight_speed", TermValue::ofNumber(3)}}}}},
      {"road",
       {{{{"left", pilqr::TermValue::ofList({numbers({-10, 0.4}), numbers({0, 0.5}), numbers({10, 1.5})})},
          {"right", pilqr::TermValue::ofList({numbers({-10, -0.6}), numbers({0, -0.5}), numbers({10, 0.5})})},
          {"length", TermValue::ofNumber(1.0)},
          {"width", TermValue::ofNumber(0.4)}}}}},
      {"reference",
       {{{{"states", pilqr::TermValue::ofList({numbers({0, 0, 0, 1}), numbers({0.1, 0, 0.1, 1})})},
          {"Q", numbers({1, 2, 0.5, 1})}}}}},
      {"acceleration_limits",
       {{{{"longitudinal_max", TermValue::ofNumber(0.5)},
          {"lateral_max", TermValue::ofNumber(0.3)},
          {"speed_min", TermValue::ofNumber(0.2)}}}}},
      {"moving_obstacle",
       {{{{"positions", pilqr::TermValue::ofList({numbers({0.5, 0.2}), numbers({0.7, 0.3})})},
          {"headings", numbers({0.2, 0.3})},
          {"obstacle_length", TermValue::ofNumber(1.5)},
          {"obstacle_width", TermValue::ofNumber(0.6)},
          {"radius", TermValue::ofNumber(0.3)}}}}},
  };
  return examples;
}

const std::map<std::string, std::vector<std::pair<std::string, TermValue>>>& pairExamples() {
  static const std::map<std::string, std::vector<std::pair<std::string, TermValue>>> examples = {
      {"proximity", {{"d_prox", TermValue::ofNumber(2.0)}}},
      {"footprint_proximity",
       {{"length", numbers({1.5, 2.0})}, {"width", numbers({0.6, 0.8})}, {"d_prox", TermValue::ofNumber(0.5)}}},
  };
  return examples;
}

constexpr int kStateDim = 4, kControlDim = 2, kHorizon = 10;

AgentTermContext unicycleContext() {
  AgentTermContext c;
  c.state_dim = kStateDim;
  c.control_dim = kControlDim;
  c.dt = 0.1;
  c.horizon = kHorizon;
  c.dynamics = "unicycle";
  return c;
}

// The derivative blocks of one knot, owned.
struct Blocks {
  Vector lx = Vector::Zero(kStateDim), lu;
  Matrix lxx = Matrix::Zero(kStateDim, kStateDim), luu, lux, lxx_gn = Matrix::Zero(kStateDim, kStateDim), luu_gn,
         lux_gn;
  explicit Blocks(int nu)
      : lu(Vector::Zero(nu)),
        luu(Matrix::Zero(nu, nu)),
        lux(Matrix::Zero(nu, kStateDim)),
        luu_gn(Matrix::Zero(nu, nu)),
        lux_gn(Matrix::Zero(nu, kStateDim)) {}
  AgentDerivatives refs() { return {lx, lu, lxx, luu, lux, lxx_gn, luu_gn, lux_gn}; }
};

// The stacked (x, u) gradient and Hessian of the term at one knot, exact model.
void derivativesAt(const AgentCostTerm& term, const TermKnot& knot, const Vector& x, const Vector& u, Vector& g,
                   Matrix& H, Matrix& H_gn) {
  Blocks b(static_cast<int>(u.size()));
  AgentDerivatives d = b.refs();
  term.addDerivatives(knot, x, u, 1.0, d, nullptr);
  if (term.constantHessian()) {
    // The gradient only; the Hessian comes once from addConstantHessian.
    EXPECT_EQ(b.lxx.norm() + b.luu.norm() + b.lux.norm(), 0.0) << term.type();
    term.addConstantHessian(knot.terminal, 1.0, b.lxx, b.luu);
    b.lxx_gn = b.lxx;
    b.luu_gn = b.luu;
  }
  const int n = kStateDim, m = static_cast<int>(u.size());
  g.resize(n + m);
  g << b.lx, b.lu;
  H.setZero(n + m, n + m);
  H.topLeftCorner(n, n) = b.lxx;
  H.bottomRightCorner(m, m) = b.luu;
  H.bottomLeftCorner(m, n) = b.lux;
  H.topRightCorner(n, m) = b.lux.transpose();
  H_gn.setZero(n + m, n + m);
  H_gn.topLeftCorner(n, n) = b.lxx_gn;
  H_gn.bottomRightCorner(m, m) = b.luu_gn;
  H_gn.bottomLeftCorner(m, n) = b.lux_gn;
  H_gn.topRightCorner(n, m) = b.lux_gn.transpose();
}

void checkAtKnot(const AgentCostTerm& term, const TermKnot& knot, const Vector& x, const Vector& u,
                 const std::string& label) {
  const int n = kStateDim, m = static_cast<int>(u.size());
  auto value = [&](const Vector& z) { return term.value(knot, z.head(n), z.tail(m), nullptr); };
  Vector z(n + m);
  z << x, u;
  Vector g;
  Matrix H, H_gn;
  derivativesAt(term, knot, x, u, g, H, H_gn);
  const double h = 1e-6;
  for (int a = 0; a < n + m; ++a) {
    Vector zp = z, zm = z;
    zp(a) += h;
    zm(a) -= h;
    const double fd = (value(zp) - value(zm)) / (2 * h);
    EXPECT_NEAR(g(a), fd, 1e-5 * (1.0 + std::abs(fd))) << label << " gradient entry " << a;
    Vector gp, gm;
    Matrix Hp, Hm, unused;
    derivativesAt(term, knot, zp.head(n), zp.tail(m), gp, Hp, unused);
    derivativesAt(term, knot, zm.head(n), zm.tail(m), gm, Hm, unused);
    const Vector column = (gp - gm) / (2 * h);
    for (int r = 0; r < n + m; ++r)
      EXPECT_NEAR(H(r, a), column(r), 1e-4 * (1.0 + std::abs(column(r)))) << label << " Hessian (" << r << "," << a
                                                                            << ")";
  }
  EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-12) << label;
  const Eigen::SelfAdjointEigenSolver<Matrix> eig(0.5 * (H_gn + H_gn.transpose()));
  EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-9) << label << ": the Gauss-Newton model must be PSD";
}

TEST(CostTermTypes, EveryRegisteredAgentTermHasAnExample) {
  for (const auto& type : pilqr::agentTermTypes())
    EXPECT_TRUE(agentExamples().count(std::string(type.name)))
        << "cost term type '" << type.name << "' has no example in test_cost_term_types.cpp";
  for (const auto& [name, unused] : agentExamples()) EXPECT_NE(pilqr::findAgentTermType(name), nullptr) << name;
}

TEST(CostTermTypes, EveryRegisteredPairTermHasAnExample) {
  for (const auto& type : pilqr::pairTermTypes())
    EXPECT_TRUE(pairExamples().count(std::string(type.name)))
        << "pair term type '" << type.name << "' has no example in test_cost_term_types.cpp";
}

TEST(CostTermTypes, AgentTermDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const auto& type : pilqr::agentTermTypes()) {
    for (const AgentExample& example : agentExamples().at(std::string(type.name))) {
      TermArguments args;
      for (const auto& [key, value] : example.arguments) args.set(key, value);
      const auto term = type.make(args, unicycleContext());
      ASSERT_EQ(term->type(), type.name);
      int active = 0;
      for (int sample = 0; sample < 40; ++sample) {
        Vector x(kStateDim), u(kControlDim);
        for (int a = 0; a < kStateDim; ++a) x(a) = normal(rng);
        for (int a = 0; a < kControlDim; ++a) u(a) = normal(rng);
        const int k = 1 + sample % (kHorizon - 1);
        const std::string label = std::string(type.name) + " knot " + std::to_string(k);
        if (term->hasStage()) {
          const TermKnot knot{k, false};
          active += term->value(knot, x, u, nullptr) > 0.0;
          checkAtKnot(*term, knot, x, u, label);
        }
        if (term->hasTerminal()) {
          const TermKnot knot{kHorizon, true};
          active += term->value(knot, x, Vector(), nullptr) > 0.0;
          checkAtKnot(*term, knot, x, Vector(), label + " (terminal)");
        }
      }
      EXPECT_GT(active, 5) << type.name << ": the example must be active at some samples";
    }
  }
}

TEST(CostTermTypes, ParametersReadBackAndReplace) {
  for (const auto& type : pilqr::agentTermTypes()) {
    for (const AgentExample& example : agentExamples().at(std::string(type.name))) {
      TermArguments args;
      for (const auto& [key, value] : example.arguments) args.set(key, value);
      const auto term = type.make(args, unicycleContext());
      Vector x = Vector::LinSpaced(kStateDim, -1.0, 2.0), u = Vector::LinSpaced(kControlDim, -0.7, 0.9);
      const TermKnot knot{3, false};
      for (const auto& p : term->parameters()) {
        // The same value: the same term.
        const auto same = term->withParameter(p.name, p.value);
        EXPECT_DOUBLE_EQ(same->value(knot, x, u, nullptr), term->value(knot, x, u, nullptr)) << type.name << p.name;
        // A wrong size is refused, never silently used.
        EXPECT_THROW(term->withParameter(p.name, Vector::Zero(p.value.size() + 7)), std::invalid_argument)
            << type.name << " " << p.name;
        // The declared lower bound is the real one: a fit may step anywhere above it, never below.
        if (std::isfinite(p.lower)) {
          const double above = p.lower + 1e-3 * std::max(1.0, std::abs(p.lower));
          EXPECT_NO_THROW(term->withParameter(p.name, Vector::Constant(p.value.size(), above))) << type.name << p.name;
          EXPECT_THROW(term->withParameter(p.name, Vector::Constant(p.value.size(), p.lower - 1.0)),
                       std::invalid_argument)
              << type.name << " " << p.name;
        }
      }
      EXPECT_THROW(term->withParameter("no_such_parameter", Vector::Zero(1)), std::invalid_argument) << type.name;
    }
  }
}

// The speed a lane term follows changes by speed_trend per second and a
// braking trend ends at rest: the speed term's value at knot k shows it.
TEST(CostTermTypes, ALaneTermsSpeedTrendChangesTheSpeedItFollowsAndStopsAtRest) {
  const auto laneTerm = [](double nominal, double trend) {
    TermArguments args;
    args.set("centre", pilqr::TermValue::ofList({numbers({-10, 0}), numbers({90, 0})}));
    args.set("nominal_speed", TermValue::ofNumber(nominal));
    args.set("speed_trend", TermValue::ofNumber(trend));
    for (const char* w : {"weight_lateral", "weight_heading"}) args.set(w, TermValue::ofNumber(0));
    return pilqr::makeLaneTerm(args, unicycleContext());
  };
  Vector x(4), u = Vector::Zero(2);
  x << 5.0, 0.0, 0.0, 0.0;  // at rest on the centre line: the value is v_nom(t)^2
  const auto speedAt = [&](const pilqr::AgentCostTerm& term, int k) {
    return std::sqrt(term.value(TermKnot{k, false}, x, u, nullptr));
  };
  const auto braking = laneTerm(2.0, -1.5), starting = laneTerm(0.0, 2.5), reversing = laneTerm(-1.0, -1.0);
  EXPECT_NEAR(speedAt(*braking, 0), 2.0, 1e-12);
  EXPECT_NEAR(speedAt(*braking, 10), 0.5, 1e-12);  // t = 1 s
  EXPECT_NEAR(speedAt(*braking, 20), 0.0, 1e-12);  // stopped at t = 4/3 s, not reversing
  EXPECT_NEAR(speedAt(*starting, 4), 1.0, 1e-12);  // from rest (a green light)
  EXPECT_NEAR(speedAt(*reversing, 10), 1.0, 1e-12);  // never below min(nominal_speed, 0)
  const auto unknown = [&](const char* key) {
    TermArguments args;
    args.set("centre", pilqr::TermValue::ofList({numbers({-10, 0}), numbers({90, 0})}));
    args.set("nominal_speed", TermValue::ofNumber(1));
    args.set(key, TermValue::ofNumber(1));
    try {
      pilqr::makeLaneTerm(args, unicycleContext());
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(unknown("speed_trend"), "");
  EXPECT_NE(unknown("speed_trnd").find("speed_trnd"), std::string::npos);
}

TEST(CostTermTypes, PairTermParametersDeclareTheirRealLowerBound) {
  for (const auto& type : pilqr::pairTermTypes()) {
    TermArguments args;
    for (const auto& [key, value] : pairExamples().at(std::string(type.name))) args.set(key, value);
    const auto term = type.make(args);
    for (const auto& p : term->parameters()) {
      ASSERT_TRUE(std::isfinite(p.lower)) << type.name << " " << p.name << ": a distance has a lower bound";
      EXPECT_NO_THROW(term->withParameter(p.name, Vector::Constant(p.value.size(), p.lower + 1e-3))) << type.name;
      EXPECT_THROW(term->withParameter(p.name, Vector::Constant(p.value.size(), p.lower - 1.0)), std::invalid_argument)
          << type.name << " " << p.name;
    }
  }
}

TEST(CostTermTypes, SoftBoundPenalizesOnlyOutsideItsBounds) {
  TermArguments args;
  args.set("control", TermValue::ofNumber(0));
  args.set("min", TermValue::ofNumber(-1.0));
  args.set("max", TermValue::ofNumber(2.0));
  args.set("weight", TermValue::ofNumber(3.0));
  const auto term = pilqr::findAgentTermType("soft_bound")->make(args, unicycleContext());
  const Vector x = Vector::Zero(kStateDim);
  const TermKnot knot{2, false};
  auto at = [&](double u0) { return term->value(knot, x, Vector::Constant(kControlDim, u0), nullptr); };
  EXPECT_EQ(at(0.5), 0.0);
  EXPECT_EQ(at(2.0), 0.0);
  EXPECT_DOUBLE_EQ(at(2.5), 3.0 * 0.25);
  EXPECT_DOUBLE_EQ(at(-3.0), 3.0 * 4.0);
  // No control at the terminal knot, and a state bound ignores the given x_0.
  EXPECT_FALSE(term->hasTerminal());
  TermArguments state_args;
  state_args.set("state", TermValue::ofNumber(3));
  state_args.set("max", TermValue::ofNumber(0.0));
  state_args.set("weight", TermValue::ofNumber(1.0));
  const auto on_state = pilqr::findAgentTermType("soft_bound")->make(state_args, unicycleContext());
  const Vector fast = Vector::Constant(kStateDim, 5.0);
  EXPECT_EQ(on_state->value({0, false}, fast, Vector::Zero(kControlDim), nullptr), 0.0);
  EXPECT_DOUBLE_EQ(on_state->value({kHorizon, true}, fast, Vector(), nullptr), 25.0);
}

TEST(CostTermTypes, SoftBoundRejectsBadArgumentsNamingTheKey) {
  auto errorKey = [](std::vector<std::pair<std::string, TermValue>> entries) -> std::string {
    TermArguments args;
    for (auto& [k, v] : entries) args.set(k, v);
    try {
      pilqr::findAgentTermType("soft_bound")->make(args, unicycleContext());
    } catch (const pilqr::TermArgumentError& e) {
      return e.key();
    }
    return "(accepted)";
  };
  const TermValue one = TermValue::ofNumber(1.0);
  EXPECT_EQ(errorKey({{"state", TermValue::ofNumber(4)}, {"max", one}, {"weight", one}}), "state");
  EXPECT_EQ(errorKey({{"control", TermValue::ofNumber(-1)}, {"max", one}, {"weight", one}}), "control");
  EXPECT_EQ(errorKey({{"state", one}, {"control", one}, {"max", one}, {"weight", one}}), "control");
  EXPECT_EQ(errorKey({{"max", one}, {"weight", one}}), "state");
  EXPECT_EQ(errorKey({{"state", one}, {"weight", one}}), "max");
  EXPECT_EQ(errorKey({{"state", one}, {"min", TermValue::ofNumber(2.0)}, {"max", one}, {"weight", one}}), "min");
  EXPECT_EQ(errorKey({{"state", one}, {"max", one}, {"weight", TermValue::ofNumber(0.0)}}), "weight");
  EXPECT_EQ(errorKey({{"state", one}, {"max", one}, {"weight", one}, {"wieght", one}}), "wieght");
}

TEST(CostTermTypes, PairTermDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal(0.0, 1.2);
  for (const auto& type : pilqr::pairTermTypes()) {
    TermArguments args;
    for (const auto& [key, value] : pairExamples().at(std::string(type.name))) args.set(key, value);
    const auto term = type.make(args);
    ASSERT_EQ(term->type(), type.name);
    if (!term->differenceForm()) continue;  // no registered general-form pair term yet
    const double exact = -std::numeric_limits<double>::infinity();
    for (int dim : {2, 3}) {
      int active = 0;
      for (int sample = 0; sample < 40; ++sample) {
        Eigen::Vector3d delta = Eigen::Vector3d::Zero();
        for (int a = 0; a < dim; ++a) delta(a) = normal(rng);
        const pilqr::PairDerivatives d = term->differenceDerivatives(delta, dim, exact);
        const double distance = delta.head(dim).norm();
        if (distance >= term->reach()) {
          EXPECT_FALSE(d.active) << type.name;
          EXPECT_EQ(d.value, 0.0);
          continue;
        }
        ++active;
        EXPECT_NEAR(d.value, term->differenceValue(distance), 1e-12);
        const double h = 1e-6;
        for (int a = 0; a < dim; ++a) {
          Eigen::Vector3d p = delta, m = delta;
          p(a) += h;
          m(a) -= h;
          const double fd = (term->differenceValue(p.head(dim).norm()) - term->differenceValue(m.head(dim).norm())) /
                            (2 * h);
          EXPECT_NEAR(d.gradient(a), fd, 1e-5 * (1.0 + std::abs(fd))) << type.name << " dim " << dim;
          const Eigen::Vector3d column =
              (term->differenceDerivatives(p, dim, exact).gradient - term->differenceDerivatives(m, dim, exact).gradient) /
              (2 * h);
          for (int r = 0; r < dim; ++r)
            EXPECT_NEAR(d.hessian(r, a), column(r), 1e-4 * (1.0 + std::abs(column(r)))) << type.name << " dim " << dim;
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(d.hessian_gauss_newton);
        EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-9) << type.name;
      }
      EXPECT_GT(active, 5) << type.name;
    }
  }
}

// Two unicycles passing head-on, agent a with a goal speed of 3 m/s.
std::string passingGame(const std::string& a_costs) {
  return R"(dt: 0.1
horizon: 40
agents:
  - name: a
    dynamics: unicycle
    x0: [0, 0, 0, 2]
    goal: [12, 0, 0, 3]
    Q: [1, 1, 0, 1]
    R: [1, 1]
)" + a_costs + R"(
  - name: b
    dynamics: unicycle
    x0: [12, 0.5, 3.14159, 2]
    goal: [0, 0.5, 3.14159, 2]
    Q: [1, 1, 0, 1]
    R: [1, 1]
couplings:
  - {type: proximity, agents: all, d_prox: 2.0, weight: 50}
)";
}

double topSpeed(const pilqr::Game& game, const pilqr::Trajectory& t, int agent) {
  double top = 0.0;
  for (const Vector& x : t.x) top = std::max(top, x(game.stateOffset(agent) + 3));
  return top;
}

TEST(CostTermTypes, ASoftSpeedBoundHoldsInASolvedGameThatIsStillANashEquilibrium) {
  const pilqr::Game free_game = pilqr::loadScenarioString(passingGame(""));
  const pilqr::Game bounded =
      pilqr::loadScenarioString(passingGame("    costs:\n      - {type: soft_bound, state: 3, max: 2.5, weight: 1000}"));
  ASSERT_EQ(bounded.agents[0].costs.size(), 1u);
  const pilqr::GameSolution free_solution = pilqr::solveGame(free_game, pilqr::SolveRequest{});
  const pilqr::GameSolution solution = pilqr::solveGame(bounded, pilqr::SolveRequest{});
  ASSERT_TRUE(free_solution.result.converged());
  ASSERT_TRUE(solution.result.converged());
  EXPECT_GT(topSpeed(free_game, free_solution.result.trajectory, 0), 2.7);  // the bound matters
  EXPECT_LT(topSpeed(bounded, solution.result.trajectory, 0), 2.55);         // and holds, softly
  pilqr::SolverOptions tight;
  tight.tolerance = 1e-12;
  tight.max_iterations = 500;
  const pilqr::NashCertificate certificate = pilqr::certifyNash(bounded, solution.result.trajectory, tight);
  EXPECT_TRUE(certificate.holds(1e-6)) << certificate.max_gap;
}

// docs/scenario-format.md lists every registered type with its summary.
TEST(CostTermTypes, TheScenarioFormatDocumentsEveryType) {
  std::ifstream in(std::string(PILQR_SCENARIO_DIR) + "/../docs/scenario-format.md");
  ASSERT_TRUE(in) << "docs/scenario-format.md not found";
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  for (const auto& type : pilqr::agentTermTypes()) {
    EXPECT_NE(doc.find("| `" + std::string(type.name) + "` | agent |"), std::string::npos) << type.name;
    EXPECT_NE(doc.find(std::string(type.summary)), std::string::npos) << type.name << ": " << type.summary;
  }
  for (const auto& type : pilqr::pairTermTypes()) {
    EXPECT_NE(doc.find("| `" + std::string(type.name) + "` | pair |"), std::string::npos) << type.name;
    EXPECT_NE(doc.find(std::string(type.summary)), std::string::npos) << type.name << ": " << type.summary;
  }
}

}  // namespace
