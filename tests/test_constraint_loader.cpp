// SPDX-License-Identifier: BSD-3-Clause
// The constrained part of the scenario format (docs/constraints.md): bounds
// and the `constraints:` list load with the documented semantics; each broken
// field is an InputError naming the field and its line; suspicious starts are
// warnings naming the agent and the constraint.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "pilqr/constraints/constraint_registry.hpp"
#include "pilqr/io/result_json.hpp"
#include "pilqr/io/result_reader.hpp"
#include "pilqr/io/run_json.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/io/scenario_warnings.hpp"
#include "pilqr/game/objective.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

using pilqr::kInf;

// Three agents (two unicycles, one quadrotor) with every new field; each case
// below breaks one thing in it. Line numbers are part of the cases.
const std::string kConstrained = R"(name: fenced
dt: 0.1
horizon: 10
agents:
  - name: a
    dynamics: unicycle
    x0: [0.0, 0.0, 0.0, 1.0]
    goal: [5.0, 0.0, 0.0, 1.0]
    Q: [1.0, 1.0, 0.0, 1.0]
    R: [1.0, 1.0]
    u_min: [-1.0, -2.0]
    u_max: [1.0, 2.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]
    x_max: [.inf, .inf, .inf, 4.0]
  - name: b
    dynamics: unicycle
    x0: [0.0, 5.0, 0.0, 1.0]
    goal: [5.0, 5.0, 0.0, 1.0]
    Q: [1.0, 1.0, 0.0, 1.0]
    R: [1.0, 1.0]
    u_max: [1.0, .inf]
  - name: q
    dynamics: quadrotor6d
    x0: [0.0, -5.0, 1.0, 0.0, 0.0, 0.0]
    goal: [5.0, -5.0, 1.0, 0.0, 0.0, 0.0]
    Q: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    R: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
constraints:
  - type: min_distance
    agents: all
    distance: 2.0
  - type: obstacle
    center: [2.5, 2.5]
    radius: 1.0
    agents: [b, a]
  - type: halfplane
    normal: [0.0, 3.0]
    offset: -8.0
    agents: [q]
  - type: obstacle
    center: [2.5, -5.0, 4.0]
    radius: 0.5
    agents: all
)";

std::string constrainedWith(const std::string& from, const std::string& to) {
  const auto at = kConstrained.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  std::string text = kConstrained;
  return text.replace(at, from.size(), to);
}

TEST(ConstraintLoader, LoadsBoundsAndConstraints) {
  std::vector<std::string> warnings;
  const Game game = loadScenarioString(kConstrained, "fenced.yaml", &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  EXPECT_TRUE(game.constrained());
  const Agent& a = game.agents[0];
  EXPECT_EQ(a.u_min, (Vector(2) << -1.0, -2.0).finished());
  EXPECT_EQ(a.x_min(3), 0.0);
  EXPECT_EQ(a.x_min(0), -kInf);
  EXPECT_EQ(a.x_max(2), kInf);
  // One side given: the other is filled with infinities, full length.
  const Agent& b = game.agents[1];
  ASSERT_EQ(b.u_min.size(), 2);
  EXPECT_EQ(b.u_min(0), -kInf);
  EXPECT_EQ(b.u_max(0), 1.0);
  EXPECT_EQ(b.u_max(1), kInf);
  EXPECT_FALSE(b.hasStateBounds());
  EXPECT_FALSE(game.agents[2].hasControlBounds());

  ASSERT_EQ(game.constraints.size(), 4u);
  const auto field = [&](int c, const std::string& key) { return game.constraints[c]->arguments().value(key); };
  EXPECT_EQ(game.constraints[0]->type(), "min_distance");
  EXPECT_EQ(game.constraints[0]->agents(), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(field(0, "distance").number, 2.0);
  EXPECT_EQ(game.constraints[1]->type(), "obstacle");
  EXPECT_EQ(game.constraints[1]->agents(), (std::vector<int>{0, 1}));  // ascending, whatever the order given
  EXPECT_EQ(game.constraints[1]->arguments().vector("center").size(), 2);
  EXPECT_EQ(field(1, "radius").number, 1.0);
  const Constraint& wall = *game.constraints[2];
  EXPECT_EQ(wall.type(), "halfplane");
  const Vector normal = wall.arguments().vector("normal");
  EXPECT_NEAR(normal.norm(), 1.0, 1e-15);  // normalized by the loader
  EXPECT_EQ(normal(1), 1.0);
  EXPECT_EQ(field(2, "offset").number, -8.0);  // a distance along the unit normal
  EXPECT_EQ(game.constraints[3]->arguments().vector("center").size(), 3);
}

TEST(ConstraintLoader, AllInAOneAgentGameIsVacuousNotWrong) {
  const std::string one = R"(dt: 0.1
horizon: 5
agents:
  - name: solo
    dynamics: double_integrator
    x0: [0.0, 0.0, 0.0, 0.0]
    goal: [1.0, 0.0, 0.0, 0.0]
    Q: [1.0, 1.0, 0.0, 0.0]
    R: [1.0, 1.0]
constraints:
  - type: min_distance
    agents: all
    distance: 1.0
)";
  const Game game = loadScenarioString(one, "one.yaml");
  ASSERT_EQ(game.constraints.size(), 1u);
  EXPECT_EQ(game.constraints[0]->agents(), (std::vector<int>{0}));
  EXPECT_EQ(game.constraints[0]->rowCount(), 0);
  std::string listed = one;
  listed.replace(listed.find("agents: all"), 11, "agents: [solo]");
  EXPECT_THROW(loadScenarioString(listed, "one.yaml"), InputError);
}

TEST(ConstraintLoader, UnconstrainedScenariosStayUnconstrained) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  EXPECT_FALSE(game.constrained());
  EXPECT_FALSE(game.agents[0].hasControlBounds());
}

// The scenario with its `constraints:` value replaced by `tail`.
std::string withConstraints(const std::string& tail) {
  return kConstrained.substr(0, kConstrained.find("constraints:") + 12) + tail;
}

struct BrokenConstraintCase {
  std::string label, text, field, message;
  int line;
};
void PrintTo(const BrokenConstraintCase& c, std::ostream* os) { *os << c.label; }

class BrokenConstraint : public ::testing::TestWithParam<BrokenConstraintCase> {};

TEST_P(BrokenConstraint, NamesTheFieldAndLine) {
  const BrokenConstraintCase& c = GetParam();
  try {
    loadScenarioString(c.text, "broken.yaml");
    FAIL() << "no error for " << c.label;
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), c.line) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BrokenConstraint,
    ::testing::Values(
        BrokenConstraintCase{"short u_min", constrainedWith("u_min: [-1.0, -2.0]", "u_min: [-1.0]"), "agents[0].u_min",
                   "has 1 entries, but dynamics 'unicycle' control has 2", 11},
        BrokenConstraintCase{"long x_max", constrainedWith("x_max: [.inf, .inf, .inf, 4.0]", "x_max: [.inf, .inf, .inf, 4.0, 1.0]"),
                   "agents[0].x_max", "has 5 entries, but dynamics 'unicycle' state has 4", 14},
        BrokenConstraintCase{"u_min above u_max", constrainedWith("u_min: [-1.0, -2.0]", "u_min: [-1.0, 3.0]"), "agents[0].u_min[1]",
                   "u_min[1] = 3 is above u_max[1] = 2", 11},
        BrokenConstraintCase{"x_min above x_max", constrainedWith("x_min: [-.inf, -.inf, -.inf, 0.0]", "x_min: [-.inf, -.inf, -.inf, 5.0]"),
                   "agents[0].x_min[3]", "x_min[3] = 5 is above x_max[3] = 4", 13},
        BrokenConstraintCase{"lower bound +inf", constrainedWith("u_min: [-1.0, -2.0]", "u_min: [.inf, -2.0]"), "agents[0].u_min[0]",
                   "admits no value", 11},
        BrokenConstraintCase{"nan bound", constrainedWith("u_min: [-1.0, -2.0]", "u_min: [.nan, -2.0]"), "agents[0].u_min[0]",
                   "must be a finite number", 11},
        BrokenConstraintCase{"inf outside bounds", constrainedWith("x0: [0.0, 0.0, 0.0, 1.0]", "x0: [0.0, .inf, 0.0, 1.0]"),
                   "agents[0].x0[1]", "allowed in u_min, u_max, x_min and x_max only", 7},
        BrokenConstraintCase{"inf radius", constrainedWith("radius: 1.0", "radius: .inf"), "constraints[1].radius",
                   "must be a finite number", 34},
        BrokenConstraintCase{"bound not a list", constrainedWith("u_max: [1.0, .inf]", "u_max: 1.0"), "agents[1].u_max",
                   "expected a list", 21},
        BrokenConstraintCase{"unknown type", constrainedWith("type: obstacle\n    center: [2.5, 2.5]", "type: obstacel\n    center: [2.5, 2.5]"),
                   "constraints[1].type", "unknown constraint type 'obstacel' (did you mean 'obstacle'?)", 32},
        BrokenConstraintCase{"unknown key", constrainedWith("distance: 2.0", "distance: 2.0\n    weight: 1.0"),
                   "constraints[0].weight", "unknown field 'weight'", 32},
        BrokenConstraintCase{"missing distance", constrainedWith("    distance: 2.0\n", ""), "constraints[0]",
                   "missing required field 'distance'", 29},
        BrokenConstraintCase{"zero distance", constrainedWith("distance: 2.0", "distance: 0.0"), "constraints[0].distance",
                   "must be positive", 31},
        BrokenConstraintCase{"negative radius", constrainedWith("radius: 1.0", "radius: -1.0"), "constraints[1].radius",
                   "must be positive", 34},
        BrokenConstraintCase{"center of 4", constrainedWith("center: [2.5, 2.5]", "center: [2.5, 2.5, 0.0, 1.0]"),
                   "constraints[1].center", "has 4 entries, expected 2 (xy) or 3 (xyz)", 33},
        BrokenConstraintCase{"normal of 1", constrainedWith("normal: [0.0, 3.0]", "normal: [1.0]"), "constraints[2].normal",
                   "has 1 entries", 37},
        BrokenConstraintCase{"zero normal", constrainedWith("normal: [0.0, 3.0]", "normal: [0.0, 0.0]"), "constraints[2].normal",
                   "must not be the zero vector", 37},
        BrokenConstraintCase{"missing offset", constrainedWith("    offset: -8.0\n", ""), "constraints[2]",
                   "missing required field 'offset'", 36},
        BrokenConstraintCase{"unknown agent", constrainedWith("agents: [b, a]", "agents: [b, aa]"), "constraints[1].agents[1]",
                   "unknown agent 'aa' (did you mean 'a'?)", 35},
        BrokenConstraintCase{"agent twice", constrainedWith("agents: [b, a]", "agents: [b, b]"), "constraints[1].agents[1]",
                   "agent 'b' is listed twice", 35},
        BrokenConstraintCase{"agents not all", constrainedWith("agents: [q]", "agents: every"), "constraints[2].agents",
                   "expected 'all' or a list of agent names", 39},
        BrokenConstraintCase{"min_distance of one", constrainedWith("    agents: all\n    distance: 2.0", "    agents: [a]\n    distance: 2.0"),
                   "constraints[0].agents", "needs at least two agents", 30},
        BrokenConstraintCase{"obstacle of none", constrainedWith("agents: [b, a]", "agents: []"), "constraints[1].agents",
                   "needs at least one agent", 35},
        BrokenConstraintCase{"constraints not a list", withConstraints(" {type: min_distance}\n"), "constraints",
                   "expected a list", 28},
        BrokenConstraintCase{"entry not a map", constrainedWith("  - type: min_distance\n    agents: all\n    distance: 2.0\n", "  - min_distance\n"),
                   "constraints[0]", "expected a mapping", 29}));

bool mentions(const std::vector<std::string>& lines, const std::vector<std::string>& words) {
  for (const auto& line : lines) {
    bool all = true;
    for (const auto& w : words) all = all && line.find(w) != std::string::npos;
    if (all) return true;
  }
  return false;
}

TEST(ConstraintWarnings, StartOutsideItsBounds) {
  std::vector<std::string> warnings;
  loadScenarioString(constrainedWith("x0: [0.0, 0.0, 0.0, 1.0]", "x0: [0.0, 0.0, 0.0, 4.5]"), "w.yaml", &warnings);
  // The start's 4.5 m/s also takes 2.25 s to brake from at 2 m/s^2, longer than the 1 s plan: a second warning.
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_TRUE(mentions(warnings, {"agent 'a'", "x0[3] = 4.5", "above x_max[3] = 4"})) << warnings[0];
  EXPECT_TRUE(mentions(warnings, {"agent 'a' needs 2.3 s", "to brake to rest", "10-step plans"})) << warnings[1];
}

TEST(ConstraintWarnings, StartsCloserThanAMinDistance) {
  std::vector<std::string> warnings;
  // b starts 1.5 m from a, q far away.
  loadScenarioString(constrainedWith("x0: [0.0, 5.0, 0.0, 1.0]", "x0: [0.0, 1.5, 0.0, 1.0]"), "w.yaml", &warnings);
  ASSERT_EQ(warnings.size(), 1u) << warnings.front();
  EXPECT_TRUE(mentions(warnings, {"constraints[0] (min_distance)", "'a' and 'b'", "1.5 m apart", "2 m"})) << warnings[0];
}

TEST(ConstraintWarnings, StartInsideAnObstacle) {
  std::vector<std::string> warnings;
  loadScenarioString(constrainedWith("x0: [0.0, 5.0, 0.0, 1.0]", "x0: [2.0, 2.5, 0.0, 1.0]"), "w.yaml", &warnings);
  ASSERT_EQ(warnings.size(), 1u) << warnings.front();
  EXPECT_TRUE(mentions(warnings, {"constraints[1] (obstacle)", "agent 'b'", "inside", "0.5 m from its center"}))
      << warnings[0];
}

TEST(ConstraintWarnings, SphereUsesXyzForAQuadrotorAndXyForACar) {
  std::vector<std::string> warnings;
  // The sphere at (2.5, -5, 4), r 0.5: q at z = 1 is outside (3 m above its
  // center is not inside); a car at its xy is inside (planar agents use xy).
  loadScenarioString(constrainedWith("x0: [0.0, -5.0, 1.0, 0.0, 0.0, 0.0]", "x0: [2.5, -5.0, 1.0, 0.0, 0.0, 0.0]"),
                     "w.yaml", &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  loadScenarioString(constrainedWith("x0: [0.0, 0.0, 0.0, 1.0]", "x0: [2.5, -5.2, 0.0, 1.0]"), "w.yaml", &warnings);
  EXPECT_TRUE(mentions(warnings, {"constraints[3] (obstacle)", "agent 'a'", "inside"}));
}

TEST(ConstraintWarnings, StartBehindAWall) {
  std::vector<std::string> warnings;
  // The wall: y >= -8 for q (normal [0, 3] normalized, offset -8 m).
  loadScenarioString(constrainedWith("x0: [0.0, -5.0, 1.0, 0.0, 0.0, 0.0]", "x0: [0.0, -9.0, 1.0, 0.0, 0.0, 0.0]"),
                     "w.yaml", &warnings);
  ASSERT_EQ(warnings.size(), 1u) << warnings.front();
  EXPECT_TRUE(mentions(warnings, {"constraints[2] (halfplane)", "agent 'q'", "behind the wall", "-9", "-8"}))
      << warnings[0];
}

TEST(ConstraintWarnings, ShippedConstrainedScenariosLoadWithoutWarnings) {
  for (const char* name : {"intersection3_limits.yaml", "quad_swap_obstacle.yaml", "bottleneck4.yaml"}) {
    std::vector<std::string> warnings;
    const Game game = loadScenarioFile(test::scenarioPath(name), &warnings);
    EXPECT_TRUE(game.constrained()) << name;
    EXPECT_FALSE(game.constraints.empty()) << name;
    EXPECT_TRUE(warnings.empty()) << name << ": " << warnings.front();
  }
}

// A report as the solver fills it; the block must carry it exactly.
ConstraintReport sampleReport() {
  ConstraintReport r;
  r.present = true;
  r.max_violation = 3.2e-7;
  r.tolerance = 1e-4;
  r.by_type = {{"min_distance", 3.2e-7}, {"x_bounds", 1e-9}};  // the other three keys missing: written as 0
  r.worst = {0, "min_distance", {0, 2}, 7, -1, 3.2e-7};
  r.multipliers.assign(4, std::vector<std::vector<double>>(10, std::vector<double>{0.0}));
  r.multipliers[0][6] = {0.0, 1.5, 0.25};
  r.outer_iterations = 6;
  return r;
}

TEST(ConstraintResultJson, WritesThePinnedBlock) {
  const Game game = loadScenarioString(kConstrained, "fenced.yaml");
  SolveResult result;
  result.status = SolverStatus::kConstraintViolation;
  result.trajectory.u.assign(game.horizon, Vector::Zero(game.controlDim()));
  result.trajectory.x = rollout(game, result.trajectory.u);
  result.constraints = sampleReport();
  NashCertificate nash;
  nash.agents.resize(3);
  ResultJsonOptions options;
  options.nash = &nash;
  const nlohmann::json doc = nlohmann::json::parse(resultToJson(game, result, options));
  EXPECT_EQ(doc["status"], "constraint_violation");
  const auto& block = doc.at("constraints");
  EXPECT_EQ(block["max_violation"], 3.2e-7);
  EXPECT_EQ(block["tolerance"], 1e-4);
  EXPECT_EQ(block["outer_iterations"], 6);
  // u_bounds, x_bounds and every registered type.
  ASSERT_EQ(block["by_type"].size(), 2 + constraintTypes().size());
  for (const char* key : {"u_bounds", "x_bounds"}) EXPECT_TRUE(block["by_type"].contains(key)) << key;
  for (const auto& t : constraintTypes()) EXPECT_TRUE(block["by_type"].contains(std::string(t.name))) << t.name;
  EXPECT_EQ(block["by_type"]["x_bounds"], 1e-9);
  EXPECT_EQ(block["by_type"]["obstacle"], 0.0);
  EXPECT_EQ(block["worst"]["index"], 0);
  EXPECT_EQ(block["worst"]["type"], "min_distance");
  EXPECT_EQ(block["worst"]["agents"], (nlohmann::json{"a", "q"}));
  EXPECT_EQ(block["worst"]["step"], 7);
  EXPECT_EQ(block["worst"]["violation"], 3.2e-7);
  EXPECT_FALSE(block["worst"].contains("entry"));  // only for a bound
  ASSERT_EQ(block["multipliers"].size(), 4u);
  EXPECT_EQ(block["multipliers"][0][6][1], 1.5);
  EXPECT_EQ(doc["nash"]["generalized"], true);
  // The top-level min_distance stays as it is.
  EXPECT_TRUE(doc.contains("min_distance"));

  // A bound as the worst names its entry.
  result.constraints.worst = {-1, "u_bounds", {1}, 3, 0, 0.5};
  const nlohmann::json bound = nlohmann::json::parse(resultToJson(game, result));
  EXPECT_EQ(bound["constraints"]["worst"]["entry"], 0);
  EXPECT_EQ(bound["constraints"]["worst"]["agents"], (nlohmann::json{"b"}));
  EXPECT_FALSE(bound.contains("nash"));

  // The reader accepts a result that carries the block, and reads its controls.
  const Trajectory back = readResultString(resultToJson(game, result, options), game, "r.json");
  EXPECT_EQ(back.u.size(), result.trajectory.u.size());
  EXPECT_EQ(back.x.back(), result.trajectory.x.back());
}

TEST(ConstraintResultJson, AReportNotFilledIsUnknownNotZero) {
  const Game game = loadScenarioString(kConstrained, "fenced.yaml");
  SolveResult result;
  result.trajectory.u.assign(game.horizon, Vector::Zero(game.controlDim()));
  result.trajectory.x = rollout(game, result.trajectory.u);
  const nlohmann::json block = nlohmann::json::parse(resultToJson(game, result))["constraints"];
  EXPECT_TRUE(block["max_violation"].is_null());
  EXPECT_TRUE(block["by_type"]["min_distance"].is_null());
  EXPECT_EQ(block["by_type"].size(), 2 + constraintTypes().size());
  EXPECT_TRUE(block["worst"].is_null());
}

TEST(ConstraintResultJson, UnconstrainedResultsHaveNoBlock) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  SolveResult result;
  result.trajectory.u.assign(game.horizon, Vector::Zero(game.controlDim()));
  result.trajectory.x = rollout(game, result.trajectory.u);
  NashCertificate nash;
  nash.agents.resize(3);
  ResultJsonOptions options;
  options.nash = &nash;
  const nlohmann::json doc = nlohmann::json::parse(resultToJson(game, result, options));
  EXPECT_FALSE(doc.contains("constraints"));
  EXPECT_FALSE(doc["nash"].contains("generalized"));
  MpcRun run;
  run.reached_goal.assign(3, false);
  EXPECT_FALSE(nlohmann::json::parse(runToJson(game, run)).contains("infeasible_steps"));
}

TEST(ConstraintRunJson, CountsInfeasibleReplans) {
  const Game game = loadScenarioString(kConstrained, "fenced.yaml");
  MpcRun run;
  run.reached_goal.assign(3, false);
  run.infeasible_steps = 4;
  EXPECT_EQ(nlohmann::json::parse(runToJson(game, run))["infeasible_steps"], 4);
}

}  // namespace
}  // namespace pilqr
