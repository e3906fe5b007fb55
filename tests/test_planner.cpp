// SPDX-License-Identifier: BSD-3-Clause
// pilqr::Planner: replans from measured state, goal changes, agents dropping
// out and back in, bad input. (Its heap discipline: test_planner_no_allocation.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/mpc/planner.hpp"
#include "pilqr/game/objective.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

PlannerOptions plannerOptionsFor(const Game& game) {
  PlannerOptions o;
  o.plan_horizon = game.mpc_defaults.horizon_steps.value_or(game.horizon);
  o.rate = game.mpc_defaults.rate;
  o.solver.max_iterations = game.solver_defaults.max_iterations.value_or(o.solver.max_iterations);
  return o;
}

double distanceToGoal(const Game& game, int agent, const Vector& x) {
  const int o = game.stateOffset(agent), d = game.agents[agent].dynamics->positionDim();
  return (x.segment(o, d) - game.agents[agent].tracking.goal.head(d)).norm();
}

template <class F>
void expectInvalid(F&& call, const std::string& names) {
  try {
    call();
    ADD_FAILURE() << "no exception; expected one naming '" << names << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
  }
}

// A plant that is the planner's own model, stepped at the planner's rate.
struct Plant {
  explicit Plant(const Game& game, double dt) : game_(game), dynamics_((game_.dt = dt, game_)) {}
  Vector step(const Vector& x, const Vector& u) {
    Vector next(x.size());
    dynamics_.step(x, u, next);
    return next;
  }
  Game game_;
  JointDynamics dynamics_;
};

TEST(Planner, PlansFromAMeasurementThatJumpsAwayFromThePlan) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  Planner planner(game, plannerOptionsFor(game));
  const Plan& first = planner.update(0.0, game.jointInitialState());
  ASSERT_TRUE(first.replanned);
  const Vector predicted = first.states[1];

  Vector measured = predicted;
  measured(0) += 1.5;  // car1 pushed 1.5 m east of where the plan put it
  measured(1) -= 0.5;
  const Plan& second = planner.update(game.dt, measured);
  ASSERT_TRUE(second.replanned);
  EXPECT_EQ(second.states[0], measured) << "the plan starts at the measured state";
  EXPECT_GT((second.states[1] - predicted).norm(), 0.5);
  // Its rollout from the measurement is consistent with the dynamics.
  Plant plant(game, game.dt);
  EXPECT_LT((plant.step(second.states[0], second.controls[0]) - second.states[1]).norm(), 1e-9);
}

// `pilqr mpc`'s closed loop is a user of the Planner: fed that run's states
// at its times, a fresh Planner gives back exactly its controls (dt steps at
// 10 Hz: the warm start shifts one step per update; with noise the states
// are off every plan). The run starts with the initial plan, at rest.
TEST(Planner, ReplaysTheClosedLoopOfMpc) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  MpcOptions mpc;
  mpc.plan_horizon = 10;
  mpc.noise = 0.05;
  mpc.duration = 3.0;
  const MpcRun run = runClosedLoop(game, mpc);
  ASSERT_GT(run.steps, 20);
  PlannerOptions options;
  options.plan_horizon = 10;
  Planner planner(game, options);
  ASSERT_TRUE(run.initial_plan.has_value());
  EXPECT_EQ(planner.initialPlan(0.0, run.states[0]).iterations, run.initial_plan->iterations);
  for (int k = 0; k < run.steps; ++k) {
    const Plan& plan = planner.update(k * run.plant_dt, run.states[k]);
    ASSERT_EQ(plan.controls[0], run.controls[k]) << "step " << k;
    ASSERT_EQ(plan.iterations, run.iterations[k]) << "step " << k;
  }
}

TEST(Planner, ReturnsPerAgentPlansGainsAndCommands) {
  const Game game = loadScenarioFile(test::scenarioPath("quad_swap.yaml"));
  const PlannerOptions options = plannerOptionsFor(game);
  Planner planner(game, options);
  const Plan& plan = planner.update(0.0, game.jointInitialState());
  ASSERT_TRUE(plan.replanned);
  ASSERT_EQ(static_cast<int>(plan.states.size()), options.plan_horizon + 1);
  ASSERT_EQ(static_cast<int>(plan.gains.size()), options.plan_horizon);
  for (int i = 0; i < game.agentCount(); ++i) {
    const auto& model = *game.agents[i].dynamics;
    EXPECT_EQ(plan.state(game, i, 3), plan.states[3].segment(game.stateOffset(i), model.stateDim()));
    EXPECT_EQ(plan.command(game, i), plan.controls[0].segment(game.controlOffset(i), model.controlDim()));
    EXPECT_EQ(plan.gain(game, i, 2).rows(), model.controlDim());
    EXPECT_EQ(plan.gain(game, i, 2).cols(), game.stateDim());
  }
  // The gains are the solver's feedback: not all zero, and finite.
  double norm = 0.0;
  for (const auto& K : plan.gains) {
    ASSERT_TRUE(K.allFinite());
    norm += K.norm();
  }
  EXPECT_GT(norm, 0.0);
}

TEST(Planner, StateAheadInterpolatesThePlan) {
  const Game game = loadScenarioFile(test::scenarioPath("quad_swap.yaml"));
  Planner planner(game, plannerOptionsFor(game));  // 20 Hz, dt 0.1 s
  const Plan& plan = planner.update(0.0, game.jointInitialState());
  Vector out(game.stateDim());
  planner.stateAhead(0.0, out);
  EXPECT_LT((out - plan.states[0]).norm(), 1e-12);
  planner.nextState(out);  // a quarter step ahead (dt 0.2 s)
  EXPECT_DOUBLE_EQ(planner.period(), 0.05);
  EXPECT_LT((out - (0.75 * plan.states[0] + 0.25 * plan.states[1])).norm(), 1e-12);
  planner.stateAhead(0.3, out);
  EXPECT_LT((out - 0.5 * (plan.states[1] + plan.states[2])).norm(), 1e-12);
  planner.stateAhead(1e3, out);
  EXPECT_LT((out - plan.states.back()).norm(), 1e-12);
}

// The closed loop of `pilqr mpc`, done by hand over the Planner: a goal
// changed at run time is reached, and the replans stay warm (few iterations).
TEST(Planner, FollowsAGoalChangedAtRunTime) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  Planner planner(game, plannerOptionsFor(game));
  Plant plant(game, game.dt);
  Vector x = game.jointInitialState();
  const Vector new_goal = (Vector(4) << 4.0, 8.0, 1.5708, 0.0).finished();  // car1: 4 m east of its goal
  int after_change = 0, iterations_after = 0;
  for (int step = 0; step < 150; ++step) {
    if (step == 20) planner.setGoal(0, new_goal);
    const Plan& plan = planner.update(step * game.dt, x);
    ASSERT_TRUE(plan.controls[0].allFinite());
    if (step > 20) {
      ++after_change;
      iterations_after += plan.iterations;
    }
    x = plant.step(x, plan.controls[0]);
  }
  EXPECT_LT((x.head(2) - new_goal.head(2)).norm(), 0.3) << "car1 ends at " << x.head(2).transpose();
  EXPECT_LT(distanceToGoal(game, 1, x), 0.3);
  EXPECT_LT(distanceToGoal(game, 2, x), 0.3);
  EXPECT_EQ(planner.game().agents[0].tracking.goal, new_goal);
  // Cold solves of this game take tens of iterations; warm replans a few.
  EXPECT_LT(static_cast<double>(iterations_after) / after_change, 10.0);
}

TEST(Planner, AnInactiveAgentGetsZeroCommandsAndNoCoupling) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  Planner planner(game, plannerOptionsFor(game));
  Vector x0 = game.jointInitialState();
  x0.segment(4, 2) << 0.8, -7.0;  // car2 within d_prox of car1: their coupling is active
  const Plan& before = planner.update(0.0, x0);
  EXPECT_GT(before.command(game, 1).norm(), 1e-3);
  const Vector car1_with_car2 = before.command(game, 0);

  planner.setActive(1, false);
  EXPECT_FALSE(planner.active(1));
  const Plan& without = planner.update(game.dt, x0);
  ASSERT_TRUE(without.replanned);
  for (const auto& u : without.controls) EXPECT_EQ(u.segment(game.controlOffset(1), 2).norm(), 0.0);
  EXPECT_GT(without.command(game, 0).norm(), 1e-3) << "the others keep planning";

  // Without car2 the plan is the two-car game's.
  Game pair = game;
  pair.agents.erase(pair.agents.begin() + 1);
  pair.couplings.clear();
  for (const auto& c : game.couplings)
    if (c.first != 1 && c.second != 1) {
      auto kept = c;
      kept.second = c.second - 1;
      kept.first = c.first > 1 ? c.first - 1 : c.first;
      pair.couplings.push_back(kept);
    }
  Planner two(pair, plannerOptionsFor(game));
  Vector x_pair(8);
  x_pair << x0.segment(0, 4), x0.segment(8, 4);
  two.update(0.0, x_pair);
  const Plan& reference = two.update(game.dt, x_pair);
  EXPECT_LT((without.command(game, 0) - reference.command(pair, 0)).norm(), 1e-2);
  EXPECT_LT((without.command(game, 2) - reference.command(pair, 1)).norm(), 1e-2);
  EXPECT_GT((car1_with_car2 - reference.command(pair, 0)).norm(), 0.1) << "car2 mattered while active";

  planner.setActive(1, true);
  const Plan& back = planner.update(2 * game.dt, x0);
  EXPECT_GT(back.command(game, 1).norm(), 1e-3) << "car2 plans again";
}

TEST(Planner, AFailedSolveKeepsTheShiftedPreviousPlan) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  const PlannerOptions options = plannerOptionsFor(game);
  Planner planner(game, options);
  const std::vector<Vector> controls = planner.update(0.0, game.jointInitialState()).controls;
  const std::vector<Vector> states = planner.plan().states;
  // A measurement beyond the solver's divergence limit: every rollout from it diverges.
  Vector absurd = game.jointInitialState();
  absurd(0) = 10.0 * options.solver.divergence_limit;
  const Plan& kept = planner.update(game.dt, absurd);
  EXPECT_FALSE(kept.replanned);
  EXPECT_NE(kept.status, SolverStatus::kConverged);
  const int H = options.plan_horizon;
  for (int k = 0; k < H; ++k) EXPECT_EQ(kept.controls[k], controls[std::min(k + 1, H - 1)]) << k;
  for (int k = 0; k <= H; ++k) EXPECT_EQ(kept.states[k], states[std::min(k + 1, H)]) << k;
}

TEST(Planner, RejectsBadInputNamingIt) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  Planner planner(game, plannerOptionsFor(game));
  expectInvalid([&] { planner.update(0.0, Vector::Zero(5)); }, "measured state has 5 entries");
  Vector x = game.jointInitialState();
  x(6) = std::nan("");
  expectInvalid([&] { planner.update(0.0, x); }, "car2");
  expectInvalid([&] { planner.update(std::nan(""), game.jointInitialState()); }, "time");
  expectInvalid([&] { planner.setGoal(3, Vector::Zero(4)); }, "agent index 3");
  expectInvalid([&] { planner.setGoal(0, Vector::Zero(3)); }, "goal of agent 'car1' needs 4 entries");
  expectInvalid([&] { planner.setGoal(0, Vector::Constant(4, INFINITY)); }, "not finite");
  expectInvalid([&] { planner.setActive(-1, false); }, "agent index -1");
  PlannerOptions bad;
  bad.plan_horizon = 0;
  expectInvalid([&] { Planner p(game, bad); }, "plan_horizon");
  bad.plan_horizon = 5;
  bad.rate = -1.0;
  expectInvalid([&] { Planner p(game, bad); }, "rate");
}

TEST(Planner, SetActiveNeedsAPotentialGame) {
  Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  game.couplings[0].weight_second *= 2.0;  // no longer symmetric: iLQGames plans
  PlannerOptions options = plannerOptionsFor(game);
  options.solver.max_iterations = 5;
  Planner planner(game, options);
  expectInvalid([&] { planner.setActive(0, false); }, "potential game");
  EXPECT_TRUE(planner.update(0.0, game.jointInitialState()).controls[0].allFinite());
}

}  // namespace
}  // namespace pilqr
