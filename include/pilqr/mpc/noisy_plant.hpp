// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The closed loop's simulated plant: the agents' dynamics plus Gaussian noise,
// on the state or on the controls (NoiseModel), never past a physical limit.
#include <random>

#include "pilqr/game/game.hpp"
#include "pilqr/game/trajectory.hpp"

namespace pilqr {

class NoisyPlant {
 public:
  // plant_game: the plant's agents and dt (the scenario's, or its dt scaled for model mismatch).
  NoisyPlant(const Game& plant_game, NoiseModel model, double noise, unsigned seed);
  NoisyPlant(Game&&, NoiseModel, double, unsigned) = delete;  // keeps a reference

  // One plant step from x under the commanded u. kState: every state entry then
  // moves by the noise; kInput: every control entry does first, saturated at the
  // agent's control bounds (an actuator's limits). Either way no state entry
  // ends past a state bound that its noise-free step kept (a car that cannot
  // reverse, a speed limit: limits a disturbance does not carry it past).
  void step(const Vector& x, const Vector& u, Vector& next);

 private:
  const Game& game_;
  JointDynamics dynamics_;
  NoiseModel model_;
  double noise_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_;
  Vector x_lo_, x_hi_, u_lo_, u_hi_;  // joint bounds, infinite where an entry has none
  Vector x_scale_, u_scale_;          // the agents' noise_scale side by side, 1 where an agent has none
  Vector clean_, noisy_u_;
};

// Three standard deviations of one plant step's noise along a constraint's
// normal, in metres (MpcOptions::constraint_backoff's default). kState: 3 x
// noise x the largest factor (Agent::state_noise_scale) of a position entry.
// kInput: 3 x noise x the largest gain from one control entry, times its factor,
// to an agent's position over one step, at the plant's initial state (a
// bicycle's steering at its starting speed; from rest only its acceleration counts).
double defaultConstraintBackoff(const Game& plant_game, NoiseModel model, double noise);

}  // namespace pilqr
