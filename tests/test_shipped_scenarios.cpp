// SPDX-License-Identifier: BSD-3-Clause
// Every scenario in scenarios/ converges from zero controls to a Nash
// equilibrium with the agents kept apart.
#include <gtest/gtest.h>

#include <filesystem>

#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/solver/solver_option_table.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

std::vector<std::string> shippedScenarios() {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(PILQR_SCENARIO_DIR))
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class ShippedScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScenario, ConvergesToASeparatedNashEquilibrium) {
  const Game game = loadScenarioFile(test::scenarioPath(GetParam()));
  ASSERT_TRUE(checkPotential(game).is_potential);
  // With the scenario's own solver block (a road scene's iteration cap), as `pilqr solve` has it.
  PotentialIlqr solver(game, scenarioSolverOptions(game.solver_defaults.settings));
  const SolveResult& result = solver.solve();
  ASSERT_EQ(result.status, SolverStatus::kConverged) << "after " << result.iterations << " iterations";
  for (const auto& x : result.trajectory.x) ASSERT_TRUE(x.allFinite());
  // Each coupled pair stays at least 70% of its own d_prox apart: the
  // penalty is soft, so some intrusion is the price the agents accept.
  // Vehicles' rectangles (footprint_proximity) pass each other closer than
  // their reach, which spans their lengths: there the circles covering the
  // two rectangles never overlap (no circle pair intrudes by more than its
  // d_prox, so the term's value stays below d_prox^2).
  for (const auto& c : game.couplings)
    for (int k = 0; k < game.horizon; ++k) {
      const std::string pair = game.agents[c.first].name + "-" + game.agents[c.second].name;
      if (c.term->type() == "footprint_proximity") {
        const Vector& x = result.trajectory.x[k];
        const auto xi = x.segment(game.stateOffset(c.first), game.agents[c.first].dynamics->stateDim());
        const auto xj = x.segment(game.stateOffset(c.second), game.agents[c.second].dynamics->stateDim());
        double d_prox = 0.0;
        for (const TermParameter& parameter : c.term->parameters())
          if (parameter.name == "d_prox") d_prox = parameter.value(0);
        EXPECT_LE(std::sqrt(c.term->value(k, xi, xj, c.dim)), d_prox) << pair << " at step " << k;
      } else {
        EXPECT_GE(couplingDistance(game, c, result.trajectory.x[k]), 0.7 * c.reach()) << pair << " at step " << k;
      }
    }
  // The states are the rollout of the controls.
  const std::vector<Vector> states = rollout(game, result.trajectory.u);
  for (int k = 0; k <= game.horizon; ++k) EXPECT_LT((states[k] - result.trajectory.x[k]).norm(), 1e-12);
  const NashCertificate certificate = certifyNash(game, result.trajectory);
  EXPECT_LE(certificate.max_gap, 1e-5);
  // Descent: the potential never increases across iterations.
  for (size_t i = 1; i < result.log.size(); ++i) EXPECT_LE(result.log[i].cost, result.log[i - 1].cost);
}

INSTANTIATE_TEST_SUITE_P(All, ShippedScenario, ::testing::ValuesIn(shippedScenarios()),
                         [](const auto& info) {
                           std::string name = info.param.substr(0, info.param.size() - 5);
                           return name;
                         });

}  // namespace
}  // namespace pilqr
