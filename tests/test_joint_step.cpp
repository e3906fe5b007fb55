// SPDX-License-Identifier: BSD-3-Clause
// The joint step (docs/scaling.md): the whole game's iLQR with its backward
// pass block by block over the interaction graph's components must give the
// dense joint solve's iterates, iteration by iteration, including when the
// partition changes during the solve.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "pilqr/bench/scaling.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/geometry/agent_partitioner.hpp"
#include "pilqr/decomposition/decomposed_solve.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "field_fixture.hpp"

namespace pilqr {
namespace {

// InteractionBlocks, recording how many blocks each nominal had.
class RecordingBlocks final : public AgentPartitioner {
 public:
  explicit RecordingBlocks(const Game& game) : index_(game), blocks_(index_, 0.1) {}
  void partition(const std::vector<Vector>& x, std::vector<int>& block_of_agent) override {
    blocks_.partition(x, block_of_agent);
    const int count = *std::max_element(block_of_agent.begin(), block_of_agent.end()) + 1;
    counts.push_back(count);
    for (int b = 0; b < count; ++b)
      largest = std::max<int>(largest, std::count(block_of_agent.begin(), block_of_agent.end(), b));
  }
  std::vector<int> counts;
  int largest = 0;  // agents in the largest block of any nominal

 private:
  InteractionIndex index_;
  InteractionBlocks blocks_;
};

SolverOptions jointStepTolerances() {
  SolverOptions o;
  o.tolerance = 1e-10;
  o.stationarity_tolerance = 1e-6;
  return o;
}

// Same iterations, the same cost after every one (to rounding), the same answer.
void expectSameIterates(const SolveResult& dense, const SolveResult& blocks) {
  ASSERT_EQ(blocks.iterations, dense.iterations);
  EXPECT_EQ(blocks.status, dense.status);
  ASSERT_EQ(blocks.log.size(), dense.log.size());
  for (std::size_t i = 0; i < dense.log.size(); ++i) {
    EXPECT_NEAR(blocks.log[i].cost, dense.log[i].cost, 1e-9 * std::abs(dense.log[i].cost)) << "iteration " << i;
    EXPECT_EQ(blocks.log[i].step_size, dense.log[i].step_size) << "iteration " << i;
  }
  for (std::size_t k = 0; k < dense.trajectory.x.size(); ++k)
    EXPECT_LT((blocks.trajectory.x[k] - dense.trajectory.x[k]).cwiseAbs().maxCoeff(), 1e-7) << "knot " << k;
  ASSERT_EQ(blocks.gains.size(), dense.gains.size());
  for (std::size_t k = 0; k < dense.gains.size(); ++k)
    EXPECT_LT((blocks.gains[k] - dense.gains[k]).cwiseAbs().maxCoeff(), 1e-6) << "step " << k;
}

TEST(JointStep, ReproducesTheDenseSolveOnAField) {
  const Game g = scalingGame(12, 40, ScalingVariant::kField, 3);
  const SolverOptions options = jointStepTolerances();
  PotentialIlqr dense(g, options);
  const SolveResult reference = dense.solve();
  ASSERT_TRUE(reference.converged());
  RecordingBlocks blocks(g);
  PotentialIlqr blocked(g, options);
  blocked.setAgentPartitioner(&blocks);
  const SolveResult& result = blocked.solve();
  expectSameIterates(reference, result);
  // The premise: the backward passes did run block by block, with blocks of
  // interacting agents (pairs inside a block matter).
  EXPECT_GT(*std::max_element(blocks.counts.begin(), blocks.counts.end()), 1);
  EXPECT_GE(blocks.largest, 2);
}

TEST(JointStep, ReproducesTheDenseSolveWhenComponentsMerge) {
  // Apart under zero controls, the third agent's path runs into the crossing
  // pair's: the partition changes during the solve.
  const Game g = test::mergingCrossing();
  const SolverOptions options = jointStepTolerances();
  PotentialIlqr dense(g, options);
  const SolveResult reference = dense.solve();
  RecordingBlocks blocks(g);
  PotentialIlqr blocked(g, options);
  blocked.setAgentPartitioner(&blocks);
  expectSameIterates(reference, blocked.solve());
  ASSERT_GE(blocks.counts.size(), 2u);
  EXPECT_EQ(blocks.counts.front(), 2);
  EXPECT_EQ(blocks.counts.back(), 1);
  // And back: a second solve on the same solver starts from two blocks again.
  expectSameIterates(reference, blocked.solve());
}

TEST(JointStep, IsTheDecomposedSolvesJointStepOption) {
  const Game g = scalingGame(12, 40, ScalingVariant::kField, 2);
  const SolverOptions options = jointStepTolerances();
  DecompositionOptions joint_step;
  joint_step.joint_step = true;
  const DecomposedSolution decomposed = solveDecomposed(g, options, joint_step);
  PotentialIlqr dense(g, options);
  const SolveResult& reference = dense.solve();
  expectSameIterates(reference, decomposed.result);
  EXPECT_GT(decomposed.stats.components, 1);
  EXPECT_EQ(decomposed.stats.components, static_cast<int>(interactionComponents(g, reference.trajectory.x).size()));
}

TEST(JointStep, RefusesControlBounds) {
  Game g = test::smallCrossingField(1, 2);
  g.agents[0].u_min = Vector::Constant(2, -1.0);
  g.agents[0].u_max = Vector::Constant(2, 1.0);
  RecordingBlocks blocks(g);
  PotentialIlqr solver(g);
  EXPECT_THROW(solver.setAgentPartitioner(&blocks), std::invalid_argument);
}

}  // namespace
}  // namespace pilqr
