// SPDX-License-Identifier: BSD-3-Clause
// Every registered constraint type (pilqr/constraints/constraint_registry.hpp)
// against the contract of pilqr/constraints/constraint.hpp, from one example
// line per type: each row's gradient and exact Hessian blocks against finite
// differences of its value, the Gauss-Newton part against the gradient's
// outer product, linearity, the pair rows' active distance, restriction to
// a sub-game, a rebuild from its own arguments, its declared geometry, and
// its row in docs/constraints.md. A registered type without an example line
// fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "pilqr/constraints/constraint_registry.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

// One line per registered type (more for types with variants): the fields of
// a scenario `constraints:` entry, as a YAML flow mapping without type and agents.
struct Example {
  std::string type, fields;
};
void PrintTo(const Example& e, std::ostream* os) { *os << e.type << " {" << e.fields << "}"; }

const std::vector<Example>& examples() {
  static const std::vector<Example> list = {
      {"min_distance", "distance: 1.5"},
      {"obstacle", "center: [0.3, -0.2], radius: 1.0"},        // a cylinder
      {"obstacle", "center: [0.1, 0.4, 0.5], radius: 1.0"},    // a sphere
      {"halfplane", "normal: [0.6, 0.8], offset: -2.0"},
      {"halfplane", "normal: [0.0, 0.6, 0.8], offset: -2.0"},  // xyz for quadrotors, xy for the others
      // A road bending at two vertices (smoothed), a disc footprint; then a car's rectangle (3 circles that turn
      // with the unicycle's heading; the other agents are the circle around it).
      {"road", "left: [[-6.0, 1.2], [0.0, 1.6], [6.0, 0.7]], right: [[-6.0, -1.4], [0.5, -1.1], [6.0, -1.3]], "
               "width: 0.8"},
      {"road", "left: [[-6.0, 1.2], [0.0, 1.6], [6.0, 0.7]], right: [[-6.0, -1.4], [6.0, -1.3]], length: 1.6, "
               "width: 0.6, margin: 0.1"},
      {"polygon_obstacle", "points: [[0.2, -0.6], [1.4, 0.1], [0.5, 1.1], [-0.4, 0.2]], radius: 0.3"},  // convex
      {"polygon_obstacle", "points: [[-1, -1], [1, -1], [1, 0], [0, 0], [0, 1], [-1, 1]], length: 1.0, width: 0.5, "
                           "margin: 0.05"},  // an L (concave), a rectangle footprint
      {"polygon_obstacle", "points: [[-1, -1], [1, -1], [0, 1]]"},  // a point agent (radius 0)
  };
  return list;
}

// Two quadrotors, a unicycle and a double integrator under the example, `agents: all`.
Game exampleGame(const Example& e) {
  std::string text = R"(dt: 0.1
horizon: 6
agents:
)";
  const char* agents[][3] = {{"q1", "quadrotor6d", "6"}, {"q2", "quadrotor6d", "6"}, {"car", "unicycle", "4"},
                             {"di", "double_integrator", "4"}};
  for (const auto& a : agents) {
    const int nx = std::stoi(a[2]);
    std::string state = "[";
    for (int i = 0; i < nx; ++i) state += std::string(i ? ", " : "") + "0.0";
    state += "]";
    std::string control = std::string(a[1]) == "quadrotor6d" ? "[1.0, 1.0, 1.0, 1.0, 1.0, 1.0]" : "[1.0, 1.0]";
    std::string weights = "[";
    for (int i = 0; i < nx; ++i) weights += std::string(i ? ", " : "") + "1.0";
    weights += "]";
    text += "  - {name: " + std::string(a[0]) + ", dynamics: " + a[1] + ", x0: " + state + ", goal: " + state +
            ", Q: " + weights + ", R: " + control + "}\n";
  }
  text += "constraints:\n  - {type: " + e.type + ", agents: all, " + e.fields + "}\n";
  return loadScenarioString(text, "example.yaml");
}

// A row's states and its derivative storage, as ConstraintSet lays them out.
struct RowCase {
  Vector xa, xb;
  int na = 0, nb = 0;
};

RowCase randomRow(const Game& game, const RowAgents& agents, std::mt19937& rng) {
  RowCase c;
  c.na = game.agents[agents.a].dynamics->stateDim();
  c.nb = agents.pair() ? game.agents[agents.b].dynamics->stateDim() : 0;
  c.xa = test::randomVector(c.na, rng, -2.0, 2.0);
  c.xb = test::randomVector(c.nb, rng, -2.0, 2.0);
  return c;
}

Vector gradient(const Constraint& c, int j, int k, const Vector& xa, const Vector& xb) {
  Vector g = Vector::Zero(xa.size() + xb.size());
  RowGradient segments{g.head(xa.size()), g.tail(xb.size())};
  c.addGradient(j, k, xa, xb, 1.0, segments);
  return g;
}

// The row's Hessian (exact, or the Gauss-Newton outer product) over (xa, xb).
Matrix hessian(const Constraint& c, int j, int k, const Vector& xa, const Vector& xb, bool outer) {
  const int na = static_cast<int>(xa.size()), nb = static_cast<int>(xb.size());
  Matrix h = Matrix::Zero(na + nb, na + nb);
  RowHessian blocks{h.block(0, 0, na, na), h.block(0, na, na, nb), h.block(na, 0, nb, na), h.block(na, na, nb, nb)};
  if (outer)
    c.addOuter(j, k, xa, xb, 1.0, blocks);
  else
    c.addHessian(j, k, xa, xb, 1.0, blocks);
  return h;
}

class ConstraintTypeTest : public ::testing::TestWithParam<Example> {
 protected:
  void SetUp() override {
    game_ = exampleGame(GetParam());
    ASSERT_EQ(game_.constraints.size(), 1u);
    constraint_ = game_.constraints[0];
  }
  Game game_;
  ConstraintPtr constraint_;
};

TEST_P(ConstraintTypeTest, DeclaresItsTypeRowsAndText) {
  const Constraint& c = *constraint_;
  EXPECT_EQ(c.type(), GetParam().type);
  EXPECT_EQ(c.agents(), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_GT(c.rowCount(), 0);
  EXPECT_FALSE(c.units().empty());
  EXPECT_FALSE(c.summary().empty());
  for (int j = 0; j < c.rowCount(); ++j) {
    const RowAgents r = c.rowAgents(j);
    EXPECT_TRUE(std::count(c.agents().begin(), c.agents().end(), r.a)) << j;
    if (r.pair()) {
      EXPECT_LT(r.a, r.b) << j;
      EXPECT_TRUE(std::count(c.agents().begin(), c.agents().end(), r.b)) << j;
    }
  }
}

TEST_P(ConstraintTypeTest, DerivativesMatchFiniteDifferences) {
  const Constraint& c = *constraint_;
  std::mt19937 rng(17);
  const double h = 1e-6;
  for (int trial = 0; trial < 4; ++trial)
    for (int j = 0; j < c.rowCount(); ++j) {
      const int k = 1 + (trial + j) % game_.horizon;
      const RowCase rc = randomRow(game_, c.rowAgents(j), rng);
      const int n = rc.na + rc.nb;
      Vector x(n);
      x << rc.xa, rc.xb;
      const auto value = [&](const Vector& z) { return c.value(j, k, z.head(rc.na), z.tail(rc.nb)); };
      const auto grad = [&](const Vector& z) { return gradient(c, j, k, z.head(rc.na), z.tail(rc.nb)); };
      const Vector g = grad(x);
      const Matrix H = hessian(c, j, k, rc.xa, rc.xb, false);
      const Matrix outer = hessian(c, j, k, rc.xa, rc.xb, true);
      for (int e = 0; e < n; ++e) {
        Vector xp = x, xm = x;
        xp(e) += h;
        xm(e) -= h;
        EXPECT_NEAR(g(e), (value(xp) - value(xm)) / (2 * h), 1e-7) << "row " << j << " entry " << e;
        EXPECT_LT((H.col(e) - (grad(xp) - grad(xm)) / (2 * h)).cwiseAbs().maxCoeff(), 1e-6)
            << "row " << j << " entry " << e;
      }
      EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-12) << "row " << j;
      EXPECT_LT((outer - g * g.transpose()).cwiseAbs().maxCoeff(), 1e-12) << "row " << j;
      if (c.linear()) EXPECT_EQ(H.cwiseAbs().maxCoeff(), 0.0) << "row " << j;
      // Scale and accumulation: the blocks are added into, times the scale.
      Vector twice = g;
      RowGradient segments{twice.head(rc.na), twice.tail(rc.nb)};
      c.addGradient(j, k, rc.xa, rc.xb, 2.0, segments);
      EXPECT_LT((twice - 3.0 * g).cwiseAbs().maxCoeff(), 1e-12) << "row " << j;
    }
}

TEST_P(ConstraintTypeTest, PairRowsHoldBeyondTheirActiveDistance) {
  const Constraint& c = *constraint_;
  std::mt19937 rng(5);
  for (int j = 0; j < c.rowCount(); ++j) {
    const RowAgents r = c.rowAgents(j);
    if (!r.pair() || !std::isfinite(c.activeDistance(j))) continue;
    RowCase rc = randomRow(game_, r, rng);
    const int dim = proximityDim(*game_.agents[r.a].dynamics, *game_.agents[r.b].dynamics);
    rc.xb.head(dim) = rc.xa.head(dim);
    rc.xb(1) += 1.01 * c.activeDistance(j);
    EXPECT_LT(c.value(j, 1, rc.xa, rc.xb), 0.0) << "row " << j;
    rc.xb(1) = rc.xa(1) + 0.5 * c.activeDistance(j);
    EXPECT_GT(c.value(j, 1, rc.xa, rc.xb), 0.0) << "row " << j << ": active within its distance";
  }
}

// Row values of `c` by agents, at fixed random states per agent.
std::map<std::pair<int, int>, double> valuesByAgents(const Constraint& c, const std::vector<Vector>& x,
                                                     const std::vector<int>& game_index) {
  std::map<std::pair<int, int>, double> out;
  for (int j = 0; j < c.rowCount(); ++j) {
    const RowAgents r = c.rowAgents(j);
    const Vector none;
    out[{game_index[r.a], r.pair() ? game_index[r.b] : -1}] = c.value(j, 2, x[r.a], r.pair() ? x[r.b] : none);
  }
  return out;
}

TEST_P(ConstraintTypeTest, RestrictsToSubGamesAndRebuildsFromItsArguments) {
  const Constraint& c = *constraint_;
  std::mt19937 rng(9);
  std::vector<Vector> x;
  for (const auto& a : game_.agents) x.push_back(test::randomVector(a.dynamics->stateDim(), rng, -2.0, 2.0));
  const std::vector<int> identity = {0, 1, 2, 3};
  const auto all = valuesByAgents(c, x, identity);

  // The sub-game of agents 1 and 2 (q2, car): the rows among them, renumbered.
  const std::vector<int> local = {-1, 0, 1, -1};
  const ConstraintPtr sub = c.restrictedTo(local);
  ASSERT_TRUE(sub);
  EXPECT_EQ(sub->agents(), (std::vector<int>{0, 1}));
  const auto kept = valuesByAgents(*sub, {x[1], x[2]}, {1, 2});
  for (const auto& [agents, v] : kept) EXPECT_EQ(v, all.at(agents)) << agents.first << "," << agents.second;
  const auto inside = [](int a) { return a == 1 || a == 2; };
  std::size_t expected = 0;
  for (const auto& [agents, v] : all) expected += inside(agents.first) && (agents.second < 0 || inside(agents.second));
  EXPECT_EQ(kept.size(), expected);
  // Nobody left: nothing left.
  EXPECT_FALSE(c.restrictedTo({-1, -1, -1, -1}));

  // Its own arguments build it again.
  const ConstraintPtr again = makeConstraint(c.type(), c.arguments(), c.agents(), constraintContext(game_));
  EXPECT_EQ(valuesByAgents(*again, x, identity), all);
  EXPECT_EQ(again->summary(), c.summary());
}

TEST_P(ConstraintTypeTest, DeclaresGeometryInTheSharedVocabulary) {
  const Constraint& c = *constraint_;
  const auto geometry = c.geometry();
  EXPECT_FALSE(geometry.empty());
  const auto& kinds = constraintShapeKinds();
  for (const ConstraintShape& s : geometry) {
    EXPECT_TRUE(std::count(kinds.begin(), kinds.end(), s.kind)) << s.kind;
    for (int a : s.agents) EXPECT_TRUE(std::count(c.agents().begin(), c.agents().end(), a)) << s.kind;
    EXPECT_FALSE(s.fields.keys().empty()) << s.kind;
  }
}

TEST_P(ConstraintTypeTest, WarnsExactlyAboutViolatedStarts) {
  const Constraint& c = *constraint_;
  std::mt19937 rng(21);
  int violated = 0, held = 0;
  for (int trial = 0; trial < 40; ++trial)
    for (int j = 0; j < c.rowCount(); ++j) {
      const RowCase rc = randomRow(game_, c.rowAgents(j), rng);
      const bool violates = c.value(j, 0, rc.xa, rc.xb) > 0.0;
      const std::string warning = c.startWarning(j, rc.xa, rc.xb, "A", "B");
      EXPECT_EQ(warning.empty(), !violates) << "row " << j << ": " << warning;
      if (violates) EXPECT_NE(warning.find("'A'"), std::string::npos) << warning;
      (violates ? violated : held)++;
    }
  EXPECT_GT(violated, 0);  // the draws cover both cases
  EXPECT_GT(held, 0);
}

INSTANTIATE_TEST_SUITE_P(Registered, ConstraintTypeTest, ::testing::ValuesIn(examples()));

TEST(ConstraintRegistry, EveryRegisteredTypeHasAnExample) {
  for (const auto& t : constraintTypes()) {
    const bool listed =
        std::any_of(examples().begin(), examples().end(), [&](const Example& e) { return e.type == t.name; });
    EXPECT_TRUE(listed) << "constraint type '" << t.name << "' has no line in examples(): add one";
    EXPECT_GE(t.min_agents, 1) << t.name;
    EXPECT_FALSE(t.summary.empty()) << t.name;
  }
}

TEST(ConstraintRegistry, UnknownTypesAndBadFieldsAreNamed) {
  const Game game = exampleGame(examples().front());
  try {
    makeConstraint(game, "obstacel", TermArguments(), {0});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown constraint type 'obstacel'"), std::string::npos) << e.what();
  }
  try {
    makeConstraint(game, "obstacle", TermArguments().with("center", Vector::Zero(2)).with("radius", -1.0), {0});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("radius: must be positive"), std::string::npos) << e.what();
  }
  EXPECT_THROW(makeConstraint(game, "min_distance", TermArguments().with("distance", 1.0), {2, 1}),
               std::invalid_argument);  // not ascending
}

TEST(ConstraintRegistry, DocsListEveryTypeWithItsSummary) {
  std::ifstream in(std::string(PILQR_SCENARIO_DIR) + "/../docs/constraints.md");
  ASSERT_TRUE(in) << "docs/constraints.md";
  std::stringstream text;
  text << in.rdbuf();
  for (const auto& t : constraintTypes())
    EXPECT_NE(text.str().find("| `" + std::string(t.name) + "` | " + std::string(t.summary) + " |"), std::string::npos)
        << "docs/constraints.md has no table row for '" << t.name << "' with the registry's summary";
}

}  // namespace
}  // namespace pilqr
