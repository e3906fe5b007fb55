// SPDX-License-Identifier: BSD-3-Clause
// Online estimation in receding horizon (PlannerOptions::estimation,
// MpcOptions::truth): a planner for car1 that does not know where car2 and
// car3 are going learns it from their measured states while it drives.
#include <gtest/gtest.h>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/mpc/planner.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

using test::intersection;

Game hiddenTruth() {
  Game truth = intersection();
  setParameterValue(truth, resolveParameter(truth, "agents[car2].goal[0,1]"), Eigen::Vector2d(-7.0, 0.6));
  setParameterValue(truth, resolveParameter(truth, "agents[car3].goal[0,1]"), Eigen::Vector2d(6.0, 5.2));
  return truth;
}

MpcOptions estimatingOptions() {
  MpcOptions o;
  o.plan_horizon = 10;
  o.record_plans = false;
  OnlineEstimationOptions e;
  e.parameters = {"agents[car2].goal[0,1]", "agents[car3].goal[0,1]"};
  e.observed_agents = {1, 2};
  o.estimation = e;
  return o;
}

TEST(OnlineEstimation, LearnsTheOtherAgentsGoalsWhileDriving) {
  MpcOptions options = estimatingOptions();
  options.truth = hiddenTruth();
  options.ego = {0};
  const MpcRun run = runClosedLoop(intersection(), options);
  ASSERT_EQ(run.estimate_labels.size(), 4u);
  EXPECT_EQ(run.estimate_labels[0], "agents[car2].goal[0]");
  EXPECT_EQ(run.estimate_truth, Eigen::Vector4d(-7.0, 0.6, 6.0, 5.2));
  ASSERT_FALSE(run.estimates.empty());
  // The scenario's guesses were off by up to 1 m; the final estimates are within 0.1 m.
  const Vector first = run.estimates.front(), last = run.estimates.back();
  EXPECT_EQ(first, Eigen::Vector4d(-8.0, 0.0, 5.66, 5.66));  // no estimate before the window fills
  EXPECT_LT((last - run.estimate_truth).cwiseAbs().maxCoeff(), 0.1) << last.transpose();
  int refits = 0;
  for (char ran : run.estimation_ran) refits += ran;
  EXPECT_GE(refits, static_cast<int>(run.estimates.size()) - 2);
  for (bool reached : run.reached_goal) EXPECT_TRUE(reached);  // the agents reach the truth's goals
  EXPECT_GT(run.min_distance, 1.0);
}

TEST(OnlineEstimation, TheScenariosOwnBehaviourConfirmsItsParameters) {
  // Every agent follows the planner: the estimates explain its plans, up to
  // the planner's solver tolerance (the estimator's equilibria are polished).
  const MpcRun run = runClosedLoop(intersection(), estimatingOptions());
  ASSERT_FALSE(run.estimates.empty());
  for (const Vector& e : run.estimates) EXPECT_LT((e - Eigen::Vector4d(-8.0, 0.0, 5.66, 5.66)).cwiseAbs().maxCoeff(), 1e-2);
}

TEST(OnlineEstimation, ThePlannersGameCarriesTheEstimates) {
  const Game truth = hiddenTruth();
  PlannerOptions options;
  options.plan_horizon = 10;
  OnlineEstimationOptions e;
  e.parameters = {"agents[car2].goal[0,1]", "couplings[0].weight"};
  options.estimation = e;
  Planner planner(intersection(), options);
  Planner truth_planner(truth, options);
  ASSERT_NE(planner.estimator(), nullptr);
  Vector x = truth.jointInitialState();
  JointDynamics plant(truth);
  Vector next(x.size());
  bool changed = false;
  for (int step = 0; step < 12; ++step) {
    const Plan& plan = planner.update(step * truth.dt, x);
    changed = changed || plan.estimate_changed;
    EXPECT_EQ(plan.estimated, step >= 2);  // min_window 3
    if (plan.estimated) EXPECT_GT(plan.estimation_time_ms, 0.0);
    plant.step(x, truth_planner.update(step * truth.dt, x).controls[0], next);
    x = next;
  }
  EXPECT_TRUE(changed);
  const Vector& theta = planner.estimator()->theta();
  EXPECT_EQ(planner.game().agents[1].tracking.goal(0), theta(0));
  EXPECT_EQ(planner.game().agents[1].tracking.goal(1), theta(1));
  for (const auto& c : planner.game().couplings) EXPECT_EQ(c.weight_first, theta(2));
}

TEST(OnlineEstimation, RefusesBadOptions) {
  PlannerOptions options;
  options.plan_horizon = 10;
  OnlineEstimationOptions e;
  e.parameters = {"agents[car9].goal"};
  options.estimation = e;
  EXPECT_THROW(Planner(intersection(), options), ParameterPathError);
  options.estimation->parameters = {"agents[car2].goal"};
  options.estimation->window = 1;
  EXPECT_THROW(Planner(intersection(), options), std::invalid_argument);
  options.estimation->window = 10;
  options.estimation->observed_agents = {5};
  EXPECT_THROW(Planner(intersection(), options), std::invalid_argument);
  MpcOptions mpc;
  Game other = intersection();
  other.agents.pop_back();
  mpc.truth = other;
  EXPECT_THROW(runClosedLoop(intersection(), mpc), std::invalid_argument);
}

}  // namespace
}  // namespace pilqr
