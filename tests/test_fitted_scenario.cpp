// SPDX-License-Identifier: BSD-3-Clause
// The fitted scenario (pilqr/io/fitted_scenario.hpp): the input's node tree
// with the parameters replaced, which reads back as the fitted game and
// leaves everything else as it was.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "pilqr/io/fitted_scenario.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

void expectSameAgents(const Game& a, const Game& b) {
  ASSERT_EQ(a.agentCount(), b.agentCount());
  for (int i = 0; i < a.agentCount(); ++i) {
    EXPECT_EQ(a.agents[i].name, b.agents[i].name);
    EXPECT_EQ(a.agents[i].dynamics_name, b.agents[i].dynamics_name);
    EXPECT_EQ(a.agents[i].x0, b.agents[i].x0);
    EXPECT_EQ(a.agents[i].tracking.goal, b.agents[i].tracking.goal);
    EXPECT_EQ(a.agents[i].tracking.Q, b.agents[i].tracking.Q);
    EXPECT_EQ(a.agents[i].tracking.R, b.agents[i].tracking.R);
    EXPECT_EQ(a.agents[i].tracking.Qf, b.agents[i].tracking.Qf) << a.agents[i].name;
    EXPECT_EQ(a.agents[i].tracking.u_ref, b.agents[i].tracking.u_ref);
  }
  ASSERT_EQ(a.couplings.size(), b.couplings.size());
  for (std::size_t c = 0; c < a.couplings.size(); ++c) {
    EXPECT_EQ(a.couplings[c].weight_first, b.couplings[c].weight_first);
    EXPECT_EQ(a.couplings[c].weight_second, b.couplings[c].weight_second);
    EXPECT_EQ(a.couplings[c].reach(), b.couplings[c].reach());
  }
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.horizon, b.horizon);
  EXPECT_EQ(a.constraints.size(), b.constraints.size());
}

TEST(FittedScenario, ReadsBackAsTheFittedGame) {
  const std::string path = test::scenarioPath("mixed_crossing.yaml");
  const std::string text = test::readText(path);
  const Game game = loadScenarioFile(path);
  const ParameterSet params(game, {"agents[car].goal[0,3]", "agents[robot].Q", "agents[walker_south].R",
                                   "couplings[2].d_prox", "couplings[1].weight"});
  Vector theta = params.values(game);
  for (int j = 0; j < theta.size(); ++j) theta(j) = theta(j) * 1.1 + 0.1 / 3.0;
  const std::string fitted = fittedScenarioYaml(text, path, game, params, theta);
  const Game back = loadScenarioString(fitted, "fitted.yaml");
  expectSameAgents(back, params.applied(game, theta));
  EXPECT_EQ(params.values(back), theta);  // shortest round-trip numbers
  EXPECT_EQ(back.mpc_defaults.horizon_steps, game.mpc_defaults.horizon_steps);
  // The full-matrix Q of a walker stays a matrix, untouched.
  EXPECT_NE(fitted.find("[[1.0, 0.2, 0.0, 0.0], [0.2, 1.0, 0.0, 0.0]"), std::string::npos);
}

TEST(FittedScenario, WritesOutTheDefaultsAFittedValueChanges) {
  const std::string text =
      "name: two\ndt: 0.1\nhorizon: 10\nagents:\n"
      "  - {name: a, dynamics: double_integrator, x0: [0, 0, 0, 0], goal: [5, 0, 0, 0], Q: [1, 1, 1, 1], R: [1, 1]}\n"
      "  - {name: b, dynamics: double_integrator, x0: [5, 1, 0, 0], goal: [0, 1, 0, 0], Q: [1, 1, 1, 1], R: [1, 1]}\n"
      "couplings:\n  - {type: proximity, agents: all, d_prox: 2.0, weight: 50}\n";
  const Game game = loadScenarioString(text, "two.yaml");
  const ParameterSet params(game, {"agents[a].Q[0]", "couplings[0].weight.b", "agents[b].u_ref[1]"});
  const Vector theta = Eigen::Vector3d(2.5, 80.0, 0.25);
  const std::string fitted = fittedScenarioYaml(text, "two.yaml", game, params, theta);
  const Game back = loadScenarioString(fitted, "fitted.yaml");
  // Agent a had no Qf (it meant Q): the old Q is written as its Qf.
  EXPECT_EQ(back.agents[0].tracking.Q(0, 0), 2.5);
  EXPECT_EQ(back.agents[0].tracking.Qf(0, 0), 1.0);
  // One weight for both became a map with b's replaced.
  EXPECT_EQ(back.couplings[0].weight_first, 50.0);
  EXPECT_EQ(back.couplings[0].weight_second, 80.0);
  EXPECT_EQ(back.agents[1].tracking.u_ref(1), 0.25);
  expectSameAgents(back, params.applied(game, theta));
}

TEST(FittedScenario, RefusesTextThatIsNotTheGames) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3.yaml"));
  const ParameterSet params(game, {"couplings[0].weight"});
  EXPECT_THROW(fittedScenarioYaml("name: x\nagents: []\n", "x.yaml", game, params, Vector::Ones(1)), InputError);
  EXPECT_THROW(fittedScenarioYaml("agents: [", "x.yaml", game, params, Vector::Ones(1)), InputError);
}

}  // namespace
}  // namespace pilqr
