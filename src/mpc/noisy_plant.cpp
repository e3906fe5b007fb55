// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/mpc/noisy_plant.hpp"

#include <algorithm>

namespace pilqr {
namespace {

constexpr double kBackoffPerNoise = 3.0;  // standard deviations

// Agent bounds side by side, infinite where an agent has none.
void jointBounds(const Game& game, bool controls, Vector& lo, Vector& hi) {
  const int size = controls ? game.controlDim() : game.stateDim();
  lo = Vector::Constant(size, -kInf);
  hi = Vector::Constant(size, kInf);
  for (int i = 0; i < game.agentCount(); ++i) {
    const Agent& a = game.agents[i];
    const int o = controls ? game.controlOffset(i) : game.stateOffset(i);
    const int n = controls ? a.dynamics->controlDim() : a.dynamics->stateDim();
    const Vector& min = controls ? a.u_min : a.x_min;
    const Vector& max = controls ? a.u_max : a.x_max;
    if (min.size() == n) lo.segment(o, n) = min;
    if (max.size() == n) hi.segment(o, n) = max;
  }
}

// The agents' noise factors side by side (Agent::state_noise_scale, input_noise_scale), 1 where an agent has none.
Vector jointNoiseScale(const Game& game, bool controls) {
  Vector scale = Vector::Ones(controls ? game.controlDim() : game.stateDim());
  for (int i = 0; i < game.agentCount(); ++i) {
    const Agent& a = game.agents[i];
    const Vector& own = controls ? a.input_noise_scale : a.state_noise_scale;
    if (own.size() > 0) scale.segment(controls ? game.controlOffset(i) : game.stateOffset(i), own.size()) = own;
  }
  return scale;
}

}  // namespace

NoisyPlant::NoisyPlant(const Game& plant_game, NoiseModel model, double noise, unsigned seed)
    : game_(plant_game),
      dynamics_(plant_game),
      model_(model),
      noise_(noise),
      rng_(seed),
      normal_(0.0, noise > 0.0 ? noise : 1.0),
      clean_(plant_game.stateDim()),
      noisy_u_(plant_game.controlDim()) {
  jointBounds(plant_game, false, x_lo_, x_hi_);
  jointBounds(plant_game, true, u_lo_, u_hi_);
  x_scale_ = jointNoiseScale(plant_game, false);
  u_scale_ = jointNoiseScale(plant_game, true);
}

void NoisyPlant::step(const Vector& x, const Vector& u, Vector& next) {
  dynamics_.step(x, u, next);
  if (!(noise_ > 0.0)) return;
  clean_ = next;
  if (model_ == NoiseModel::kInput) {
    // Every entry draws, whatever its factor, so that one seed's draws do not depend on the factors.
    for (int a = 0; a < u.size(); ++a)
      noisy_u_(a) = std::clamp(u(a) + u_scale_(a) * normal_(rng_), u_lo_(a), u_hi_(a));
    dynamics_.step(x, noisy_u_, next);
  } else {
    for (int a = 0; a < next.size(); ++a) next(a) += x_scale_(a) * normal_(rng_);
  }
  for (int a = 0; a < next.size(); ++a)
    next(a) = std::clamp(next(a), std::min(x_lo_(a), clean_(a)), std::max(x_hi_(a), clean_(a)));
}

double defaultConstraintBackoff(const Game& plant_game, NoiseModel model, double noise) {
  if (model == NoiseModel::kState) {
    const Vector scale = jointNoiseScale(plant_game, false);
    double largest = 0.0;
    for (int i = 0; i < plant_game.agentCount(); ++i)
      largest = std::max(largest, scale.segment(plant_game.stateOffset(i),
                                                plant_game.agents[i].dynamics->positionDim()).maxCoeff());
    return kBackoffPerNoise * noise * largest;
  }
  const Vector scale = jointNoiseScale(plant_game, true);
  JointDynamics dynamics(plant_game);
  std::vector<Matrix> A, B;
  for (int i = 0; i < plant_game.agentCount(); ++i) {
    A.emplace_back(dynamics.stateDim(i), dynamics.stateDim(i));
    B.emplace_back(dynamics.stateDim(i), dynamics.controlDim(i));
  }
  dynamics.linearize(plant_game.jointInitialState(), Vector::Zero(plant_game.controlDim()), A, B);
  double gain = 0.0;
  for (int i = 0; i < plant_game.agentCount(); ++i) {
    const int position = plant_game.agents[i].dynamics->positionDim();
    for (int j = 0; j < B[i].cols(); ++j)
      gain = std::max(gain, scale(plant_game.controlOffset(i) + j) * B[i].col(j).head(position).norm());
  }
  return kBackoffPerNoise * noise * gain;
}

}  // namespace pilqr
