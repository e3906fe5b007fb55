// SPDX-License-Identifier: BSD-3-Clause
// The Planner's decomposed replan: equal to the dense joint planner while the
// groups stay apart, merging when they meet (and still an equilibrium of the
// replan's game), component solvers reused between replans, setGoal and
// setActive reaching the components.
#include <gtest/gtest.h>

#include <cmath>

#include "pilqr/bench/scaling.hpp"
#include "pilqr/geometry/broad_phase.hpp"
#include "pilqr/decomposition/decomposed_solve.hpp"
#include "pilqr/geometry/interaction_partition.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/mpc/planner.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/game/trajectory.hpp"
#include "field_fixture.hpp"

namespace pilqr {
namespace {

// Three crossings of three agents each, 60 m apart: three groups that never meet.
Game threeCrossings() {
  Game g;
  g.name = "three_crossings";
  g.dt = 0.1;
  g.horizon = 20;
  for (int p = 0; p < 3; ++p) {
    const double ox = 60.0 * p, s = std::sqrt(0.5);
    const std::string tag = std::to_string(p);
    g.agents.push_back(test::fieldUnicycle("a" + tag, ox - 4, 0, 0.0, 2.0, ox + 4, 0.3, 0.0));
    g.agents.push_back(test::fieldUnicycle("b" + tag, ox, -4, M_PI / 2, 2.0, ox - 0.3, 4, 0.0));
    g.agents.push_back(test::fieldUnicycle("c" + tag, ox - 3, -3, M_PI / 4, 2.0, ox + 3 * s, 3 * s, 0.0));
  }
  test::coupleAllPairs(g);
  return g;
}

SolverOptions decomposedPlannerTolerances() {
  SolverOptions o;
  o.tolerance = 1e-10;
  o.stationarity_tolerance = 1e-7;
  return o;
}

// The replan's own game: the plan horizon, from the state it planned from.
Game replanGame(const Planner& planner, const Plan& plan) {
  Game g = planner.game();
  for (int i = 0; i < g.agentCount(); ++i) g.agents[i].x0 = plan.state(g, i, 0);
  return g;
}

TEST(DecomposedPlanner, EqualsTheJointPlannerWhileGroupsStayApart) {
  const Game g = threeCrossings();
  PlannerOptions options;
  options.plan_horizon = 20;
  options.solver = decomposedPlannerTolerances();
  PlannerOptions joint_options = options;
  joint_options.decompose = false;
  PlannerOptions sparse_options = options;
  sparse_options.max_dense_gains_bytes = 0.0;  // Plan::gain() from the blocks
  sparse_options.decomposition.threads = 2;
  Planner joint(g, joint_options), decomposed(g, options), sparse(g, sparse_options);
  Vector x = g.jointInitialState();
  for (int step = 0; step < 12; ++step) {
    const double t = step * joint.period();
    const Plan& a = joint.update(t, x);
    const Plan& b = decomposed.update(t, x);
    const Plan& c = sparse.update(t, x);
    ASSERT_TRUE(a.replanned && b.replanned && c.replanned) << step;
    EXPECT_EQ(a.status, SolverStatus::kConverged);
    EXPECT_EQ(b.status, SolverStatus::kConverged) << step;
    EXPECT_EQ(b.components, 3) << step;
    EXPECT_EQ(b.largest_component, 3) << step;
    EXPECT_EQ(b.merges, 0);
    // The same partition every replan: its solvers are reused, none rebuilt.
    EXPECT_EQ(b.rebuilt_components, 0) << step;
    for (int k = 0; k < options.plan_horizon; ++k) {
      EXPECT_LT((a.controls[k] - b.controls[k]).cwiseAbs().maxCoeff(), 1e-4) << step << " " << k;
      EXPECT_LT((b.controls[k] - c.controls[k]).cwiseAbs().maxCoeff(), 1e-12) << step << " " << k;
    }
    for (int k = 0; k <= options.plan_horizon; ++k)
      EXPECT_LT((a.states[k] - b.states[k]).cwiseAbs().maxCoeff(), 1e-4) << step << " " << k;
    // Gains: dense and block-assembled rows agree with the joint planner's.
    ASSERT_EQ(b.gains.size(), a.gains.size());
    EXPECT_TRUE(c.gains.empty());
    for (int agent : {0, 4, 8}) {
      const Matrix ga = a.gain(g, agent, 0), gb = b.gain(g, agent, 0), gc = c.gain(g, agent, 0);
      EXPECT_LT((ga - gb).cwiseAbs().maxCoeff(), 1e-3) << step << " " << agent;
      EXPECT_LT((gb - gc).cwiseAbs().maxCoeff(), 1e-12) << step << " " << agent;
      // Zero on the other groups' states.
      const int group = agent / 3;
      for (int other = 0; other < g.agentCount(); ++other)
        if (other / 3 != group) EXPECT_EQ(gc.middleCols(g.stateOffset(other), 4).cwiseAbs().maxCoeff(), 0.0);
      EXPECT_GT(gc.cwiseAbs().maxCoeff(), 0.0);
    }
    EXPECT_EQ(a.command(g, 4), a.controls[0].segment(g.controlOffset(4), 2));
    joint.nextState(x);
  }
}

// Two pairs driving head-on along the x axis at a held speed of 2 m/s (the
// goals pull weakly), 24 m apart: apart in the first plans (1 s ahead), they
// meet after a few seconds.
Game twoPairsHeadOn() {
  Game g;
  g.name = "head_on";
  g.dt = 0.1;
  g.horizon = 10;
  g.agents.push_back(test::fieldUnicycle("left_a", -12, 1.5, 0.0, 2.0, 12, 1.5, 2.0));
  g.agents.push_back(test::fieldUnicycle("left_b", -12, -1.5, 0.0, 2.0, 12, -1.5, 2.0));
  g.agents.push_back(test::fieldUnicycle("right_a", 12, 1.2, M_PI, 2.0, -12, 1.2, 2.0));
  g.agents.push_back(test::fieldUnicycle("right_b", 12, -1.8, M_PI, 2.0, -12, -1.8, 2.0));
  for (auto& a : g.agents) {
    a.tracking.Q = Vector((Vector(4) << 0.01, 0.01, 0.0, 2.0).finished()).asDiagonal();
    a.tracking.Qf = Vector((Vector(4) << 0.1, 0.1, 0.0, 2.0).finished()).asDiagonal();
  }
  test::coupleAllPairs(g);
  return g;
}

TEST(DecomposedPlanner, MergesWhenGroupsMeetAndStaysAnEquilibrium) {
  const Game g = twoPairsHeadOn();
  PlannerOptions options;
  options.plan_horizon = 10;
  options.solver = decomposedPlannerTolerances();
  options.decomposition.min_agents = 2;  // decompose this small game
  options.decomposition.threads = 2;
  Planner planner(g, options);
  Vector x = g.jointInitialState();
  int before_meeting = 0, merged_step = -1;
  SolverOptions certify;
  certify.tolerance = 1e-12;
  certify.max_iterations = 500;
  for (int step = 0; step < 80 && merged_step < 0; ++step) {
    const Plan& plan = planner.update(step * planner.period(), x);
    ASSERT_TRUE(plan.replanned) << step;
    // Some component holds agents of both pairs: the groups met.
    bool mixed = false;
    for (const auto& block : plan.gain_blocks) {
      bool left = false, right = false;
      for (int a : block.agents) (a < 2 ? left : right) = true;
      mixed = mixed || (left && right);
    }
    if (!mixed) {
      before_meeting = std::max(before_meeting, plan.components);
    } else {
      merged_step = step;
      EXPECT_LT(plan.components, before_meeting);
      EXPECT_GT(plan.rebuilt_components, 0);  // the merged component's solver is new
      EXPECT_EQ(plan.status, SolverStatus::kConverged);
      // A certified equilibrium of this replan's game.
      Trajectory t;
      t.x = plan.states;
      t.u = plan.controls;
      const NashCertificate nash = certifyNash(replanGame(planner, plan), t, certify);
      EXPECT_LE(nash.max_gap, 1e-4);
    }
    planner.nextState(x);
  }
  EXPECT_GE(before_meeting, 2);  // the premise: apart at first
  ASSERT_GE(merged_step, 1) << "the pairs never met";
}

TEST(DecomposedPlanner, SetGoalAndSetActiveReachTheComponents) {
  const Game g = threeCrossings();
  PlannerOptions options;
  options.plan_horizon = 20;
  PlannerOptions joint_options = options;
  joint_options.decompose = false;
  Planner joint(g, joint_options), decomposed(g, options);
  Vector x = g.jointInitialState();
  joint.update(0.0, x);
  decomposed.update(0.0, x);
  // A new goal for agent 4, and agent 0 drops out.
  Vector goal = g.agents[4].tracking.goal;
  goal(0) += 3.0;
  for (Planner* p : {&joint, &decomposed}) {
    p->setGoal(4, goal);
    p->setActive(0, false);
  }
  const Plan& a = joint.update(joint.period(), x);
  const Plan& b = decomposed.update(joint.period(), x);
  ASSERT_TRUE(a.replanned && b.replanned);
  EXPECT_EQ(b.gain_block_of[0], -1);
  EXPECT_EQ(b.components, 3);
  EXPECT_EQ(b.command(g, 0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(b.gain(g, 0, 0).cwiseAbs().maxCoeff(), 0.0);
  const int H = options.plan_horizon;
  EXPECT_LT((a.states[H] - b.states[H]).cwiseAbs().maxCoeff(), 1e-3);
  // The goal moved agent 4's plan (against the first replan's end).
  EXPECT_GT(b.states[H](g.stateOffset(4)), decomposed.game().agents[4].x0(0));
}

// The planner's partition (flat buffers, hysteresis) is solveDecomposed's:
// without owners, the components of interactionComponents.
TEST(DecomposedPlanner, PartitionMatchesInteractionComponents) {
  for (unsigned seed : {1u, 5u, 9u}) {
    Game g = scalingGame(40, 30, ScalingVariant::kField, seed);
    for (auto& a : g.agents) a.x0.head(2) *= 0.45;  // closer: larger components
    const std::vector<Vector> x = rollout(g, std::vector<Vector>(g.horizon, Vector::Zero(g.controlDim())));
    const auto reference = interactionComponents(g, x);
    const InteractionIndex index(g);
    const double margin = 0.1 * index.maxReach();
    std::vector<InteractingPair> pairs;
    BroadPhaseScratch broad;
    findInteractingPairs(index, x, 2.0 * margin, pairs, broad);
    InteractionPartition partition;
    PartitionScratch scratch;
    partitionInteractions(index, pairs, margin, std::vector<int>(g.agentCount(), -1),
                          std::vector<bool>(g.agentCount(), true), partition, scratch);
    ASSERT_EQ(partition.count(), static_cast<int>(reference.size())) << seed;
    int largest = 0;
    for (int c = 0; c < partition.count(); ++c) {
      EXPECT_EQ(std::vector<int>(partition.begin(c), partition.end(c)), reference[c]) << seed << " " << c;
      largest = std::max<int>(largest, reference[c].size());
    }
    EXPECT_EQ(partition.largest(), largest);
    EXPECT_GT(largest, 1) << seed;  // the premise: some agents interact
    // Hysteresis: with every agent owned by one solve, pairs up to 2 margin
    // hold; excluding an agent drops it from every component.
    std::vector<bool> include(g.agentCount(), true);
    partitionInteractions(index, pairs, margin, std::vector<int>(g.agentCount(), 0), include, partition, scratch);
    EXPECT_LE(partition.count(), static_cast<int>(reference.size()));
    include[reference[0].front()] = false;
    partitionInteractions(index, pairs, margin, std::vector<int>(g.agentCount(), 0), include, partition, scratch);
    EXPECT_EQ(static_cast<int>(partition.members.size()), g.agentCount() - 1);
    for (int a : partition.members) EXPECT_NE(a, reference[0].front());
  }
}

TEST(DecomposedPlanner, ClosedLoopRunReportsPartitionsAndBudget) {
  const Game g = scalingGame(12, 50, ScalingVariant::kField, 2);
  MpcOptions options;
  options.plan_horizon = 20;
  options.rate = 10.0;
  options.duration = 2.0;
  options.record_plans = true;
  const MpcRun run = runClosedLoop(g, options);
  ASSERT_EQ(run.components.size(), run.solve_times_ms.size());
  ASSERT_EQ(run.largest_components.size(), run.solve_times_ms.size());
  int over = 0, most = 0;
  for (std::size_t r = 0; r < run.solve_times_ms.size(); ++r) {
    over += run.solve_times_ms[r] > 1000.0 * run.plant_dt;
    most = std::max(most, run.components[r]);
    EXPECT_LE(run.largest_components[r], g.agentCount());
    EXPECT_EQ(run.plans[r].components, run.components[r]);
  }
  EXPECT_EQ(run.over_budget_steps, over);
  EXPECT_GT(most, 1);  // the field splits
  EXPECT_EQ(run.failed_steps, 0);
}

}  // namespace
}  // namespace pilqr
