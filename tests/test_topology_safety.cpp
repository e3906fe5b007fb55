// SPDX-License-Identifier: BSD-3-Clause
// Topology consistency gives way to safety (pilqr/mpc/topology_consistency.hpp):
// a plan of the kept class that brings a pair inside its reach is dropped for
// a plan that keeps a clearly wider berth, even when it is the cheaper one.
#include <gtest/gtest.h>

#include <limits>
#include <memory>

#include "pilqr/equilibria/topology.hpp"
#include "pilqr/mpc/topology_consistency.hpp"
#include "head_on_swap.hpp"

namespace pilqr {
namespace {

// Both agents on straight lines at constant speed, b shifted to a's left by
// `b_offset` from the crossing on: b passes on a's left (counter-clockwise)
// at that distance.
SolveResult straightPass(const Game& game, double b_offset) {
  SolveResult r;
  r.status = SolverStatus::kConverged;
  const Vector x0 = game.jointInitialState();
  const int K = game.horizon;
  const int a = game.stateOffset(0), b = game.stateOffset(1);
  for (int k = 0; k <= K; ++k) {
    const double s = static_cast<double>(k) / K;
    Vector x = x0;
    x(a) = (1.0 - 2.0 * s) * x0(a);
    x(b) = (1.0 - 2.0 * s) * x0(b);
    x(b + 1) = k == 0 ? x0(b + 1) : b_offset;
    r.trajectory.x.push_back(x);
  }
  r.trajectory.u.assign(K, Vector::Zero(game.controlDim()));
  return r;
}

double clearance(const Game& game, const SolveResult& r, const TopologyOptions& options) {
  double out = std::numeric_limits<double>::infinity();
  for (const PairTopology& p : classifyTopology(game, r.trajectory.x, options).pairs)
    out = std::min(out, p.closest_distance / p.reach);
  return out;
}

// Committed to b passing on a's left, the warm replan keeps that class but
// passes at 0.15 m (a tenth of the 1.5 m reach) and is given the lowest
// potential of all: keeping it would take the near-collision.
struct TightWarmPlan {
  explicit TightWarmPlan(double safety_margin) : game(test::headOnSwap(4.0, 0.4, 40)) {
    TopologyConsistencyOptions options;
    options.alternatives = 2;
    options.switch_margin = 10.0;  // out of reach: only safety may move the plan to another class
    options.safety_margin = safety_margin;
    topology = options.topology;
    consistency = std::make_unique<TopologyConsistency>(game, SolverOptions{}, options);
    consistency->commit(0.0, straightPass(game, 0.6).trajectory.x);
    warm = straightPass(game, 0.15);
    chosen = consistency->choose(0.1, game.jointInitialState(), &warm, -1e6);
  }
  Game game;
  TopologyOptions topology;
  std::unique_ptr<TopologyConsistency> consistency;
  SolveResult warm;
  const SolveResult* chosen = nullptr;
};

TEST(TopologySafety, AKeptClassPassingInsideTheReachGivesWayToASaferOne) {
  // Without the safety rule the cheap, kept, tight plan is used.
  const TightWarmPlan unsafe(std::numeric_limits<double>::infinity());
  EXPECT_EQ(unsafe.consistency->lastTopology().pairs.at(0).turn, 1);  // committed: b on a's left
  EXPECT_EQ(unsafe.chosen, &unsafe.warm);
  EXPECT_NEAR(clearance(unsafe.game, unsafe.warm, unsafe.topology), 0.1, 1e-9);

  // With it, the other side's equilibrium (a real solve with a wide berth) is taken, and counted as a switch.
  const TightWarmPlan safe(0.25);
  ASSERT_NE(safe.chosen, nullptr);
  EXPECT_TRUE(safe.consistency->choseAlternative());
  EXPECT_GE(clearance(safe.game, *safe.chosen, safe.topology), 0.1 + 0.25);
  const Topology t = classifyTopology(safe.game, safe.chosen->trajectory.x, safe.topology);
  ASSERT_EQ(t.pairs.size(), 1u);
  EXPECT_EQ(t.pairs[0].turn, -1);  // b passes on a's right
  EXPECT_EQ(safe.consistency->commit(0.1, safe.chosen->trajectory.x), 1);
}

}  // namespace
}  // namespace pilqr
