// Numerical faults: solvers report a status and a finite best iterate, never
// a non-finite trajectory labelled success.
#include <gtest/gtest.h>

#include <cmath>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/solvers/ilqgames.hpp"
#include "pilqr/solvers/ilqr.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

bool finite(const Trajectory& t) {
  for (const auto& x : t.x)
    if (!x.allFinite()) return false;
  for (const auto& u : t.u)
    if (!u.allFinite()) return false;
  return true;
}

void expectHonest(const SolveResult& r) {
  if (r.converged()) {
    EXPECT_TRUE(finite(r.trajectory));
    EXPECT_TRUE(std::isfinite(r.cost));
  }
  if (r.status != SolverStatus::kDiverged) EXPECT_TRUE(finite(r.trajectory)) << statusName(r.status);
}

// Euler-angle singularity of the 6D quadrotor: pitch exactly pi/2.
TEST(NumericalFaults, QuadrotorAtSingularPitch) {
  Game game = loadScenarioFile(test::scenarioPath("quad_swap.yaml"));
  game.agents[0].x0(4) = M_PI / 2;
  PotentialIlqr solver(game);
  const SolveResult& r = solver.solve();
  expectHonest(r);
  EXPECT_TRUE(finite(r.trajectory));
}

// A warm start that explodes the rollout: diverged, and no step is taken.
TEST(NumericalFaults, ExplodingWarmStartIsDiverged) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  const std::vector<Vector> huge(game.horizon, Vector::Constant(game.controlDim(), 1e9));
  PotentialIlqr potential(game);
  EXPECT_EQ(potential.solve(huge).status, SolverStatus::kDiverged);
  IlqGamesSolver games(game, Equilibrium::kOpenLoop);
  EXPECT_EQ(games.solve(huge).status, SolverStatus::kDiverged);
  std::vector<Vector> nan(game.horizon, Vector::Constant(game.controlDim(), std::nan("")));
  EXPECT_EQ(potential.solve(nan).status, SolverStatus::kDiverged);
}

// Large but finite controls that send the bicycle's steering near pi/2
// (tan -> huge): the solver recovers or reports, never NaN as success.
TEST(NumericalFaults, SteeringNearSingularity) {
  const Game game = loadScenarioFile(test::dataPath("t_junction3.yaml"));
  std::vector<Vector> warm(game.horizon, Vector::Zero(game.controlDim()));
  for (auto& u : warm) u(game.controlOffset(1)) = 1.5707;
  PotentialIlqr solver(game);
  expectHonest(solver.solve(warm));
}

}  // namespace
}  // namespace pilqr
