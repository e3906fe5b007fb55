// SPDX-License-Identifier: BSD-3-Clause
// Topology consistency in receding horizon (pilqr/mpc/topology_consistency.hpp):
// under noise the consistent planner keeps each pair's class where the plain
// warm-started replan flips it, and it switches when another class is better
// by more than the margin, not when it is better by less.
#include <gtest/gtest.h>

#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/mpc/planner.hpp"
#include "head_on_swap.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

Game headOnSwap(double offset) { return test::headOnSwap(4.0, offset, 40); }

TEST(TopologyConsistency, KeepsTheClassesUnderNoiseWhereThePlainReplanFlips) {
  // The shipped roundabout: six unicycles swap through the centre; in its
  // first second of noisy replans the plain warm start slides between
  // classes (measured: 9, 0, 4, 2, 0, 2 switches over seeds 1-6).
  const Game game = loadScenarioFile(test::scenarioPath("roundabout6.yaml"));
  int plain_switches = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    MpcOptions options;
    options.plan_horizon = game.horizon;
    options.duration = 1.0;
    options.noise = 0.05;
    options.seed = seed;
    options.record_plans = false;
    const MpcRun plain = runClosedLoop(game, options);
    ASSERT_GE(plain.topology_switches, 0);
    plain_switches += plain.topology_switches;
    options.consistency.alternatives = 4;
    const MpcRun consistent = runClosedLoop(game, options);
    EXPECT_EQ(consistent.topology_switches, 0) << "seed " << seed;
    EXPECT_EQ(consistent.failed_steps, 0) << "seed " << seed;
  }
  EXPECT_GT(plain_switches, 0) << "the plain replan should flip somewhere, or this test shows nothing";
}

// One Planner, committed to b passing on a's left (counter-clockwise); after
// three replans b is measured 1.8 m to the right of where the plan had it:
// passing on the right is now about 7 % cheaper, passing left still an
// equilibrium (measured: potentials 117 and 126).
struct Teleported {
  Plan before, after;
  int after_turn = 0;  // of the plan in use after the jump
};

Teleported teleport(double margin) {
  const Game game = headOnSwap(0.4);
  PlannerOptions options;
  options.plan_horizon = 40;
  options.consistency.alternatives = 2;
  options.consistency.switch_margin = margin;
  Planner planner(game, options);
  Vector x = game.jointInitialState();
  Teleported out;
  for (int step = 0; step <= 3; ++step) {
    out.before = planner.update(0.1 * step, x);
    x = planner.plan().states[1];
  }
  x(game.stateOffset(1) + 1) -= 1.8;
  out.after = planner.update(0.4, x);
  Game plan_game = game;
  plan_game.horizon = options.plan_horizon;
  const Topology t = classifyTopology(plan_game, out.after.states, options.consistency.topology);
  if (!t.pairs.empty()) out.after_turn = t.pairs[0].turn;
  return out;
}

TEST(TopologyConsistency, SwitchesOnlyWhenAnotherClassIsBetterByTheMargin) {
  const Teleported switched = teleport(0.05);
  EXPECT_EQ(switched.before.topology_switches, 0);
  EXPECT_EQ(switched.after.switched_pairs, 1);
  EXPECT_EQ(switched.after.topology_switches, 1);
  EXPECT_EQ(switched.after_turn, -1);
  // 7 % is not enough for a 20 % margin: the planner stays left, on the alternative start's plan.
  const Teleported kept = teleport(0.2);
  EXPECT_EQ(kept.after.switched_pairs, 0);
  EXPECT_EQ(kept.after.topology_switches, 0);
  EXPECT_TRUE(kept.after.alternative_chosen);
  EXPECT_EQ(kept.after_turn, 1);
}

TEST(TopologyConsistency, TrackingAloneCountsWithoutChangingThePlans) {
  const Game game = headOnSwap(0.3);
  PlannerOptions plain, tracked;
  plain.plan_horizon = tracked.plan_horizon = 20;
  tracked.track_topology = true;
  Planner a(game, plain), b(game, tracked);
  Vector x = game.jointInitialState();
  for (int step = 0; step < 10; ++step) {
    const Plan& pa = a.update(0.1 * step, x);
    const Plan& pb = b.update(0.1 * step, x);
    ASSERT_EQ(pa.controls, pb.controls) << "step " << step;
    EXPECT_EQ(pb.alternatives, 0);
    x = pa.states[1];
  }
  EXPECT_EQ(a.plan().topology_switches, 0);
}

// The alternatives share the replan's time budget: once its deadline has
// passed none is started (tested with a deadline already past, no clock).
TEST(TopologyConsistency, NoAlternativeStartsOnceTheReplansDeadlineHasPassed) {
  Game plan_game = headOnSwap(0.4);
  TopologyConsistencyOptions options;
  options.alternatives = 2;
  TopologyConsistency consistency(plan_game, SolverOptions{}, options);
  PotentialIlqr solver(plan_game);
  const SolveResult warm = solver.solve();
  ASSERT_TRUE(warm.converged());
  const Vector x0 = plan_game.jointInitialState();
  EXPECT_EQ(consistency.choose(0.0, x0, &warm, warm.cost, monotonicSeconds() - 1.0), &warm);
  EXPECT_EQ(consistency.alternativesSolved(), 0);
  EXPECT_FALSE(consistency.choseAlternative());
  // Without a deadline the other side is solved.
  consistency.choose(0.0, x0, &warm, warm.cost);
  EXPECT_GT(consistency.alternativesSolved(), 0);
}

// Two unicycles driving head-on at 2 m/s, b 0.4 m to the side: their paths
// under zero controls (what a solve stopped at once returns) meet already,
// so the free paths have a conflict and alternatives to solve even when no
// solve gets time to iterate.
Game headOnDrive() {
  Game g;
  g.name = "head_on_drive";
  g.dt = 0.1;
  g.horizon = 40;
  for (int i = 0; i < 2; ++i) {
    const double x = i == 0 ? -4.0 : 4.0, y = i == 0 ? 0.0 : 0.4, heading = i == 0 ? 0.0 : M_PI;
    Agent a;
    a.name = i == 0 ? "a" : "b";
    a.dynamics_name = "unicycle";
    a.dynamics = makeDynamics("unicycle");
    a.x0 = (Vector(4) << x, y, heading, 2.0).finished();
    a.tracking.goal = (Vector(4) << -x, y, heading, 2.0).finished();
    a.tracking.u_ref = Vector::Zero(2);
    a.tracking.Q = Vector((Vector(4) << 1.0, 1.0, 0.0, 1.0).finished()).asDiagonal();
    a.tracking.R = Matrix::Identity(2, 2);
    a.tracking.Qf = Vector((Vector(4) << 10.0, 10.0, 0.0, 10.0).finished()).asDiagonal();
    g.agents.push_back(a);
  }
  g.couplings.push_back(proximityCoupling(0, 1, 1.5, 100.0, 100.0));
  return g;
}

TEST(TopologyConsistency, ThePlannersAlternativesGetWhatIsLeftOfTheReplansBudget) {
  const Game game = headOnDrive();
  PlannerOptions options;
  options.plan_horizon = 40;
  options.consistency.alternatives = 2;
  const Vector x = game.jointInitialState();
  Planner unlimited(game, options);
  EXPECT_GT(unlimited.update(0.0, x).alternatives, 0);
  // A budget of 1 ns per replan is spent by the warm solve (each alternative
  // would get 1 ns of its own if it were counted per solve), and a deadline
  // long past on the monotonic clock is spent before the replan starts.
  PlannerOptions budget = options, deadline = options;
  budget.solver.time_budget = 1e-9;
  deadline.solver.deadline = 0.0;
  for (const PlannerOptions& spent : {budget, deadline}) {
    Planner planner(game, spent);
    const Plan& plan = planner.update(0.0, x);
    EXPECT_EQ(plan.alternatives, 0);
    EXPECT_FALSE(plan.alternative_chosen);
    EXPECT_TRUE(plan.replanned);  // the warm solve's best iterate
  }
}

TEST(TopologyConsistency, NeedsAPotentialGameReplannedDensely) {
  Game game = headOnSwap(0.3);
  game.couplings[0].weight_first = 50.0;
  PlannerOptions options;
  options.consistency.alternatives = 2;
  EXPECT_THROW(Planner(game, options), std::invalid_argument);
}

}  // namespace
}  // namespace pilqr
