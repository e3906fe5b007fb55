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

// Two double integrators side by side; the first's noise factors given by `scale` (a YAML noise_scale map).
Game scaledPair(const std::string& scale) {
  return loadScenarioString(
      "name: scaled\ndt: 0.1\nhorizon: 10\nagents:\n"
      "  - {name: a, dynamics: double_integrator, x0: [0, 0, 0, 0], goal: [0, 0, 0, 0], Q: [1, 1, 1, 1], R: [1, 1], "
      "noise_scale: " + scale + "}\n"
      "  - {name: b, dynamics: double_integrator, x0: [5, 0, 0, 0], goal: [5, 0, 0, 0], Q: [1, 1, 1, 1], R: [1, 1]}\n");
}

TEST(NoisyPlant, EachEntryDrawsItsNoiseTimesItsFactorInTheSameOrder) {
  // The same seed with and without factors: entry by entry the scaled run's noise is the factor times the other's.
  const Game plain = scaledPair("{}");
  for (NoiseModel model : {NoiseModel::kState, NoiseModel::kInput}) {
    const bool input = model == NoiseModel::kInput;
    const Game scaled = scaledPair(input ? "{input: [0, 2]}" : "{state: [0, 2, 1, 0.5]}");
    NoisyPlant a(plain, model, 0.3, 11), b(scaled, model, 0.3, 11);
    JointDynamics dynamics(plain);
    const Vector x = plain.jointInitialState(), u = Vector::Zero(4);
    Vector clean(8), next_a(8), next_b(8);
    dynamics.step(x, u, clean);
    for (int k = 0; k < 5; ++k) {
      a.step(x, u, next_a);
      b.step(x, u, next_b);
      const Vector noise_a = next_a - clean, noise_b = next_b - clean;
      if (input) {
        // Agent a's first control entry (x acceleration) draws noise and drops it; its y one is doubled.
        EXPECT_EQ(noise_b(0), 0.0);
        EXPECT_EQ(noise_b(2), 0.0);
        EXPECT_NEAR(noise_b(1), 2.0 * noise_a(1), 1e-15);
        EXPECT_NEAR(noise_b(3), 2.0 * noise_a(3), 1e-15);
      } else {
        const Vector factor = (Vector(4) << 0.0, 2.0, 1.0, 0.5).finished();
        for (int e = 0; e < 4; ++e) EXPECT_NEAR(noise_b(e), factor(e) * noise_a(e), 1e-15) << "entry " << e;
      }
      // The second agent has no factors: its noise is the plain run's, draw for draw.
      EXPECT_EQ(noise_b.tail(4), noise_a.tail(4)) << noiseModelName(model) << " step " << k;
    }
  }
}

TEST(NoisyPlant, TheBackoffFollowsTheLargestScaledEntry) {
  // State: the largest factor of a position entry (velocities do not count).
  EXPECT_DOUBLE_EQ(defaultConstraintBackoff(scaledPair("{state: [0.5, 0.25, 4, 4]}"), NoiseModel::kState, 0.2), 0.6);
  EXPECT_DOUBLE_EQ(defaultConstraintBackoff(scaledPair("{state: [0.5, 2, 0, 0]}"), NoiseModel::kState, 0.2), 1.2);
  // Input: both agents' gains are dt^2 / 2; b has no factors, so a's cannot take the back-off below b's.
  const double one = 3 * 0.2 * 0.5 * 0.01;
  EXPECT_NEAR(defaultConstraintBackoff(scaledPair("{input: [0.1, 0.1]}"), NoiseModel::kInput, 0.2), one, 1e-12);
  EXPECT_NEAR(defaultConstraintBackoff(scaledPair("{input: [3, 0.1]}"), NoiseModel::kInput, 0.2), 3 * one, 1e-12);
}

TEST(NoisyPlant, AWrongNoiseScaleNamesTheFieldAndLine) {
  auto refused = [](const std::string& scale, const std::string& message) {
    try {
      (void)loadScenarioString(
          "name: s\ndt: 0.1\nhorizon: 10\nagents:\n  - name: a\n    dynamics: double_integrator\n"
          "    x0: [0, 0, 0, 0]\n    goal: [0, 0, 0, 0]\n    Q: [1, 1, 1, 1]\n    R: [1, 1]\n"
          "    noise_scale: " + scale + "\n",
          "s.yaml");
      ADD_FAILURE() << "accepted noise_scale: " << scale;
    } catch (const std::exception& e) {
      EXPECT_TRUE(test::contains(e.what(), message)) << e.what();
    }
  };
  refused("{input: [1, 1, 1]}", "s.yaml:11: agents[0].noise_scale.input: has 3 entries, but dynamics "
                                "'double_integrator' control has 2");
  refused("{state: [1, -1, 1, 1]}", "agents[0].noise_scale.state: entry 1 must be a finite non-negative factor");
  refused("{wind: [1, 1]}", "agents[0].noise_scale");
  refused("[1, 1]", "agents[0].noise_scale");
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
