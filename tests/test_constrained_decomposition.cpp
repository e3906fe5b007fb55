// SPDX-License-Identifier: BSD-3-Clause
// solveGame on a constrained potential game whose rows each bind one agent
// and whose agents form groups apart (src/solve/solve_game.cpp): the groups
// are solved apart without the rows, and that answer is kept only where
// every row holds there; otherwise the joint constrained solve runs.
#include <gtest/gtest.h>

#include <string>

#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/solve/solve_game.hpp"

namespace pilqr {
namespace {

// Four crossings 100 m apart along x (two cars each, a northbound "n<i>" and a
// westbound "w<i>"): eight agents, as many as the decomposition asks for
// before it splits a game (DecompositionOptions::min_agents); every pair
// coupled by proximity, and `constraints` appended.
Game fourCrossings(const std::string& constraints) {
  std::string agents;
  for (int i = 0; i < 4; ++i) {
    const std::string x = std::to_string(100 * i), east = std::to_string(100 * i + 6),
                      west = std::to_string(100 * i - 6), c = std::to_string(i);
    agents += "  - {name: n" + c + ", dynamics: unicycle, x0: [" + x + ", -6, 1.5708, 2], goal: [" + x +
              ", 6, 1.5708, 0], Q: [1, 1, 0, 1], R: [1, 1], Qf: [10, 10, 0, 10]}\n";
    agents += "  - {name: w" + c + ", dynamics: unicycle, x0: [" + east + ", 0, 3.1416, 2], goal: [" + west +
              ", 0, 3.1416, 0], Q: [1, 1, 0, 1], R: [1, 1], Qf: [10, 10, 0, 10]}\n";
  }
  return loadScenarioString("dt: 0.1\nhorizon: 30\nagents:\n" + agents + R"(couplings:
  - {type: proximity, agents: all, d_prox: 2.4, weight: 100}
solver: {max_iterations: 200, tolerance: 1.0e-8}
)" + constraints,
                            "four_crossings.yaml");
}

double largestStateDifference(const Trajectory& a, const Trajectory& b) {
  double out = 0.0;
  for (std::size_t k = 0; k < a.x.size(); ++k) out = std::max(out, (a.x[k] - b.x[k]).cwiseAbs().maxCoeff());
  return out;
}

GameSolution jointly(const Game& game) {
  SolveRequest request;
  request.decompose = false;
  return solveGame(game, request);
}

TEST(ConstrainedDecomposition, RowsThatHoldApartKeepTheGroupsApartAndTheJointAnswer) {
  // Obstacles well off every path, and speed bounds the plans stay inside.
  const Game game = fourCrossings(R"(
constraints:
  - {type: obstacle, center: [20, 20], radius: 1.0, agents: all}
  - {type: halfplane, normal: [0, 1], offset: -30, agents: [n0, n2]}
)");
  ASSERT_TRUE(game.constrained());
  const GameSolution split = solveGame(game, SolveRequest{});
  ASSERT_TRUE(split.decomposition.has_value());
  EXPECT_EQ(split.decomposition->components, 4);
  EXPECT_EQ(split.result.status, SolverStatus::kConverged);
  ASSERT_TRUE(split.result.constraints.present);
  EXPECT_LE(split.result.constraints.max_violation, split.result.constraints.tolerance);
  // Every multiplier is zero: the rows are inactive at this point.
  for (const auto& constraint : split.result.constraints.multipliers)
    for (const auto& knot : constraint)
      for (double m : knot) EXPECT_EQ(m, 0.0);

  const GameSolution joint = jointly(game);
  ASSERT_FALSE(joint.decomposition.has_value());
  EXPECT_EQ(joint.result.status, SolverStatus::kConverged);
  EXPECT_LT(largestStateDifference(split.result.trajectory, joint.result.trajectory), 1e-4);
  // And it is a generalized Nash equilibrium of the constrained game by the outside certificate.
  const NashCertificate certificate = certifyNash(game, split.result.trajectory);
  EXPECT_TRUE(certificate.holds(1e-6)) << certificate.max_gap;
}

TEST(ConstrainedDecomposition, ARowThatBindsSendsTheGameToTheJointConstrainedSolve) {
  // A wall across n1's way to its goal (y <= 3): the unconstrained plan crosses it.
  const Game game = fourCrossings(R"(
constraints:
  - {type: halfplane, normal: [0, -1], offset: -3, agents: [n1]}
)");
  const GameSolution solution = solveGame(game, SolveRequest{});
  EXPECT_FALSE(solution.decomposition.has_value());
  EXPECT_LE(solution.result.constraints.max_violation, solution.result.constraints.tolerance);
  EXPECT_GT(solution.result.constraints.outer_iterations, 0);
  EXPECT_LE(largestStateDifference(solution.result.trajectory, jointly(game).result.trajectory), 0.0);
}

TEST(ConstrainedDecomposition, PairRowsKeepTheJointSolve) {
  // A min_distance couples agents through a hard row: the groups are not
  // independent of the rows, so the game is not split, however far apart.
  const Game game = fourCrossings(R"(
constraints:
  - {type: min_distance, distance: 0.5, agents: all}
)");
  const GameSolution solution = solveGame(game, SolveRequest{});
  EXPECT_FALSE(solution.decomposition.has_value());
  EXPECT_EQ(solution.result.status, SolverStatus::kConverged);
}

}  // namespace
}  // namespace pilqr
