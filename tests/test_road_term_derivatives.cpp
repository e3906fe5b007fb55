// SPDX-License-Identifier: BSD-3-Clause
// The road terms against finite differences of their own value where they
// matter: near a curving lane (its arcs and their joins), with the projection
// hints of a solve, the bicycle's lateral acceleration, a footprint pair at
// angles. The gradient (differences of the value), the exact Hessian
// (differences of the gradient) and a positive semidefinite Gauss-Newton
// model. (test_cost_term_types.cpp checks every registered type at generic points.)
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>

#include "pilqr/costs/cost_registry.hpp"

namespace {

using pilqr::AgentTermContext;
using pilqr::Matrix;
using pilqr::TermArguments;
using pilqr::TermValue;
using pilqr::Vector;

TermValue num(double v) { return TermValue::ofNumber(v); }
TermValue list(std::vector<double> v) {
  std::vector<TermValue> l;
  for (double x : v) l.push_back(num(x));
  return TermValue::ofList(l);
}
TermValue rows(std::vector<std::vector<double>> r) {
  std::vector<TermValue> l;
  for (auto& row : r) l.push_back(list(row));
  return TermValue::ofList(l);
}

// A curving lane: a quarter circle of radius 20 sampled every 5 degrees, after a straight.
std::vector<std::vector<double>> curve(double radius_offset) {
  std::vector<std::vector<double>> p{{-20.0, -radius_offset}};
  for (int d = 0; d <= 90; d += 5) {
    const double a = d * M_PI / 180.0, r = 20.0 + radius_offset;
    p.push_back({r * std::sin(a), 20.0 - r * std::cos(a)});
  }
  return p;
}

struct RoadExample {
  TermArguments args;
  AgentTermContext context;
  double position_spread = 1.5;  // m around a point of the lane
};

AgentTermContext unicycle() {
  AgentTermContext c;
  c.state_dim = 4;
  c.control_dim = 2;
  c.dynamics = "unicycle";
  c.horizon = 5;
  return c;
}

AgentTermContext bicycle() {
  AgentTermContext c = unicycle();
  c.dynamics = "bicycle";
  c.params = {{"wheelbase", 2.7}};
  return c;
}

// One example per registered agent term type.
std::map<std::string, std::function<RoadExample()>> roadAgentExamples() {
  return {
      {"tracking",
       [] {
         RoadExample e{{}, unicycle()};
         e.args.set("goal", list({1, 2, 0.3, 5}));
         e.args.set("Q", list({1, 2, 0.5, 1}));
         e.args.set("R", list({0.2, 0.1}));
         return e;
       }},
      {"lane",
       [] {
         RoadExample e{{}, unicycle()};
         e.args.set("centre", rows(curve(0.0)));
         e.args.set("nominal_speed", num(8));
         e.args.set("weight_lateral", num(2));
         e.args.set("weight_heading", num(3));
         e.args.set("weight_speed", num(0.5));
         e.args.set("speed_trend", num(-1.5));
         return e;
       }},
      {"road",
       [] {
         RoadExample e{{}, unicycle()};
         e.args.set("left", rows(curve(-1.0)));
         e.args.set("right", rows(curve(1.0)));
         e.args.set("length", num(4.5));
         e.args.set("width", num(1.8));
         e.args.set("margin", num(0.2));
         e.position_spread = 2.5;
         return e;
       }},
      {"reference",
       [] {
         RoadExample e{{}, unicycle()};
         e.args.set("states", rows({{0, 0, 0, 5}, {0.5, 0, 0.1, 5}, {1, 0.1, 0.2, 6}}));
         e.args.set("Q", list({1, 1, 0.5, 0.2}));
         return e;
       }},
      {"acceleration_limits",
       [] {
         RoadExample e{{}, bicycle()};
         e.args.set("longitudinal_max", num(0.3));
         e.args.set("lateral_max", num(0.5));
         e.args.set("speed_min", num(10));
         return e;
       }},
      {"moving_obstacle",
       [] {
         RoadExample e{{}, unicycle()};
         e.args.set("positions", rows({{12, 5}, {13, 5.5}, {14, 6}, {15, 6.5}, {16, 7}, {17, 7.5}}));
         e.args.set("headings", list({0.1, 0.1, 0.15, 0.2, 0.2, 0.2}));
         e.args.set("obstacle_length", num(4.5));
         e.args.set("obstacle_width", num(1.8));
         e.args.set("length", num(4));
         e.args.set("width", num(2));
         e.position_spread = 3.0;
         return e;
       }},
  };
}

// A point near the example's lane (the quarter circle), heading roughly along it.
void randomPoint(std::mt19937& rng, double spread, Vector& x, Vector& u) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double a = (45.0 + 40.0 * unit(rng)) * M_PI / 180.0;
  x.resize(4);
  u.resize(2);
  x << 20.0 * std::sin(a) + spread * unit(rng), 20.0 - 20.0 * std::cos(a) + spread * unit(rng),
      a + 0.4 * unit(rng), 6.0 + 3.0 * unit(rng);
  u << 0.3 * unit(rng), 2.0 * unit(rng);
}

struct RoadBlocks {
  Vector lx, lu;
  Matrix lxx, luu, lux, lxx_gn, luu_gn, lux_gn;
};

RoadBlocks derivatives(const pilqr::AgentCostTerm& term, const pilqr::TermKnot& knot, const Vector& x, const Vector& u,
                   pilqr::TermData* data) {
  const int nx = static_cast<int>(x.size()), nu = static_cast<int>(u.size());
  RoadBlocks b{Vector::Zero(nx), Vector::Zero(nu), Matrix::Zero(nx, nx), Matrix::Zero(nu, nu), Matrix::Zero(nu, nx),
           Matrix::Zero(nx, nx), Matrix::Zero(nu, nu), Matrix::Zero(nu, nx)};
  pilqr::AgentDerivatives d{b.lx, b.lu, b.lxx, b.luu, b.lux, b.lxx_gn, b.luu_gn, b.lux_gn};
  term.addDerivatives(knot, x, u, 1.0, d, data);
  if (term.constantHessian()) term.addConstantHessian(knot.terminal, 1.0, b.lxx, b.luu);
  return b;
}

TEST(RoadTermDerivatives, AgentTermDerivativesMatchFiniteDifferences) {
  const auto examples = roadAgentExamples();
  std::mt19937 rng(7);
  for (const auto& type : pilqr::agentTermTypes()) {
    if (!examples.count(std::string(type.name))) continue;
    const RoadExample ex = examples.at(std::string(type.name))();
    const pilqr::AgentCostTermPtr term = type.make(ex.args, ex.context);
    int active = 0;
    for (int trial = 0; trial < 60; ++trial) {
      Vector x, u;
      randomPoint(rng, ex.position_spread, x, u);
      const bool terminal = term->hasTerminal() && trial % 3 == 2;
      if (!terminal && !term->hasStage()) continue;
      const pilqr::TermKnot knot{terminal ? ex.context.horizon : trial % ex.context.horizon, terminal};
      if (terminal) u.resize(0);
      auto data = term->createData(ex.context.horizon);
      const int nx = 4, nu = static_cast<int>(u.size()), n = nx + nu;
      auto valueAt = [&](const Vector& z) { return term->value(knot, z.head(nx), z.tail(nu), data.get()); };
      auto gradientAt = [&](const Vector& z) {
        const RoadBlocks b = derivatives(*term, knot, z.head(nx), z.tail(nu), data.get());
        Vector g(n);
        g << b.lx, b.lu;
        return g;
      };
      Vector z(n);
      z << x, u;
      if (valueAt(z) <= 1e-9) continue;
      ++active;
      const RoadBlocks b = derivatives(*term, knot, x, u, data.get());
      Matrix H(n, n), Hgn(n, n);
      H << b.lxx, b.lux.transpose(), b.lux, b.luu;
      Hgn << b.lxx_gn, b.lux_gn.transpose(), b.lux_gn, b.luu_gn;
      const double h = 1e-6;
      Vector g_fd(n);
      Matrix H_fd(n, n);
      for (int i = 0; i < n; ++i) {
        Vector zp = z, zm = z;
        zp(i) += h;
        zm(i) -= h;
        g_fd(i) = (valueAt(zp) - valueAt(zm)) / (2 * h);
        H_fd.col(i) = (gradientAt(zp) - gradientAt(zm)) / (2 * h);
      }
      Vector g = gradientAt(z);
      const double scale = 1.0 + g_fd.cwiseAbs().maxCoeff();
      EXPECT_LT((g - g_fd).cwiseAbs().maxCoeff(), 1e-4 * scale) << type.name << " gradient at " << z.transpose()
                                                                << "\n" << g.transpose() << "\n" << g_fd.transpose();
      if (!term->constantHessian()) {
        const double hscale = 1.0 + H_fd.cwiseAbs().maxCoeff();
        EXPECT_LT((H - H_fd).cwiseAbs().maxCoeff(), 1e-4 * hscale) << type.name << " Hessian at " << z.transpose()
                                                                   << "\n" << H << "\n" << H_fd;
        const double min_eig = Eigen::SelfAdjointEigenSolver<Matrix>(0.5 * (Hgn + Hgn.transpose())).eigenvalues()(0);
        EXPECT_GE(min_eig, -1e-9 * hscale) << type.name << " Gauss-Newton Hessian is indefinite";
      }
    }
    EXPECT_GE(active, 10) << type.name << ": too few sample points where the term is active";
  }
}

// Pair terms: general-form terms on both agents' states; difference-form ones are checked by test_costs.
struct RoadPairExample {
  TermArguments args;
};

std::map<std::string, std::function<RoadPairExample()>> roadPairExamples() {
  return {
      {"proximity",
       [] {
         RoadPairExample e;
         e.args.set("d_prox", num(2));
         return e;
       }},
      {"footprint_proximity",
       [] {
         RoadPairExample e;
         e.args.set("length", list({4.5, 6}));
         e.args.set("width", list({1.8, 2.2}));
         e.args.set("d_prox", num(0.5));
         return e;
       }},
  };
}

TEST(RoadTermDerivatives, GeneralPairTermDerivativesMatchFiniteDifferences) {
  const auto examples = roadPairExamples();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const auto& type : pilqr::pairTermTypes()) {
    if (!examples.count(std::string(type.name))) continue;
    const pilqr::PairCostTermPtr term = type.make(examples.at(std::string(type.name))().args);
    if (term->differenceForm()) continue;
    int active = 0;
    for (int trial = 0; trial < 60; ++trial) {
      Vector z(8);
      z << 0, 0, 0.5 * unit(rng), 5, 4.0 * unit(rng), 3.0 * unit(rng), 3.0 * unit(rng), 5;
      auto valueAt = [&](const Vector& w) { return term->value(0, w.head(4), w.tail(4), 2); };
      auto blocksAt = [&](const Vector& w, Vector& g, Matrix& H, Matrix& Hgn) {
        g.setZero(8);
        H.setZero(8, 8);
        Hgn.setZero(8, 8);
        Matrix hii = Matrix::Zero(4, 4), hij = hii, hjj = hii, hii_gn = hii, hij_gn = hii, hjj_gn = hii;
        pilqr::PairBlocks b{g.head(4), g.tail(4), hii, hij, hjj, hii_gn, hij_gn, hjj_gn};
        term->addDerivatives(0, w.head(4), w.tail(4), 2, 1.0, b);
        H << hii, hij, hij.transpose(), hjj;
        Hgn << hii_gn, hij_gn, hij_gn.transpose(), hjj_gn;
      };
      if (z.segment<2>(4).norm() >= term->reach()) {
        EXPECT_EQ(valueAt(z), 0.0) << type.name << " is not zero beyond its reach";
        continue;
      }
      if (valueAt(z) <= 1e-9) continue;
      ++active;
      Vector g, gp, gm;
      Matrix H, Hgn, Hp, Hm, tmp;
      blocksAt(z, g, H, Hgn);
      const double h = 1e-6;
      Vector g_fd(8);
      Matrix H_fd(8, 8);
      for (int i = 0; i < 8; ++i) {
        Vector zp = z, zm = z;
        zp(i) += h;
        zm(i) -= h;
        g_fd(i) = (valueAt(zp) - valueAt(zm)) / (2 * h);
        blocksAt(zp, gp, Hp, tmp);
        blocksAt(zm, gm, Hm, tmp);
        H_fd.col(i) = (gp - gm) / (2 * h);
      }
      EXPECT_LT((g - g_fd).cwiseAbs().maxCoeff(), 1e-4 * (1.0 + g_fd.cwiseAbs().maxCoeff())) << type.name;
      EXPECT_LT((H - H_fd).cwiseAbs().maxCoeff(), 1e-4 * (1.0 + H_fd.cwiseAbs().maxCoeff()))
          << type.name << "\n" << H << "\n" << H_fd;
      EXPECT_GE(Eigen::SelfAdjointEigenSolver<Matrix>(Hgn).eigenvalues()(0), -1e-9) << type.name;
    }
    EXPECT_GE(active, 10) << type.name << ": too few sample points where the term is active";
  }
}

}  // namespace
