// SPDX-License-Identifier: BSD-3-Clause
// Observations for `pilqr fit` (pilqr/io/observations_reader.hpp): a result
// JSON (a subset of agents, positions only) and the CSV agent,step,x,y, and
// every error naming its line and field.
#include <gtest/gtest.h>

#include "pilqr/io/observations_reader.hpp"
#include "pilqr/io/result_json.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/sensitivity/equilibrium_solve.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

using test::intersection;

std::string errorOf(const std::string& text, const Game& game) {
  try {
    readObservationsString(text, "obs", game);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ObservationsReader, CsvByNameOrIndexAnySubset) {
  const Game game = intersection();
  const ObservationSet obs = readObservationsString(
      "# a comment\nagent,step,x,y\ncar2,0,8.0,0.0\n\n1,4,7.2,0.1\ncar1, 50, 0.5 ,7.9\n", "obs.csv", game);
  ASSERT_EQ(obs.items.size(), 3u);
  EXPECT_EQ(obs.items[0].agent, 1);
  EXPECT_EQ(obs.items[1].agent, 1);
  EXPECT_EQ(obs.items[1].knot, 4.0);
  EXPECT_EQ(obs.items[2].agent, 0);
  EXPECT_EQ(obs.items[2].knot, 50.0);
  EXPECT_EQ(obs.items[2].entries, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(obs.items[2].value(1), 7.9);
  EXPECT_EQ(obs.rows(), 6);
  EXPECT_FALSE(obs.complete(game));
}

TEST(ObservationsReader, CsvErrorsNameLineAndField) {
  const Game game = intersection();
  EXPECT_NE(errorOf("agent,time,x,y\n", game).find("obs:1: the header must be agent,step,x,y"), std::string::npos);
  EXPECT_NE(errorOf("agent,step,x,y\ncar9,0,1,2\n", game).find("obs:2: agent: no agent 'car9' in the scenario"),
            std::string::npos);
  EXPECT_NE(errorOf("agent,step,x,y\ncar1,0.5,1,2\n", game).find("obs:2: step: must be an integer knot"),
            std::string::npos);
  EXPECT_NE(errorOf("agent,step,x,y\ncar1,51,1,2\n", game).find("knot 51 is outside 0..50"), std::string::npos);
  EXPECT_NE(errorOf("agent,step,x,y\ncar1,3,1,nan\n", game).find("obs:2: y: must be a finite number"),
            std::string::npos);
  EXPECT_NE(errorOf("agent,step,x,y\ncar1,3,1\n", game).find("obs:2: a row has 3 fields"), std::string::npos);
  EXPECT_NE(errorOf("agent,step,x,y\ncar1,3,1,2\ncar1,3,1,2\n", game).find("obs:3: agent 'car1' at step 3 is given twice"),
            std::string::npos);
  EXPECT_NE(errorOf("agent,step,x,y\n", game).find("no observations"), std::string::npos);
  EXPECT_NE(errorOf("", game).find("empty"), std::string::npos);
  EXPECT_NE(errorOf("agent,step,x,y,z\ncar1,3,1,2,3\n", game).find("has a 2-D position"), std::string::npos);
}

TEST(ObservationsReader, ResultJsonWholeStatesOrPositions) {
  const Game game = intersection();
  const EquilibriumSolution s = solveEquilibrium(game, EquilibriumKind::kPotential, SolverOptions{});
  const std::string json = resultToJson(game, s.result);
  const ObservationSet all = readObservationsString(json, "r.json", game);
  EXPECT_TRUE(all.complete(game));
  EXPECT_EQ(all.rows(), 3 * 51 * 4);
  EXPECT_EQ(all.items[0].value, s.result.trajectory.x[0].segment(0, 4));
  ObservationReadOptions positions;
  positions.positions_only = true;
  EXPECT_EQ(readObservationsString(json, "r.json", game, positions).rows(), 3 * 51 * 2);
  // A subset of the agents, and fewer rows than knots.
  nlohmann::json doc = nlohmann::json::parse(json);
  doc["agents"].erase(doc["agents"].begin());
  doc["agents"][0]["states"].erase(doc["agents"][0]["states"].begin() + 10, doc["agents"][0]["states"].end());
  const ObservationSet some = readObservationsString(doc.dump(), "r.json", game);
  EXPECT_EQ(some.rows(), 10 * 4 + 51 * 4);
  EXPECT_EQ(some.items.front().agent, 1);
}

TEST(ObservationsReader, ResultJsonErrors) {
  const Game game = intersection();
  const EquilibriumSolution s = solveEquilibrium(game, EquilibriumKind::kPotential, SolverOptions{});
  nlohmann::json doc = nlohmann::json::parse(resultToJson(game, s.result));
  nlohmann::json other = doc;
  other["horizon"] = 40;
  EXPECT_NE(errorOf(other.dump(), game).find("horizon: the observations' horizon 40 is not the scenario's 50"),
            std::string::npos);
  other = doc;
  other["agents"][1]["name"] = "bus";
  EXPECT_NE(errorOf(other.dump(), game).find("agents[1].name: no agent 'bus'"), std::string::npos);
  other = doc;
  other["agents"][0]["states"][3] = {1.0, 2.0};
  EXPECT_NE(errorOf(other.dump(), game).find("agents[0].states[3]: must be a row of 4 numbers"), std::string::npos);
  EXPECT_NE(errorOf("{\"agents\": [}", game).find("JSON syntax error"), std::string::npos);
  EXPECT_NE(errorOf("{\"scenario\": \"x\"}", game).find("needs an 'agents' array"), std::string::npos);
}

}  // namespace
}  // namespace pilqr
