// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The equilibrium of a game polished by the sensitivity's Newton step: the
// fit tests' observations, exact to the sensitivity's accuracy.
#include <gtest/gtest.h>

#include "pilqr/game/game.hpp"
#include "pilqr/game/trajectory.hpp"
#include "pilqr/sensitivity/equilibrium_sensitivity.hpp"
#include "pilqr/sensitivity/equilibrium_solve.hpp"

namespace pilqr::test {

inline Trajectory polishedEquilibrium(const Game& game) {
  const EquilibriumSolution s = solveEquilibrium(game, equilibriumKindOf(game), SolverOptions{});
  const EquilibriumSensitivity polished(game, s.result.trajectory, {}, s.multipliers);
  EXPECT_TRUE(polished.report().usable()) << polished.report().message;
  return polished.trajectory();
}

}  // namespace pilqr::test
