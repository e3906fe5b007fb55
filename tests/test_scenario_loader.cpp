// SPDX-License-Identifier: BSD-3-Clause
// Scenario YAML: valid files load with the documented semantics; broken ones
// raise an InputError naming the field and line.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/solver/solver_option_table.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

// A valid two-agent scenario; each case below breaks one thing in it.
const std::string kValid = R"(name: pair
dt: 0.1
horizon: 20
agents:
  - name: a
    dynamics: unicycle
    x0: [0.0, 0.0, 0.0, 1.0]
    goal: [5.0, 0.0, 0.0, 1.0]
    Q: [1.0, 1.0, 0.0, 1.0]
    R: [1.0, 1.0]
  - name: b
    dynamics: bicycle
    params: {wheelbase: 2.0}
    x0: [5.0, 0.5, 3.14, 1.0]
    goal: [0.0, 0.5, 3.14, 1.0]
    Q: [[1.0, 0.1, 0.0, 0.0], [0.1, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
    R: [1.0, 1.0]
    Qf: [5.0, 5.0, 0.0, 1.0]
couplings:
  - type: proximity
    agents: all
    d_prox: 2.0
    weight: 50.0
)";

std::string scenarioWith(const std::string& from, const std::string& to) {
  const auto at = kValid.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  std::string text = kValid;
  return text.replace(at, from.size(), to);
}

TEST(ScenarioLoader, LoadsTheDocumentedSemantics) {
  const Game game = loadScenarioString(kValid, "pair.yaml");
  EXPECT_EQ(game.name, "pair");
  EXPECT_EQ(game.integrator, Integrator::kRk4);  // the default
  ASSERT_EQ(game.agentCount(), 2);
  EXPECT_EQ(game.agents[0].tracking.Qf, game.agents[0].tracking.Q);  // Qf defaults to Q
  EXPECT_EQ(game.agents[0].tracking.u_ref, Vector::Zero(2));        // u_ref defaults to 0
  EXPECT_DOUBLE_EQ(game.agents[1].tracking.Q(0, 1), 0.1);             // full matrix
  EXPECT_DOUBLE_EQ(game.agents[0].tracking.Q(1, 1), 1.0);             // diagonal list
  EXPECT_DOUBLE_EQ(game.agents[0].tracking.Q(0, 1), 0.0);
  ASSERT_EQ(game.couplings.size(), 1u);
  EXPECT_EQ(game.couplings[0].dim, 2);
  EXPECT_TRUE(game.couplings[0].symmetric());
  EXPECT_EQ(game.stateDim(), 8);
}

TEST(ScenarioLoader, PerAgentWeightsMakeAnAsymmetricPair) {
  const Game game = loadScenarioString(scenarioWith("weight: 50.0", "weight: {a: 50.0, b: 10.0}"));
  EXPECT_DOUBLE_EQ(game.couplings[0].weight_first, 50.0);
  EXPECT_DOUBLE_EQ(game.couplings[0].weight_second, 10.0);
  const PotentialCheck check = checkPotential(game);
  EXPECT_FALSE(check.is_potential);
  ASSERT_EQ(check.violations.size(), 1u);
  EXPECT_NE(check.violations[0].find("(a, b)"), std::string::npos);
}

TEST(ScenarioLoader, QuadrotorPairsUseThreeDimensionalDistance) {
  const Game game = loadScenarioFile(test::scenarioPath("quad_swap.yaml"));
  EXPECT_EQ(game.couplings.at(0).dim, 3);
}

struct BrokenCase {
  std::string label;
  std::string text;
  std::string field;    // expected in the error's field path
  std::string message;  // expected somewhere in the message
  int line;             // expected 1-based line, 0 = not checked
};

void PrintTo(const BrokenCase& c, std::ostream* os) { *os << c.label; }

class BrokenScenario : public ::testing::TestWithParam<BrokenCase> {};

TEST_P(BrokenScenario, NamesTheField) {
  const BrokenCase& c = GetParam();
  try {
    loadScenarioString(c.text, "broken.yaml");
    FAIL() << "no error for " << c.label;
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    if (c.line > 0) EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("broken.yaml", 0), 0u) << e.what();
  }
}

std::string exact(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

// Every option of the solver option table can be set in the solver block.
TEST(ScenarioLoader, SolverBlockTakesEveryTableOption) {
  std::string block = "solver:\n";
  SolverOptions expected;
  for (const auto& spec : solverOptionTable()) {
    // A value other than the default, acceptable for the option.
    const double d = getSolverOption(spec, SolverOptions{});
    const double value = spec.kind == OptionKind::kFlag ? 1.0 - d : spec.kind == OptionKind::kInteger ? d + 3 : d * 1.5 + 0.5;
    ASSERT_EQ(solverOptionProblem(spec, value), "") << spec.name;
    block += std::string("  ") + spec.name + ": " +
             (spec.kind == OptionKind::kFlag ? (value != 0.0 ? "true" : "false") : exact(value)) + "\n";
    setSolverOption(spec, value, expected);
  }
  const Game game = loadScenarioString(kValid + block, "pair.yaml");
  SolverOptions loaded;
  applySolverSettings(game.solver_defaults.settings, loaded);
  for (const auto& spec : solverOptionTable())
    EXPECT_EQ(getSolverOption(spec, loaded), getSolverOption(spec, expected)) << spec.name;
  EXPECT_EQ(game.solver_defaults.max_iterations, expected.max_iterations);
}

TEST(ScenarioLoader, DirectoryAndMissingFileHaveTheirOwnMessages) {
  try {
    loadScenarioFile(PILQR_SCENARIO_DIR);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  try {
    loadScenarioFile(std::string(PILQR_SCENARIO_DIR) + "/no_such.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no such scenario file"), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BrokenScenario,
    ::testing::Values(
        BrokenCase{"syntax", scenarioWith("horizon: 20", "horizon: [20"), "", "YAML syntax error", 0},
        BrokenCase{"unknown dynamics", scenarioWith("dynamics: unicycle", "dynamics: unicycel"),
                   "agents[0].dynamics", "did you mean 'unicycle'", 6},
        BrokenCase{"unknown field", scenarioWith("horizon: 20", "horizon: 20\nintegrater: euler"), "integrater",
                   "did you mean 'integrator'", 4},
        BrokenCase{"short x0", scenarioWith("x0: [0.0, 0.0, 0.0, 1.0]", "x0: [0.0, 0.0, 0.0]"), "agents[0].x0",
                   "has 3 entries", 7},
        BrokenCase{"dt zero", scenarioWith("dt: 0.1", "dt: 0"), "dt", "must be positive", 2},
        BrokenCase{"dt negative", scenarioWith("dt: 0.1", "dt: -0.1"), "dt", "must be positive", 2},
        BrokenCase{"horizon zero", scenarioWith("horizon: 20", "horizon: 0"), "horizon", "positive", 3},
        BrokenCase{"horizon huge", scenarioWith("horizon: 20", "horizon: 2000000000"), "horizon", "GiB", 3},
        BrokenCase{"R not PD", scenarioWith("R: [1.0, 1.0]\n  - name: b", "R: [1.0, 0.0]\n  - name: b"), "agents[0].R",
                   "positive definite", 10},
        BrokenCase{"Q not PSD", scenarioWith("Q: [1.0, 1.0, 0.0, 1.0]", "Q: [1.0, -1.0, 0.0, 1.0]"), "agents[0].Q",
                   "positive semidefinite", 9},
        BrokenCase{"Q not symmetric", scenarioWith("[0.1, 1.0, 0.0, 0.0]", "[0.3, 1.0, 0.0, 0.0]"), "agents[1].Q",
                   "symmetric", 16},
        BrokenCase{"NaN", scenarioWith("goal: [5.0, 0.0, 0.0, 1.0]", "goal: [.nan, 0.0, 0.0, 1.0]"),
                   "agents[0].goal[0]", "finite", 8},
        BrokenCase{"string number", scenarioWith("d_prox: 2.0", "d_prox: far"), "couplings[0].d_prox", "number", 0},
        BrokenCase{"d_prox zero", scenarioWith("d_prox: 2.0", "d_prox: 0"), "couplings[0].d_prox", "positive", 0},
        BrokenCase{"negative weight", scenarioWith("weight: 50.0", "weight: -5"), "couplings[0].weight", "non-negative", 0},
        BrokenCase{"duplicate name", scenarioWith("name: b", "name: a"), "agents[1].name", "duplicate", 11},
        BrokenCase{"unknown agent", scenarioWith("agents: all", "agents: [a, c]"), "couplings[0].agents[1]",
                   "unknown agent 'c'", 0},
        BrokenCase{"agent twice", scenarioWith("agents: all", "agents: [a, a]"), "couplings[0].agents[1]", "twice", 0},
        BrokenCase{"missing R", scenarioWith("    R: [1.0, 1.0]\n  - name: b", "  - name: b"), "agents[0]",
                   "missing required field 'R'", 0},
        BrokenCase{"zero agents", "dt: 0.1\nhorizon: 10\nagents: []\n", "agents", "at least one agent", 3},
        BrokenCase{"unknown integrator", scenarioWith("horizon: 20", "horizon: 20\nintegrator: rk45"), "integrator",
                   "unknown integrator", 4},
        BrokenCase{"unknown param", scenarioWith("{wheelbase: 2.0}", "{wheelbas: 2.0}"), "agents[1].params",
                   "no parameter 'wheelbas'", 0},
        BrokenCase{"wrong type", scenarioWith("horizon: 20", "horizon: [1, 2]"), "horizon", "expected a number", 3},
        BrokenCase{"weight map missing agent", scenarioWith("weight: 50.0", "weight: {a: 1.0}"),
                   "couplings[0].weight", "no weight given for agent 'b'", 0},
        BrokenCase{"duplicate top-level key", scenarioWith("horizon: 20", "horizon: 20\ndt: 0.2"), "dt",
                   "duplicate key 'dt' (first given at line 2)", 4},
        BrokenCase{"duplicate nested key", scenarioWith("R: [1.0, 1.0]\n  - name: b", "R: [1.0, 1.0]\n    Q: [1, 1, 1, 1]\n  - name: b"),
                   "agents[0].Q", "duplicate key 'Q' (first given at line 9)", 11},
        BrokenCase{"number out of range", scenarioWith("dt: 0.1", "dt: 1e400"), "dt", "out of range: '1e400'", 2},
        BrokenCase{"empty", "", "", "the scenario is empty", 0},
        BrokenCase{"comments only", "# nothing here\n", "", "the scenario is empty", 0},
        BrokenCase{"unknown solver option", kValid + "solver: {dynamics_curvatur: false}\n", "solver.dynamics_curvatur",
                   "did you mean 'dynamics_curvature'", 24},
        BrokenCase{"solver option not a bool", kValid + "solver: {dynamics_curvature: 3}\n", "solver.dynamics_curvature",
                   "expected true or false", 24},
        BrokenCase{"solver option below its minimum", kValid + "solver: {regularization_factor: 0.5}\n",
                   "solver.regularization_factor", "expected a number > 1", 24}),
    [](const ::testing::TestParamInfo<BrokenCase>& info) {
      return std::regex_replace(info.param.label, std::regex("[^A-Za-z0-9]"), "_");
    });

}  // namespace
}  // namespace pilqr
