// SPDX-License-Identifier: BSD-3-Clause
// The closed loop's simulated plant (NoisyPlant, docs/mpc.md "Noise"): noise on
// the state or through the controls, within the physical limits, and the
// constraint back-off each model plans with by default.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/mpc/noisy_plant.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

// One agent of the given dynamics at rest at the origin, heading 0.7 rad where it has a heading.
Game restingAgent(const std::string& dynamics, const std::string& bounds = "") {
  const bool planar_car = dynamics == "unicycle" || dynamics == "bicycle";
  const std::string x0 = planar_car ? "[0, 0, 0.7, 0]" : "[0, 0, 0, 0]";
  return loadScenarioString("name: rest\ndt: 0.1\nhorizon: 10\nagents:\n  - {name: a, dynamics: " + dynamics +
                            ", x0: " + x0 + ", goal: " + x0 + ", Q: [1, 1, 1, 1], R: [1, 1]" + bounds + "}\n");
}

// Distance of (x, y) from the line through the origin along heading theta.
double acrossHeading(const Vector& x, double theta) { return std::abs(-std::sin(theta) * x(0) + std::cos(theta) * x(1)); }

// How far a unicycle at rest, commanded to stay, gets along and across its heading in 20 noisy steps.
struct Drift {
  double along = 0.0, across = 0.0;
};
Drift restingUnicycleDrift(NoiseModel model) {
  const Game game = restingAgent("unicycle");
  NoisyPlant plant(game, model, 0.05, 7);
  Vector x = game.jointInitialState(), next(4);
  Drift drift;
  for (int k = 0; k < 20; ++k) {
    plant.step(x, Vector::Zero(2), next);
    x = next;
    drift.along = std::max(drift.along, std::hypot(x(0), x(1)));
    drift.across = std::max(drift.across, acrossHeading(x, 0.7));
  }
  return drift;
}

TEST(NoisyPlant, InputNoiseMovesAUnicycleAtRestAlongItsHeadingWhereStateNoisePushesItSideways) {
  // Through the controls the heading turns only by noise x dt-sized steps, so the motion stays on its line.
  const Drift input = restingUnicycleDrift(NoiseModel::kInput);
  EXPECT_GT(input.along, 1e-3);
  EXPECT_LT(input.across, 0.02 * input.along);
  // On the state, a car at rest slides across its heading.
  EXPECT_GT(restingUnicycleDrift(NoiseModel::kState).across, 0.05);
}

TEST(NoisyPlant, InputNoiseSaturatesAtTheControlBounds) {
  const Game game = restingAgent("double_integrator", ", u_min: [-1, -1], u_max: [1, 1]");
  NoisyPlant plant(game, NoiseModel::kInput, 1.0, 3);
  const Vector u = Vector::Constant(2, 1.0);  // at the upper bound: noise can only take some away
  Vector x = game.jointInitialState(), next(4);
  int below = 0;
  for (int k = 0; k < 50; ++k) {
    plant.step(x, u, next);
    for (int axis : {2, 3}) {
      const double dv = next(axis) - x(axis);
      EXPECT_LE(dv, 1.0 * game.dt + 1e-12) << "step " << k;
      EXPECT_GE(dv, -1.0 * game.dt - 1e-12) << "step " << k;
      below += dv < game.dt - 1e-3;
    }
    x = next;
  }
  EXPECT_GT(below, 10);  // the noise did act
}

TEST(NoisyPlant, NeitherModelCarriesAStatePastABoundItsCleanStepKept) {
  // A car that cannot reverse, at rest, commanded to stay: noise may start it forwards, never backwards.
  const Game game = restingAgent("unicycle", ", x_min: [-.inf, -.inf, -.inf, 0]");
  for (const NoiseModel model : {NoiseModel::kInput, NoiseModel::kState}) {
    NoisyPlant plant(game, model, 0.5, 11);
    Vector x = game.jointInitialState(), next(4);
    double fastest = 0.0;
    for (int k = 0; k < 40; ++k) {
      plant.step(x, Vector::Zero(2), next);
      EXPECT_GE(next(3), 0.0) << noiseModelName(model) << " step " << k;
      fastest = std::max(fastest, next(3));
      x = next;
    }
    EXPECT_GT(fastest, 0.0) << noiseModelName(model);
  }
}

TEST(NoisyPlant, StateNoiseDrawsOneNormalPerEntryInOrderSoSeededRunsRepeat) {
  const Game game = restingAgent("double_integrator");
  NoisyPlant plant(game, NoiseModel::kState, 0.1, 5);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 0.1);
  JointDynamics dynamics(game);
  Vector x = game.jointInitialState(), next(4), clean(4);
  const Vector u = (Vector(2) << 0.3, -0.2).finished();
  for (int k = 0; k < 5; ++k) {
    plant.step(x, u, next);
    dynamics.step(x, u, clean);
    for (int a = 0; a < 4; ++a) EXPECT_EQ(next(a), clean(a) + normal(rng)) << "step " << k << " entry " << a;
    x = next;
  }
}

TEST(NoisyPlant, DefaultBackoffIsThreeDeviationsOfOneStepInPosition) {
  const Game point = restingAgent("double_integrator");
  EXPECT_DOUBLE_EQ(defaultConstraintBackoff(point, NoiseModel::kState, 0.2), 0.6);
  // A double integrator's step is exact: position gains dt^2 / 2 from its acceleration.
  EXPECT_NEAR(defaultConstraintBackoff(point, NoiseModel::kInput, 0.2), 3 * 0.2 * 0.5 * 0.01, 1e-12);
  EXPECT_EQ(defaultConstraintBackoff(point, NoiseModel::kInput, 0.0), 0.0);
  // A bicycle's steering moves it sideways only at speed: the gauge is taken at the initial state.
  Game moving = restingAgent("bicycle");
  const double at_rest = defaultConstraintBackoff(moving, NoiseModel::kInput, 0.02);
  moving.agents[0].x0(3) = 20.0;
  const double at_speed = defaultConstraintBackoff(moving, NoiseModel::kInput, 0.02);
  EXPECT_GT(at_speed, 10.0 * at_rest);
}

TEST(NoisyPlant, ClosedLoopRecordsTheModelAndUnicyclesHoldTheirGoalsUnderInputNoise) {
  const Game game = test::intersection();
  MpcOptions options;
  options.plan_horizon = game.mpc_defaults.horizon_steps.value_or(game.horizon);
  options.duration = 15.0;
  options.noise = 0.02;
  options.noise_model = NoiseModel::kInput;
  options.record_plans = false;
  const MpcRun run = runClosedLoop(game, options);
  EXPECT_EQ(run.noise_model, NoiseModel::kInput);
  EXPECT_EQ(run.noise, 0.02);
  EXPECT_NEAR(run.constraint_backoff, defaultConstraintBackoff(game, NoiseModel::kInput, 0.02), 1e-15);
  for (int i = 0; i < game.agentCount(); ++i) EXPECT_TRUE(run.reached_goal[i]) << game.agents[i].name;
  EXPECT_LT(run.steps, 150);  // the run stopped at the goals, before its duration
}

TEST(NoisyPlant, TheScenarioNamesItsNoiseModelAndAWrongOneNamesTheField) {
  const std::string base =
      "name: t\ndt: 0.1\nhorizon: 10\nagents:\n  - {name: a, dynamics: double_integrator, x0: [0, 0, 0, 0], "
      "goal: [1, 0, 0, 0], Q: [1, 1, 1, 1], R: [1, 1]}\nmpc:\n  noise_model: ";
  EXPECT_EQ(loadScenarioString(base + "input\n").mpc_defaults.noise_model, NoiseModel::kInput);
  EXPECT_EQ(loadScenarioString(base + "state\n").mpc_defaults.noise_model, NoiseModel::kState);
  try {
    loadScenarioString(base + "wind\n", "s.yaml");
    ADD_FAILURE() << "accepted noise_model: wind";
  } catch (const std::exception& e) {
    EXPECT_TRUE(test::contains(e.what(), "s.yaml:7: mpc.noise_model: must be state or input, got 'wind'")) << e.what();
  }
}

}  // namespace
}  // namespace pilqr
