// SPDX-License-Identifier: BSD-3-Clause
// The controls through partial, noisy observations (pilqr/sensitivity/observation_guess.hpp) of a game with
// control bounds: they stay within the bounds and pass as close to the observations as the noise allows. (A
// reconstruction that ignored the bounds and was clamped afterwards drifted a metre off the observations and
// gave the fit audit's case 27 a wrong inverse-KKT start.)
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/sensitivity/equilibrium_solve.hpp"
#include "pilqr/sensitivity/observation_guess.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

TEST(ControlsThroughObservations, StayWithinTheControlBoundsAndNearTheObservations) {
  Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  for (Agent& a : game.agents) {
    a.u_min = Eigen::Vector2d(-1.0, -0.6);
    a.u_max = Eigen::Vector2d(1.0, 0.6);
  }
  const EquilibriumSolution truth = solveEquilibrium(game, equilibriumKindOf(game), SolverOptions{});
  std::vector<int> knots;
  for (int k = 0; k <= game.horizon; k += 2) knots.push_back(k);
  ObservationSet obs = observe(game, truth.result.trajectory, {}, knots, true);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (auto& o : obs.items)
    for (int e = 0; e < o.value.size(); ++e) o.value(e) += noise(rng);

  // From zero controls (far from the truth's), with the inverse-KKT start's regularization.
  const std::vector<Vector> prior(game.horizon, Vector::Zero(game.controlDim()));
  const std::vector<Vector> u = controlsThroughObservations(game, obs, prior, 1e-3, 50);
  ASSERT_EQ(static_cast<int>(u.size()), game.horizon);
  int at_bound = 0;
  for (const Vector& uk : u)
    for (int i = 0; i < game.agentCount(); ++i) {
      const Agent& a = game.agents[i];
      const auto ui = uk.segment(game.controlOffset(i), 2);
      EXPECT_TRUE((ui.array() >= a.u_min.array()).all() && (ui.array() <= a.u_max.array()).all()) << ui.transpose();
      at_bound += ((ui - a.u_min).cwiseAbs().minCoeff() < 1e-9) + ((ui - a.u_max).cwiseAbs().minCoeff() < 1e-9);
    }
  EXPECT_GT(at_bound, 0) << "the bounds do not bind: the test tests nothing";
  const Trajectory t{rollout(game, u), u};
  const Vector r = observationResidual(game, obs, t);
  // Noise of 0.1 m, fitted by 2 controls per agent and step: the residual is at most the noise.
  EXPECT_LT(std::sqrt(r.squaredNorm() / r.size()), 0.1);
}

}  // namespace
}  // namespace pilqr
