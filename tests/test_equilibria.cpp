// SPDX-License-Identifier: BSD-3-Clause
// Many equilibria (pilqr/equilibria): duplicate merging, selection rules, the
// topology starts, and the enumeration on the paper's intersection, under
// constraints and by groups, checked against independent certificates and
// random restarts.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "pilqr/bench/equilibria_bench.hpp"
#include "pilqr/equilibria/enumerate_equilibria.hpp"
#include "pilqr/equilibria/equilibrium_certificate.hpp"
#include "pilqr/equilibria/equilibrium_selection.hpp"
#include "pilqr/equilibria/guided_start.hpp"
#include "pilqr/equilibria/obstacle_sides.hpp"
#include "pilqr/equilibria/topology_seeds.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/games/nash_certifier.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/solve/solve_game.hpp"
#include "pilqr/solver/solver_option_table.hpp"
#include "test_support.hpp"

namespace pilqr {
namespace {

SolverOptions equilibriaOptions(const Game& game) {
  SolverOptions options;
  applySolverSettings(game.solver_defaults.settings, options);
  return options;
}

using test::intersection;

// A found equilibrium of the intersection's shape whose positions are offset by `shift` m.
FoundEquilibrium offsetCopy(const Game& game, const SolveResult& base, double shift, double potential) {
  FoundEquilibrium e;
  e.result = base;
  for (Vector& x : e.result.trajectory.x)
    for (int i = 0; i < game.agentCount(); ++i) x(game.stateOffset(i)) += shift;
  e.potential = potential;
  e.costs.assign(game.agentCount(), potential / game.agentCount());
  return e;
}

TEST(MergeDuplicates, SamePotentialAndPathsMergeOthersStay) {
  const Game game = intersection();
  PotentialIlqr solver(game, equilibriaOptions(game));
  const SolveResult base = solver.solve();
  DuplicateTolerance tolerance;  // 1e-5 relative, 0.05 m
  std::vector<FoundEquilibrium> candidates = {
      offsetCopy(game, base, 0.0, 1000.0),
      offsetCopy(game, base, 0.01, 1000.0 * (1.0 + 2e-6)),  // a duplicate: within both tolerances
      offsetCopy(game, base, 1.0, 1000.0),                  // same potential, other paths: a mirror image
      offsetCopy(game, base, 0.0, 990.0),                   // same paths, other potential (not converged alike)
      offsetCopy(game, base, 0.0, NAN),
  };
  const std::vector<FoundEquilibrium> kept = mergeDuplicates(game, candidates, tolerance);
  ASSERT_EQ(kept.size(), 4u);
  EXPECT_EQ(kept[0].potential, 990.0);  // by potential
  EXPECT_EQ(kept[1].potential, 1000.0);
  EXPECT_EQ(kept[1].duplicates, 1);
  EXPECT_EQ(kept[2].potential, 1000.0);
  EXPECT_NEAR(maxPositionDistance(game, kept[1].result.trajectory.x, kept[2].result.trajectory.x), 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(kept[3].potential));  // NaN last
  EXPECT_TRUE(sameEquilibrium(game, candidates[0], candidates[1], tolerance));
  EXPECT_FALSE(sameEquilibrium(game, candidates[0], candidates[2], tolerance));
  EXPECT_FALSE(sameEquilibrium(game, candidates[0], candidates[3], tolerance));
}

TEST(SelectEquilibrium, EachRulePicksItsOwn) {
  const Game game = intersection();
  PotentialIlqr solver(game, equilibriaOptions(game));
  const SolveResult base = solver.solve();
  std::vector<FoundEquilibrium> list = {offsetCopy(game, base, 0.0, 100.0), offsetCopy(game, base, 0.5, 110.0),
                                        offsetCopy(game, base, 2.0, 120.0)};
  list[0].costs = {50.0, 30.0, 30.0};  // total 110
  list[1].costs = {20.0, 40.0, 40.0};  // total 100, car1's best
  list[2].costs = {35.0, 35.0, 35.0};  // total 105
  EXPECT_EQ(selectEquilibrium(game, list, {}), 0);
  EXPECT_EQ(selectEquilibrium(game, list, {SelectionRule::kLowestTotalCost}), 1);
  EXPECT_EQ(selectEquilibrium(game, list, {SelectionRule::kAgentPreferred, 0}), 1);
  EXPECT_EQ(selectEquilibrium(game, list, {SelectionRule::kAgentPreferred, 2}), 0);
  Selection closest{SelectionRule::kClosestToPrevious};
  closest.previous = list[2].result.trajectory.x;
  for (Vector& x : closest.previous) x(0) += 0.1;
  EXPECT_EQ(selectEquilibrium(game, list, closest), 2);
  EXPECT_EQ(selectEquilibrium(game, {}, {}), -1);
  EXPECT_THROW(selectEquilibrium(game, list, {SelectionRule::kAgentPreferred, 7}), std::invalid_argument);
  EXPECT_THROW(selectEquilibrium(game, list, {SelectionRule::kClosestToPrevious}), std::invalid_argument);
  for (SelectionRule rule : {SelectionRule::kLowestPotential, SelectionRule::kLowestTotalCost,
                             SelectionRule::kAgentPreferred, SelectionRule::kClosestToPrevious})
    EXPECT_EQ(parseSelectionRule(selectionRuleName(rule)), rule);
  EXPECT_FALSE(parseSelectionRule("best"));
}

// Whether some order of the agents explains every crossing turn of a pattern.
bool explainedByAnOrder(const std::vector<PairConflict>& conflicts, const TurnPattern& pattern, int agents) {
  std::vector<int> order(agents);
  for (int i = 0; i < agents; ++i) order[i] = i;
  do {
    std::vector<int> rank(agents);
    for (int r = 0; r < agents; ++r) rank[order[r]] = r;
    bool all = true;
    for (size_t c = 0; c < conflicts.size() && all; ++c) {
      if (conflicts[c].a_first_turn == 0) continue;
      const int expected = rank[conflicts[c].a] < rank[conflicts[c].b] ? conflicts[c].a_first_turn
                                                                         : -conflicts[c].a_first_turn;
      all = pattern[c] == expected;
    }
    if (all) return true;
  } while (std::next_permutation(order.begin(), order.end()));
  return false;
}

TEST(CandidatePatterns, EveryPatternWhenFewOrdersWhenMany) {
  std::vector<PairConflict> three(3);
  for (int c = 0; c < 3; ++c) three[c] = {c == 2 ? 1 : 0, c == 0 ? 1 : 2, 10, {}, {1.0, 0.0}, 1, false, 2.4};
  const TurnPattern start = {-1, 1, 1};
  const auto all = candidatePatterns(three, 64, start);
  ASSERT_EQ(all.size(), 8u);
  EXPECT_EQ(all.front(), start);
  EXPECT_EQ(std::set<TurnPattern>(all.begin(), all.end()).size(), 8u);
  EXPECT_EQ(candidatePatterns(three, 3, start).size(), 3u);
  // Five agents, every pair crossing: 1024 patterns, of which 120 orders are listed first.
  std::vector<PairConflict> ten;
  for (int a = 0; a < 5; ++a)
    for (int b = a + 1; b < 5; ++b) ten.push_back({a, b, 10, {}, {1.0, 0.0}, (a + b) % 2 ? 1 : -1, false, 2.4});
  const auto orders = candidatePatterns(ten, 64, {});
  ASSERT_EQ(orders.size(), 64u);
  EXPECT_EQ(std::set<TurnPattern>(orders.begin(), orders.end()).size(), 64u);
  for (const TurnPattern& p : orders) EXPECT_TRUE(explainedByAnOrder(ten, p, 5));
  EXPECT_EQ(candidatePatterns(ten, 1000, {}).size(), 120u);
  // A vertical conflict (two quadrotors) has four choices.
  std::vector<PairConflict> quads(1);
  quads[0].vertical = true;
  const auto four = candidatePatterns(quads, 64, {});
  EXPECT_EQ(std::set<TurnPattern>(four.begin(), four.end()),
            (std::set<TurnPattern>{{1}, {-1}, {2}, {-2}}));
}

TEST(GuidedGame, AShortGuidedSolveRealizesEveryClassOfTheIntersection) {
  const Game game = intersection();
  Game relaxed = game;
  relaxed.couplings.clear();
  SolverOptions options = equilibriaOptions(game);
  PotentialIlqr free_solver(relaxed, options);
  const SolveResult free_paths = free_solver.solve();
  const InteractionIndex index(game);
  const auto conflicts = findConflicts(index, free_paths.trajectory.x, 1.25);
  ASSERT_EQ(conflicts.size(), 3u);
  for (const auto& c : conflicts) EXPECT_NE(c.a_first_turn, 0) << "every pair of the intersection crosses";
  const EnumerationOptions defaults;
  SolverOptions guide = options;
  guide.max_iterations = defaults.guide_iterations;
  for (const TurnPattern& pattern : candidatePatterns(conflicts, 8, {})) {
    const Game guided_game = guidedGame(relaxed, free_paths.trajectory.x, conflicts, pattern, defaults.guide);
    PotentialIlqr solver(guided_game, guide);  // (keeps a pointer to the game)
    const SolveResult& guided = solver.solve(free_paths.trajectory.u);
    EXPECT_EQ(patternOf(classifyTopology(game, guided.trajectory.x), conflicts), pattern);
  }
}

// The enumeration's reused guided solver gives, class after class (and back
// to the first), exactly the solve of a guided game built for each class.
TEST(GuidedStartSolver, ReusedForEveryClassItSolvesAsAFreshGuidedGame) {
  const Game game = intersection();
  const Game relaxed = withoutInteraction(game);
  SolverOptions options = equilibriaOptions(game);
  PotentialIlqr free_solver(relaxed, options);
  const SolveResult free_paths = free_solver.solve();
  const auto conflicts = findConflicts(InteractionIndex(game), free_paths.trajectory.x, 1.25);
  const EnumerationOptions defaults;
  SolverOptions guide = options;
  guide.max_iterations = defaults.guide_iterations;
  guide.final_gains = false;
  GuidedStartSolver reused(relaxed, guide);
  std::vector<TurnPattern> patterns = candidatePatterns(conflicts, 8, {});
  ASSERT_EQ(patterns.size(), 8u);
  patterns.push_back(patterns.front());
  patterns.push_back(TurnPattern{1, 0, 0});  // a pair left alone: another set of agents guided, a new game
  patterns.push_back(patterns[1]);
  for (const TurnPattern& pattern : patterns) {
    const Game guided_game = guidedGame(relaxed, free_paths.trajectory.x, conflicts, pattern, defaults.guide);
    PotentialIlqr fresh(guided_game, guide);
    const SolveResult& expected = fresh.solve(free_paths.trajectory.u);
    const SolveResult& got =
        reused.solve(free_paths.trajectory.x, free_paths.trajectory.u, conflicts, pattern, defaults.guide);
    EXPECT_EQ(got.trajectory.u, expected.trajectory.u);
    EXPECT_EQ(got.cost, expected.cost);
  }
}

// One certifier for many trajectories: each certificate is certifyNash's,
// to the bit, whatever the certifier certified before (a leftover of an
// earlier best response would show here), plain and constrained.
TEST(NashCertifier, ReusedItCertifiesEachTrajectoryAsAFreshCertificate) {
  for (const char* scenario : {"intersection3.yaml", "intersection3_limits.yaml"}) {
    const Game game = loadScenarioFile(test::scenarioPath(scenario));
    EnumerationOptions enumeration;
    enumeration.count = 3;
    enumeration.certify = false;
    const EquilibriumSet set = enumerateEquilibria(game, equilibriaOptions(game), enumeration);
    ASSERT_GE(set.equilibria.size(), 2u) << scenario;
    std::vector<Trajectory> trajectories;
    for (const FoundEquilibrium& e : set.equilibria) trajectories.push_back(e.result.trajectory);
    Trajectory perturbed = trajectories.front();  // no equilibrium: its best responses gain
    for (Vector& u : perturbed.u) u *= 0.9;
    trajectories.push_back(perturbed);
    trajectories.push_back(trajectories.front());
    const SolverOptions options = verifyCertificateOptions();
    NashCertifier certifier(game, options);
    EquilibriumCertifier verdicts(game, options, 1e-6);
    for (size_t t = 0; t < trajectories.size(); ++t) {
      const NashCertificate expected = certifyNash(game, trajectories[t], options);
      const NashCertificate got = certifier.certify(trajectories[t]);
      ASSERT_EQ(got.agents.size(), expected.agents.size());
      for (size_t i = 0; i < got.agents.size(); ++i) {
        EXPECT_EQ(got.agents[i].best_response_cost, expected.agents[i].best_response_cost) << scenario << " " << t;
        EXPECT_EQ(got.agents[i].gap, expected.agents[i].gap);
        EXPECT_EQ(got.agents[i].gradient_norm, expected.agents[i].gradient_norm);
      }
      EXPECT_EQ(got.max_violation, expected.max_violation);
      const CertificateVerdict verdict = verdicts.certify(trajectories[t]);
      EXPECT_EQ(verdict.holds, expected.holds(1e-6));
      EXPECT_EQ(verdict.max_gap, expected.max_gap);
    }
    EXPECT_FALSE(certifier.certify(perturbed).holds(1e-6)) << "the perturbed controls should fail, or this shows little";
  }
}

// Each listed equilibrium: a converged solve whose states are the rollout of
// its controls, certified anew here, and distinct from the others.
void expectDistinctCertified(const Game& game, const EquilibriumSet& set) {
  for (size_t e = 0; e < set.equilibria.size(); ++e) {
    const FoundEquilibrium& q = set.equilibria[e];
    EXPECT_TRUE(q.result.converged());
    EXPECT_TRUE(q.certified);
    Trajectory t;
    t.u = q.result.trajectory.u;
    t.x = rollout(game, t.u);
    EXPECT_LT(maxPositionDistance(game, t.x, q.result.trajectory.x), 1e-9);
    SolverOptions tight;
    tight.tolerance = 1e-12;
    tight.max_iterations = 500;
    EXPECT_TRUE(certifyNash(game, t, tight).holds(1e-6)) << "equilibrium " << e;
    EXPECT_NEAR(q.potential, potentialCost(game, t), 1e-9 * std::abs(q.potential));
    if (e > 0) EXPECT_GE(q.potential, set.equilibria[e - 1].potential);
    for (size_t f = 0; f < e; ++f)
      EXPECT_FALSE(sameEquilibrium(game, set.equilibria[f], q, EnumerationOptions{}.duplicates)) << e << " vs " << f;
  }
}

TEST(EnumerateEquilibria, TheIntersectionHasManyAndTheLowestIsTheRestartsBest) {
  const Game game = intersection();
  const SolverOptions options = equilibriaOptions(game);
  EnumerationOptions enumeration;
  enumeration.count = 8;
  enumeration.threads = 2;
  const EquilibriumSet set = enumerateEquilibria(game, options, enumeration);
  ASSERT_GE(set.equilibria.size(), 2u);
  EXPECT_LE(set.equilibria.size(), 8u);
  expectDistinctCertified(game, set);
  // The default start's solve (today's answer) is among them, and not better than the lowest.
  const double default_potential = potentialCost(game, set.default_result.trajectory);
  EXPECT_LE(set.equilibria.front().potential, default_potential);
  bool listed = false;
  for (const auto& q : set.equilibria) listed = listed || std::abs(q.potential - default_potential) < 1e-6 * default_potential;
  EXPECT_TRUE(listed);
  // Distinct classes: no two listed equilibria pass every pair the same way.
  for (size_t e = 0; e < set.equilibria.size(); ++e)
    for (size_t f = 0; f < e; ++f)
      EXPECT_GT(topologyDifferences(set.equilibria[e].topology, set.equilibria[f].topology), 0);
  // Random restarts (an independent search) reach nothing lower.
  PotentialIlqr solver(game, options);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int r = 0; r < 60; ++r) {
    std::vector<Vector> u(game.horizon, Vector::Zero(game.controlDim()));
    for (Vector& uk : u)
      for (int e = 0; e < uk.size(); ++e) uk(e) = (r % 3 + 0.5) * (e % 2 ? 1.0 : 0.3) * noise(rng);
    const SolveResult& result = solver.solve(u);
    if (result.converged())
      EXPECT_GE(potentialCost(game, result.trajectory), set.equilibria.front().potential * (1.0 - 1e-6)) << r;
  }
  // Fewer asked, fewer given: the lowest ones.
  enumeration.count = 2;
  const EquilibriumSet two = enumerateEquilibria(game, options, enumeration);
  ASSERT_EQ(two.equilibria.size(), 2u);
  EXPECT_NEAR(two.equilibria[0].potential, set.equilibria[0].potential, 1e-6 * set.equilibria[0].potential);
  EXPECT_NEAR(two.equilibria[1].potential, set.equilibria[1].potential, 1e-6 * set.equilibria[1].potential);
}

// With more classes than are seeded, the rounds around the best class so far
// reach the best that seeding every class reaches (on this crossing the best
// class lies far from the default start's, docs/equilibria.md).
TEST(EnumerateEquilibria, RoundsNearTheBestReachWhatSeedingEveryClassReaches) {
  const Game game = crossingGame(5, 6);
  const SolverOptions options = equilibriaOptions(game);
  EnumerationOptions every;
  every.count = 2;
  every.threads = 2;
  every.certify = false;
  every.perturbed_starts = 0;
  every.max_topology_seeds = 4096;
  const EquilibriumSet all = enumerateEquilibria(game, options, every);
  ASSERT_FALSE(all.equilibria.empty());
  EnumerationOptions truncated = every;
  truncated.max_topology_seeds = 64;
  ASSERT_GT(all.topology_classes, truncated.max_topology_seeds) << "the crossing must have more classes than seeded";
  const EquilibriumSet rounds = enumerateEquilibria(game, options, truncated);
  ASSERT_FALSE(rounds.equilibria.empty());
  EXPECT_GT(rounds.topology_classes, truncated.max_topology_seeds) << "no round seeded further classes";
  EXPECT_LT(rounds.topology_classes, all.topology_classes);
  const double best = all.equilibria.front().potential;
  EXPECT_NEAR(rounds.equilibria.front().potential, best, 1e-6 * std::abs(best));
}

TEST(EnumerateEquilibria, SolveGameReturnsTheSelectedOneAsTheResult) {
  const Game game = intersection();
  SolveRequest request;
  request.options = equilibriaOptions(game);
  request.equilibria = 4;
  request.threads = 2;
  const GameSolution lowest = solveGame(game, request);
  ASSERT_TRUE(lowest.equilibria);
  ASSERT_EQ(lowest.selected, 0);
  EXPECT_EQ(lowest.result.trajectory.u, lowest.equilibria->equilibria[0].result.trajectory.u);
  request.selection = {SelectionRule::kAgentPreferred, 1};
  const GameSolution car2 = solveGame(game, request);
  ASSERT_GE(car2.selected, 0);
  for (const auto& q : car2.equilibria->equilibria) EXPECT_GE(q.costs[1], car2.equilibria->equilibria[car2.selected].costs[1]);
  // Not with iLQGames, not with the decentralized mode.
  request.solver = SolverChoice::kIlqGames;
  EXPECT_THROW(solveGame(game, request), std::invalid_argument);
  request.solver = SolverChoice::kAuto;
  request.mode = SolveMode::kDecentralized;
  EXPECT_THROW(solveGame(game, request), std::invalid_argument);
}

TEST(EnumerateEquilibria, ConstrainedGamesGiveGeneralizedEquilibria) {
  const Game game = loadScenarioFile(test::scenarioPath("intersection3_limits.yaml"));
  ASSERT_TRUE(game.constrained());
  EnumerationOptions enumeration;
  enumeration.count = 3;
  enumeration.threads = 2;
  const EquilibriumSet set = enumerateEquilibria(game, equilibriaOptions(game), enumeration);
  ASSERT_GE(set.equilibria.size(), 2u);
  expectDistinctCertified(game, set);
  for (const auto& q : set.equilibria) {
    EXPECT_TRUE(q.result.constraints.present);
    EXPECT_LE(q.result.constraints.max_violation, equilibriaOptions(game).constraint_tolerance);
  }
}

TEST(EnumerateEquilibria, IndependentGroupsAreEnumeratedApartAndCombined) {
  // Three intersections 200 m apart: nine agents the decomposed solve splits into three groups.
  const Game one = intersection();
  Game game = one;
  game.name = "three_intersections";
  game.agents.clear();
  game.couplings.clear();
  for (int copy = 0; copy < 3; ++copy)
    for (const Agent& a : one.agents) {
      Agent moved = a;
      moved.name = a.name + "_" + std::to_string(copy);
      moved.x0(0) += 200.0 * copy;
      moved.tracking.goal(0) += 200.0 * copy;
      game.agents.push_back(moved);
    }
  for (int i = 0; i < game.agentCount(); ++i)
    for (int j = i + 1; j < game.agentCount(); ++j) game.couplings.push_back(proximityCoupling(i, j, 2.4, 100.0, 100.0));
  const SolverOptions options = equilibriaOptions(one);
  EnumerationOptions enumeration;
  enumeration.count = 4;
  enumeration.threads = 2;
  const EquilibriumSet set = enumerateEquilibria(game, options, enumeration);
  EXPECT_EQ(set.groups, 3);
  ASSERT_GE(set.equilibria.size(), 2u);
  expectDistinctCertified(game, set);
  // The lowest is every group at its own lowest: three times the single intersection's.
  const EquilibriumSet single = enumerateEquilibria(one, options, enumeration);
  ASSERT_FALSE(single.equilibria.empty());
  EXPECT_NEAR(set.equilibria.front().potential, 3.0 * single.equilibria.front().potential,
              1e-6 * set.equilibria.front().potential);
  // The next ones change one group: the lowest plus one group's second-lowest step.
  ASSERT_GE(single.equilibria.size(), 2u);
  EXPECT_NEAR(set.equilibria[1].potential,
              2.0 * single.equilibria[0].potential + single.equilibria[1].potential,
              1e-6 * set.equilibria[1].potential);
}

// The side of a round obstacle that an agent passes, and the guide that moves it round the other side.
TEST(ObstacleSides, APassIsFoundWithItsSideAndTheGuideMirrorsItOutsideTheObstacle) {
  Game game = loadScenarioFile(test::dataPath("equilibria/obstacle_side3.yaml"));
  ASSERT_FALSE(game.constraints.empty());
  // a2 alone on a straight line just right of the obstacle's center (the obstacle on its left), 1 m/s along +x.
  const int a = 2, K = game.horizon;
  const Eigen::Vector2d center(0.885, -0.935);
  std::vector<Vector> states(K + 1, game.jointInitialState());
  for (int k = 0; k <= K; ++k) {
    states[k](game.stateOffset(a)) = center.x() - 2.0 + 0.1 * k;
    states[k](game.stateOffset(a) + 1) = center.y() - 0.1;
    for (int i = 0; i < game.agentCount(); ++i)
      if (i != a) states[k](game.stateOffset(i)) = 50.0 + 10.0 * i;  // the others far away
  }
  const std::vector<ObstaclePass> passes = obstaclePasses(game, states);
  ASSERT_EQ(passes.size(), 1u);
  EXPECT_EQ(passes[0].agent, a);
  EXPECT_EQ(passes[0].side, 1);
  EXPECT_EQ(passes[0].step, 20);
  EXPECT_NEAR(passes[0].distance, 0.1, 1e-9);
  GuideOptions options;
  options.clearance = 1.5;
  options.half_width = 5;
  const GuideTargets guide = flippedPassGuide(game, states, passes[0], options);
  ASSERT_TRUE(guide.guided());
  for (int k = 0; k <= K; ++k) {
    if (std::abs(k - 20) > 5) {
      EXPECT_EQ(guide.weights[k], 0.0) << k;
      continue;
    }
    EXPECT_GT(guide.weights[k], 0.0) << k;
    const Eigen::Vector2d target = guide.targets[k].head<2>();
    // Now left of the center (the obstacle on its right), at least 1.5 radii across, at the same x.
    EXPECT_NEAR(target.y() - center.y(), 1.5 * passes[0].radius, 1e-9) << k;
    EXPECT_NEAR(target.x(), states[k](game.stateOffset(a)), 1e-12) << k;
  }
  // Farther than two radii from the center is no pass.
  for (auto& x : states) x(game.stateOffset(a) + 1) = center.y() + 2.5 * passes[0].radius;
  EXPECT_TRUE(obstaclePasses(game, states).empty());
}

// The audit's game 10 (scripts/equilibria_audit.py): a2 goes straight through the obstacle, and the lowest
// equilibrium that random restarts reach passes it on the side that neither the pairs' classes nor the perturbed
// starts reach. Flipping the best equilibrium's passes finds it: a lower certified equilibrium, a2 on the other side.
TEST(ObstacleSides, TheEnumerationFindsTheLowerEquilibriumRoundTheObstaclesOtherSide) {
  const Game game = loadScenarioFile(test::dataPath("equilibria/obstacle_side3.yaml"));
  EnumerationOptions enumeration;
  enumeration.threads = 2;
  enumeration.obstacle_sides = false;
  const EquilibriumSet without = enumerateEquilibria(game, equilibriaOptions(game), enumeration);
  enumeration.obstacle_sides = true;
  const EquilibriumSet with = enumerateEquilibria(game, equilibriaOptions(game), enumeration);
  ASSERT_FALSE(without.equilibria.empty());
  ASSERT_FALSE(with.equilibria.empty());
  expectDistinctCertified(game, with);
  const FoundEquilibrium& before = without.equilibria.front();
  const FoundEquilibrium& after = with.equilibria.front();
  EXPECT_LT(after.potential, before.potential - 1e-4 * std::abs(before.potential));
  auto sideOf = [&](const FoundEquilibrium& e) {
    for (const ObstaclePass& p : obstaclePasses(game, e.result.trajectory.x))
      if (p.agent == 2) return p.side;
    return 0;
  };
  EXPECT_NE(sideOf(before), 0);
  EXPECT_EQ(sideOf(after), -sideOf(before));
  EXPECT_EQ(after.origin.rfind("obstacle on ", 0), 0u) << after.origin;
}

TEST(EnumerateEquilibria, RejectsWhatItCannotEnumerate) {
  Game game = intersection();
  game.couplings[0].weight_first = 50.0;  // not a potential game
  EXPECT_THROW(enumerateEquilibria(game, {}, {}), std::invalid_argument);
  EnumerationOptions none;
  none.count = 0;
  EXPECT_THROW(enumerateEquilibria(intersection(), {}, none), std::invalid_argument);
}

}  // namespace
}  // namespace pilqr
