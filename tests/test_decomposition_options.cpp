// SPDX-License-Identifier: BSD-3-Clause
// The decomposed solve's options and the solve request's own numbers are
// checked before any work: a NaN or negative margin, no rounds, a NaN gains
// limit or a negative equilibrium count is a one-line std::invalid_argument
// naming the option, never a wrong partition that reads as converged.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "pilqr/decomposition/decomposed_solve.hpp"
#include "pilqr/decomposition/decomposition_option_table.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/solve/solve_game.hpp"
#include "field_fixture.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

using pilqr::test::kNaN;
using pilqr::kInf;

// Two crossings 30 m apart (four agents, two components), and eight agents as
// four such crossings so that solveDecomposedIfSplit takes the game.
Game crossings(int pairs) {
  Game g;
  g.name = "crossings";
  g.horizon = 30;
  for (int p = 0; p < pairs; ++p) {
    const double ox = 30.0 * p;
    g.agents.push_back(test::fieldUnicycle("a" + std::to_string(p), ox - 5, 0, 0.0, 2.0, ox + 5, 0.3, 2.0));
    g.agents.push_back(test::fieldUnicycle("b" + std::to_string(p), ox, -5, M_PI / 2, 2.0, ox - 0.3, 5, 2.0));
  }
  test::coupleAllPairs(g);
  return g;
}

// The message of the std::invalid_argument `f` throws ("" when it throws none).
std::string invalidArgument(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

struct BadOption {
  const char* name;  // what the message must name
  std::function<void(DecompositionOptions&)> set;
};

const std::vector<BadOption>& badOptions() {
  static const std::vector<BadOption> cases = {
      {"margin_fraction", [](DecompositionOptions& d) { d.margin_fraction = kNaN; }},
      {"margin_fraction", [](DecompositionOptions& d) { d.margin_fraction = -0.5; }},
      {"margin_fraction", [](DecompositionOptions& d) { d.margin_fraction = -2.0; }},
      {"margin_fraction", [](DecompositionOptions& d) { d.margin_fraction = kInf; }},
      {"max_rounds", [](DecompositionOptions& d) { d.max_rounds = 0; }},
      {"max_rounds", [](DecompositionOptions& d) { d.max_rounds = -3; }},
      {"max_gains_bytes", [](DecompositionOptions& d) { d.max_gains_bytes = kNaN; }},
      {"max_gains_bytes", [](DecompositionOptions& d) { d.max_gains_bytes = -1.0; }},
      {"gauss_seidel_radius_factor", [](DecompositionOptions& d) { d.gauss_seidel_radius_factor = 0.0; }},
      {"gauss_seidel_radius_factor", [](DecompositionOptions& d) { d.gauss_seidel_radius_factor = kNaN; }},
      {"gauss_seidel.max_sweeps", [](DecompositionOptions& d) { d.gauss_seidel.max_sweeps = 0; }},
      {"gauss_seidel.communication_radius",
       [](DecompositionOptions& d) { d.gauss_seidel.communication_radius = kNaN; }},
  };
  return cases;
}

TEST(DecompositionOptions, EveryBadValueIsAOneLineErrorNamingIt) {
  const Game game = crossings(4);
  for (const auto& bad : badOptions()) {
    DecompositionOptions d;
    bad.set(d);
    for (const auto& [entry, message] :
         {std::pair<const char*, std::string>{"validate", invalidArgument([&] { validateDecompositionOptions(d); })},
          {"solveDecomposed", invalidArgument([&] { solveDecomposed(game, SolverOptions{}, d); })},
          {"joint step", invalidArgument([&] {
             DecompositionOptions j = d;
             j.joint_step = true;
             solveDecomposed(game, SolverOptions{}, j);
           })},
          {"solveDecomposedIfSplit", invalidArgument([&] { solveDecomposedIfSplit(game, SolverOptions{}, d, {}); })}}) {
      EXPECT_NE(message.find(std::string("decomposition option ") + bad.name + ":"), std::string::npos)
          << entry << ": " << bad.name << " -> '" << message << "'";
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
}

TEST(DecompositionOptions, TheTableAcceptsTheDefaultsAndTheDocumentedSpecialValues) {
  EXPECT_NO_THROW(validateDecompositionOptions(DecompositionOptions{}));
  DecompositionOptions d;
  d.threads = -3;               // every core
  d.max_component_agents = 0;   // no cap
  d.max_gains_bytes = kInf;     // no limit
  d.margin_fraction = 0.0;      // no hysteresis
  EXPECT_NO_THROW(validateDecompositionOptions(d));
  // Every entry names a member once.
  std::set<std::string> names;
  for (const auto& spec : decompositionOptionTable()) EXPECT_TRUE(names.insert(spec.name).second) << spec.name;
}

// The smallest accepted margin still finds the joint solve's equilibrium:
// the pairs of one crossing are within d_prox, and the crossings 30 m apart never meet.
TEST(DecompositionOptions, ZeroMarginGivesTheJointSolution) {
  const Game game = crossings(2);
  DecompositionOptions d;
  d.margin_fraction = 0.0;
  const DecomposedSolution split = solveDecomposed(game, SolverOptions{}, d);
  PotentialIlqr joint(game);
  const SolveResult& whole = joint.solve();
  ASSERT_EQ(split.result.status, SolverStatus::kConverged);
  ASSERT_EQ(whole.status, SolverStatus::kConverged);
  EXPECT_EQ(split.stats.components, 2);
  EXPECT_NEAR(split.result.cost, whole.cost, 1e-6 * std::abs(whole.cost));
}

TEST(DecompositionOptions, InteractionComponentsRefusesABadMargin) {
  const Game game = crossings(2);
  const std::vector<Vector> x = rollout(game, std::vector<Vector>(game.horizon, Vector::Zero(game.controlDim())));
  EXPECT_EQ(interactionComponents(game, x, 0.1).size(), 2u);
  for (double margin : {kNaN, -0.5}) {
    const std::string message = invalidArgument([&] { interactionComponents(game, x, margin); });
    EXPECT_NE(message.find("margin_fraction"), std::string::npos) << margin << ": " << message;
  }
}

TEST(SolveRequestContracts, BadCountsAndLimitsAreNamed) {
  const Game game = crossings(1);
  SolveRequest negative;
  negative.equilibria = -1;
  EXPECT_NE(invalidArgument([&] { solveGame(game, negative); }).find("solve request equilibria:"), std::string::npos);
  for (double bytes : {kNaN, -1.0}) {
    SolveRequest request;
    request.max_joint_gains_bytes = bytes;
    EXPECT_NE(invalidArgument([&] { solveGame(game, request); }).find("solve request max_joint_gains_bytes:"),
              std::string::npos)
        << bytes;
  }
  SolveRequest unlimited;
  unlimited.max_joint_gains_bytes = kInf;  // `pilqr solve --gains`
  EXPECT_EQ(solveGame(game, unlimited).result.status, SolverStatus::kConverged);
}

}  // namespace
}  // namespace pilqr
