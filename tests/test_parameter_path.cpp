// SPDX-License-Identifier: BSD-3-Clause
// Parameter paths (pilqr/sensitivity/parameter_path.hpp): parsing, resolving
// against games, reading and replacing values, and the errors that name the path.
#include <gtest/gtest.h>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/sensitivity/parameter_set.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

using test::intersection;

std::string errorOf(const Game& game, const std::string& path) {
  try {
    resolveParameter(game, path);
  } catch (const ParameterPathError& e) {
    EXPECT_EQ(e.path(), path);
    return e.what();
  }
  return "";
}

TEST(ParameterPath, ParsesEveryForm) {
  ParameterPath p = parseParameterPath("agents[car2].goal[0,3]");
  EXPECT_EQ(p.root, ParameterPath::Root::kAgent);
  EXPECT_EQ(p.selector, "car2");
  EXPECT_EQ(p.field, "goal");
  EXPECT_EQ(p.entries, (std::vector<int>{0, 3}));
  p = parseParameterPath("agents[1].costs[2].speed");
  EXPECT_EQ(p.term, 2);
  EXPECT_EQ(p.field, "speed");
  p = parseParameterPath("couplings[0].weight.car1");
  EXPECT_EQ(p.root, ParameterPath::Root::kCoupling);
  EXPECT_EQ(p.field, "weight");
  EXPECT_EQ(p.weight_agent, "car1");
  p = parseParameterPath("couplings[3].d_prox");
  EXPECT_EQ(p.selector, "3");
  EXPECT_EQ(p.field, "d_prox");
}

TEST(ParameterPath, MalformedPathsNameThePathAndWhere) {
  for (const std::string bad : {"agent[car1].goal", "agents[car1]goal", "agents[car1].goal[x]", "agents[car1].goal[",
                                "couplings[a].weight", "agents[car1].speed", "agents[].goal", "agents[car1].goal extra",
                                "couplings[0].weight.", "agents[car1].costs[x].y"}) {
    try {
      parseParameterPath(bad);
      ADD_FAILURE() << bad << " parsed";
    } catch (const ParameterPathError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(bad + ": ", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find("at character"), std::string::npos) << e.what();
    }
  }
  // A misspelt field gets a suggestion.
  try {
    parseParameterPath("agents[car1].gaol");
  } catch (const ParameterPathError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean goal?"), std::string::npos) << e.what();
  }
}

TEST(ParameterPath, ResolvesAgentsByNameOrIndex) {
  const Game game = intersection();
  const ResolvedParameter by_name = resolveParameter(game, "agents[car2].goal");
  const ResolvedParameter by_index = resolveParameter(game, "agents[1].goal");
  EXPECT_EQ(by_name.agent, 1);
  EXPECT_EQ(by_index.agent, 1);
  EXPECT_EQ(by_name.entries, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(parameterValue(game, by_name), game.agents[1].tracking.goal);
  const ResolvedParameter speed = resolveParameter(game, "agents[car2].goal[3]");
  EXPECT_EQ(speed.size(), 1);
  EXPECT_EQ(speed.entryLabel(0), "agents[car2].goal[3]");
  EXPECT_EQ(by_name.entryLabel(2), "agents[car2].goal[2]");
  EXPECT_DOUBLE_EQ(parameterValue(game, resolveParameter(game, "agents[car1].Q[3]"))(0), 1.0);
}

TEST(ParameterPath, ErrorsNameWhatIsWrong) {
  const Game game = intersection();
  EXPECT_NE(errorOf(game, "agents[car9].goal").find("no agent named 'car9' (did you mean car"), std::string::npos);
  EXPECT_NE(errorOf(game, "agents[car9].goal").find("agents: car1, car2, car3"), std::string::npos);
  EXPECT_NE(errorOf(game, "agents[7].goal").find("agent index 7 is out of range (the game has 3 agents)"),
            std::string::npos);
  EXPECT_NE(errorOf(game, "agents[car1].goal[4]").find("entry 4 is out of range (goal has 4 entries)"),
            std::string::npos);
  EXPECT_NE(errorOf(game, "agents[car1].goal[1,1]").find("entry 1 is given twice"), std::string::npos);
  EXPECT_NE(errorOf(game, "couplings[1].weight").find("the game has 1 coupling entries"), std::string::npos);
  EXPECT_NE(errorOf(game, "couplings[0].radius").find("the proximity coupling has no parameter 'radius'"),
            std::string::npos);
  EXPECT_NE(errorOf(game, "couplings[0].radius").find("its parameters: d_prox"), std::string::npos);
  EXPECT_NE(errorOf(game, "agents[car1].costs[0].speed").find("agent 'car1' has 0 cost terms"), std::string::npos);
  EXPECT_NE(errorOf(game, "couplings[0].weight.nobody").find("no agent named 'nobody'"), std::string::npos);
}

TEST(ParameterPath, FullMatricesAndPerAgentWeights) {
  const Game mixed = loadScenarioFile(test::scenarioPath("mixed_crossing.yaml"));
  EXPECT_NE(errorOf(mixed, "agents[walker_south].Q").find("has a full Q matrix"), std::string::npos);
  EXPECT_NO_THROW(resolveParameter(mixed, "agents[walker_south].R"));
  // The robot is not in entry 1 (car and the walkers).
  EXPECT_NE(errorOf(mixed, "couplings[1].weight.robot").find("'robot' is not in coupling entry 1"), std::string::npos);
  const Game merge = loadScenarioFile(test::dataPath("asymmetric_merge3.yaml"));
  EXPECT_NE(errorOf(merge, "couplings[0].weight").find("couplings[0].weight.NAME"), std::string::npos);
  const ResolvedParameter car = resolveParameter(merge, "couplings[0].weight.car");
  EXPECT_DOUBLE_EQ(parameterValue(merge, car)(0), 40.0);
}

TEST(ParameterPath, CouplingEntriesAreTheScenarioEntries) {
  const Game mixed = loadScenarioFile(test::scenarioPath("mixed_crossing.yaml"));
  const auto entries = couplingEntries(mixed);
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[0].size(), 1u);  // car-robot
  EXPECT_EQ(entries[1].size(), 3u);  // car and two walkers: 3 pairs
  EXPECT_EQ(entries[2].size(), 3u);
  const ResolvedParameter w = resolveParameter(mixed, "couplings[1].weight");
  EXPECT_DOUBLE_EQ(parameterValue(mixed, w)(0), 150.0);
  Game changed = mixed;
  setParameterValue(changed, w, Vector::Constant(1, 120.0));
  for (int c : entries[1]) {
    EXPECT_EQ(changed.couplings[c].weight_first, 120.0);
    EXPECT_EQ(changed.couplings[c].weight_second, 120.0);
  }
  for (int c : entries[2]) EXPECT_EQ(changed.couplings[c].weight_first, 100.0);
  // A new d_prox is one term shared by the entry's pairs: still three entries.
  setParameterValue(changed, resolveParameter(changed, "couplings[2].d_prox"), Vector::Constant(1, 1.8));
  EXPECT_EQ(couplingEntries(changed).size(), 3u);
  EXPECT_DOUBLE_EQ(changed.couplings[entries[2][0]].reach(), 1.8);
  EXPECT_DOUBLE_EQ(mixed.couplings[entries[2][0]].reach(), 1.5);
}

TEST(ParameterPath, OneSidedWeightMakesTheGameAsymmetric) {
  Game game = intersection();
  setParameterValue(game, resolveParameter(game, "couplings[0].weight.car2"), Vector::Constant(1, 60.0));
  EXPECT_FALSE(checkPotential(game).is_potential);
  for (const auto& c : game.couplings) {
    if (c.first == 1) EXPECT_EQ(c.weight_first, 60.0);
    if (c.second == 1) EXPECT_EQ(c.weight_second, 60.0);
    if (c.first != 1) EXPECT_EQ(c.weight_first, 100.0);
    if (c.second != 1) EXPECT_EQ(c.weight_second, 100.0);
  }
}

TEST(ParameterPath, SetValueChecksRangeAndLeavesTheGameOnFailure) {
  Game game = intersection();
  const ResolvedParameter q = resolveParameter(game, "agents[car1].Q[0]");
  EXPECT_THROW(setParameterValue(game, q, Vector::Constant(1, -1.0)), std::invalid_argument);
  EXPECT_EQ(game.agents[0].tracking.Q(0, 0), 1.0);
  EXPECT_THROW(setParameterValue(game, resolveParameter(game, "agents[car1].R[1]"), Vector::Zero(1)),
               std::invalid_argument);
  EXPECT_THROW(setParameterValue(game, resolveParameter(game, "couplings[0].d_prox"), Vector::Zero(1)),
               std::invalid_argument);
  EXPECT_THROW(setParameterValue(game, q, Vector::Zero(2)), std::invalid_argument);
  setParameterValue(game, q, Vector::Constant(1, 2.5));
  EXPECT_EQ(game.agents[0].tracking.Q(0, 0), 2.5);
  EXPECT_EQ(game.agents[0].tracking.Q(1, 1), 1.0);  // the other entries stay
  EXPECT_EQ(game.agents[0].tracking.Qf(0, 0), 10.0);
}

TEST(ParameterSet, StacksParametersAndAppliesAllOrNothing) {
  const Game game = intersection();
  const ParameterSet set(game, {"agents[car2].goal[0,1]", "couplings[0].weight", "agents[car3].Q"});
  ASSERT_EQ(set.size(), 2 + 1 + 4);
  EXPECT_EQ(set.label(0), "agents[car2].goal[0]");
  EXPECT_EQ(set.label(2), "couplings[0].weight");
  EXPECT_EQ(set.label(6), "agents[car3].Q[3]");
  EXPECT_EQ(set.parameterOf(2), 1);
  Vector theta = set.values(game);
  EXPECT_DOUBLE_EQ(theta(0), -8.0);
  EXPECT_DOUBLE_EQ(theta(2), 100.0);
  theta(2) = 80.0;
  const Game changed = set.applied(game, theta);
  EXPECT_EQ(changed.couplings[0].weight_first, 80.0);
  EXPECT_EQ(set.values(changed), theta);
  Game target = game;
  Vector bad = theta;
  bad(6) = -2.0;  // the last parameter fails: nothing changes
  EXPECT_THROW(set.apply(target, bad), std::invalid_argument);
  EXPECT_EQ(target.couplings[0].weight_first, 100.0);
  EXPECT_EQ(set.lowerBounds()(0), -kInf);
  EXPECT_EQ(set.lowerBounds()(2), 0.0);
}

TEST(ParameterSet, RefusesTheSameValueTwice) {
  const Game game = intersection();
  EXPECT_THROW(ParameterSet(game, {"agents[car2].goal", "agents[1].goal[3]"}), ParameterPathError);
  EXPECT_NO_THROW(ParameterSet(game, {"agents[car2].goal[0]", "agents[1].goal[3]"}));
  EXPECT_THROW(ParameterSet(game, {"couplings[0].weight", "couplings[0].weight.car1"}), ParameterPathError);
}

}  // namespace
}  // namespace pilqr
