// SPDX-License-Identifier: BSD-3-Clause
// The closed loop's options are checked before any work, each message naming
// its option; and the receding-horizon classes that keep a game by reference
// cannot be given a temporary one.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "head_on_swap.hpp"
#include "pilqr/mpc/closed_loop.hpp"
#include "pilqr/mpc/fallback_plan.hpp"
#include "pilqr/mpc/path_pursuit.hpp"
#include "pilqr/mpc/plant_report.hpp"
#include "pilqr/mpc/planner.hpp"
#include "pilqr/mpc/topology_consistency.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

using pilqr::test::kNaN;

// The message runClosedLoop throws for options changed by `change` ("" when it runs).
std::string refusal(const std::function<void(MpcOptions&)>& change) {
  const Game game = test::headOnSwap(2.0, 0.5, 10);
  MpcOptions options;
  options.plan_horizon = 5;
  options.duration = 0.2;
  change(options);
  try {
    runClosedLoop(game, options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(MpcContracts, EachBadOptionIsRefusedByName) {
  EXPECT_EQ(refusal([](MpcOptions&) {}), "");
  EXPECT_NE(refusal([](MpcOptions& o) { o.goal_tolerance = kNaN; }).find("goal_tolerance"), std::string::npos);
  EXPECT_NE(refusal([](MpcOptions& o) { o.goal_tolerance = 0.0; }).find("goal_tolerance"), std::string::npos);
  EXPECT_NE(refusal([](MpcOptions& o) { o.plant_time_scale = 0.0; }).find("plant_time_scale"), std::string::npos);
  EXPECT_NE(refusal([](MpcOptions& o) { o.plant_time_scale = kNaN; }).find("plant_time_scale"), std::string::npos);
  EXPECT_NE(refusal([](MpcOptions& o) { o.noise = -1.0; }).find("noise"), std::string::npos);
  EXPECT_NE(refusal([](MpcOptions& o) { o.noise = kNaN; }).find("noise"), std::string::npos);
  EXPECT_NE(refusal([](MpcOptions& o) { o.duration = kNaN; }).find("duration"), std::string::npos);
  EXPECT_NE(refusal([](MpcOptions& o) { o.plan_horizon = 0; }).find("plan_horizon"), std::string::npos);
  EXPECT_NE(refusal([](MpcOptions& o) { o.constraint_backoff = -0.1; }).find("constraint_backoff"),
            std::string::npos);
}

TEST(MpcContracts, ThePlannerChecksItsDecompositionOptions) {
  const Game game = test::headOnSwap(2.0, 0.5, 10);
  PlannerOptions options;
  options.plan_horizon = 5;
  options.decomposition.margin_fraction = kNaN;
  try {
    Planner planner(game, options);
    FAIL() << "a NaN margin_fraction was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("margin_fraction"), std::string::npos) << e.what();
  }
}

// Each keeps a pointer or reference to its game: a temporary would dangle.
static_assert(!std::is_constructible_v<BrakingPlanner, Game&&, int>);
static_assert(!std::is_constructible_v<PlanTracker, Game&&, int>);
static_assert(!std::is_constructible_v<PathPursuit, Game&&, int>);
static_assert(!std::is_constructible_v<PlantMonitor, Game&&, double>);
static_assert(!std::is_constructible_v<TopologyConsistency, Game&&, const SolverOptions&,
                                       const TopologyConsistencyOptions&>);
static_assert(std::is_constructible_v<BrakingPlanner, const Game&, int>);
static_assert(std::is_constructible_v<PlantMonitor, const Game&, double>);

}  // namespace
}  // namespace pilqr
