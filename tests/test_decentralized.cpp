// SPDX-License-Identifier: BSD-3-Clause
// Decentralized Gauss-Seidel best-response sweeps (pilqr/decomposition/decentralized.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

#include "pilqr/bench/scaling.hpp"
#include "pilqr/game/objective.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/decomposition/decentralized.hpp"
#include "pilqr/decomposition/decentralized_neighbours.hpp"
#include "pilqr/ilqr/ilqr.hpp"
#include "pilqr/solve/solve_game.hpp"
#include "field_fixture.hpp"

namespace pilqr {
namespace {

using test::coupleAllPairs;
using test::fieldUnicycle;
using test::smallCrossingField;

// Two agents passing head-on 1.6 m apart laterally (d_prox 2): each swerves its
// own way, one clear basin. (At 1.2 m apart the sweeps can end in the other
// basin, passing on the wrong sides: docs/decentralized.md.)
Game offsetPassing() {
  Game g;
  g.name = "offset_passing";
  g.horizon = 40;
  g.agents.push_back(fieldUnicycle("a", -8.0, 0.8, 0.0, 2.0, 8.0, 0.8, 2.0));
  g.agents.push_back(fieldUnicycle("b", 8.0, -0.8, M_PI, 2.0, -8.0, -0.8, 2.0));
  coupleAllPairs(g, 2.0, 100.0);
  return g;
}

SolverOptions decentralizedTolerances() {
  SolverOptions o;
  o.tolerance = 1e-7;
  o.max_iterations = 200;
  return o;
}

void expectMonotone(const Game& game, const DecentralizedOptions& d) {
  const DecentralizedResult r = solveDecentralized(game, SolverOptions{}, d);
  ASSERT_GE(r.sweeps.size(), 2u);
  ASSERT_EQ(r.result.log.size(), r.sweeps.size() + 1);
  EXPECT_TRUE(r.potential_monotone);
  double previous = r.result.log.front().cost;
  for (const auto& s : r.sweeps) {
    EXPECT_LE(s.potential, previous + 1e-10 * std::max(1.0, std::abs(previous))) << "sweep " << s.sweep;
    previous = s.potential;
  }
  // The sweeps did descend: the potential fell from the zero-control rollout's.
  EXPECT_LT(r.result.cost, 0.9 * r.result.log.front().cost);
  // The reported cost is the potential of the returned trajectory's rollout.
  Trajectory rolled;
  rolled.u = r.result.trajectory.u;
  rolled.x = rollout(game, rolled.u);
  EXPECT_NEAR(potentialCost(game, rolled), r.result.cost, 1e-9 * std::abs(r.result.cost));
}

TEST(Decentralized, PotentialNeverIncreasesOverSweeps) {
  const Game game = scalingGame(6, 30, ScalingVariant::kCircle);
  DecentralizedOptions d;
  d.max_sweeps = 25;
  expectMonotone(game, d);  // clusters in contact plan together
  d.max_cluster_size = 1;   // every agent alone
  expectMonotone(game, d);
}

TEST(Decentralized, PotentialNeverIncreasesWhenAgentsHearNoOne) {
  // A radius too small to hear anyone and no contact re-plans: best responses
  // run into agents they never heard, and the exact commit check is all that
  // keeps the potential from rising. Headings off the circle's symmetry by
  // up to 0.04 rad make that happen whatever the rounding (left symmetric,
  // which best responses rise depends on it: on the heading kernels, say).
  Game game = scalingGame(7, 40, ScalingVariant::kCircle);
  for (std::size_t i = 0; i < game.agents.size(); ++i) game.agents[i].x0(2) += 0.01 * static_cast<double>(i * 7 % 5);
  DecentralizedOptions d;
  d.max_sweeps = 15;
  d.max_cluster_size = 1;
  d.communication_radius = 0.01;
  d.max_contact_rounds = 0;
  const DecentralizedResult r = solveDecentralized(game, SolverOptions{}, d);
  EXPECT_TRUE(r.potential_monotone);
  int rejected = 0;
  double previous = r.result.log.front().cost;
  for (const auto& s : r.sweeps) {
    rejected += s.rejected;
    EXPECT_LE(s.potential, previous + 1e-10 * std::max(1.0, std::abs(previous))) << "sweep " << s.sweep;
    previous = s.potential;
  }
  EXPECT_GT(rejected, 0);
  // With contact re-plans, the agents met are heard after all and nothing need be rejected.
  d.max_contact_rounds = 3;
  const DecentralizedResult replanned = solveDecentralized(game, SolverOptions{}, d);
  EXPECT_TRUE(replanned.potential_monotone);
  int replans = 0;
  for (const auto& s : replanned.sweeps) replans += s.contact_replans;
  EXPECT_GT(replans, 0);
}

TEST(Decentralized, ThreadsGiveTheSameIterates) {
  const Game game = smallCrossingField(2, 3);
  DecentralizedOptions one;
  one.max_sweeps = 6;
  const DecentralizedResult a = solveDecentralized(game, SolverOptions{}, one);
  // 2 threads, and 0 (the hardware concurrency, as everywhere in pilqr).
  for (int threads : {2, 0}) {
    DecentralizedOptions more = one;
    more.threads = threads;
    const DecentralizedResult b = solveDecentralized(game, SolverOptions{}, more);
    ASSERT_EQ(a.sweeps.size(), b.sweeps.size());
    for (std::size_t s = 0; s < a.sweeps.size(); ++s) EXPECT_EQ(a.sweeps[s].potential, b.sweeps[s].potential);
    for (int k = 0; k < game.horizon; ++k)
      EXPECT_EQ((a.result.trajectory.u[k] - b.result.trajectory.u[k]).norm(), 0.0);
  }
}

void expectCertified(const DecentralizedOptions& d) {
  const Game game = smallCrossingField(2, 3);
  const DecentralizedResult r = solveDecentralized(game, decentralizedTolerances(), d);
  ASSERT_EQ(r.result.status, SolverStatus::kConverged);
  EXPECT_TRUE(r.potential_monotone);
  // Some agents' neighbourhoods are proper subsets of the field.
  int smallest = game.agentCount();
  for (const auto& s : r.sweeps) smallest = std::min(smallest, s.largest_neighbourhood);
  EXPECT_LT(smallest, game.agentCount());
  SolverOptions certify = decentralizedTolerances();
  certify.tolerance = 1e-9;
  const NashCertificate nash = certifyNash(game, r.result.trajectory, certify);
  EXPECT_TRUE(nash.holds(1e-4)) << "max gap " << nash.max_gap;
  EXPECT_LT(r.result.stationarity, 1e-2);
  EXPECT_TRUE(std::isfinite(r.result.cost));
}

TEST(Decentralized, FieldResultIsCertified) {
  DecentralizedOptions d;
  expectCertified(d);
  d.max_cluster_size = 1;
  expectCertified(d);
}

TEST(Decentralized, SamePotentialAsCentralizedInOneBasin) {
  const Game game = offsetPassing();
  DecentralizedOptions alone;
  alone.max_cluster_size = 1;  // each agent best-responds to the other (a pair in contact would otherwise plan jointly)
  const DecentralizedResult d = solveDecentralized(game, decentralizedTolerances(), alone);
  ASSERT_EQ(d.result.status, SolverStatus::kConverged);
  PotentialIlqr central(game, decentralizedTolerances());
  const SolveResult& c = central.solve();
  ASSERT_TRUE(c.converged());
  // The pass does interact: the proximity term is active somewhere.
  EXPECT_LT(minPairDistance(game, c.trajectory.x), 2.0);
  EXPECT_NEAR(d.result.cost, c.cost, 1e-4 * std::abs(c.cost));
  double worst = 0.0;
  for (int k = 0; k <= game.horizon; ++k)
    worst = std::max(worst, (d.result.trajectory.x[k] - c.trajectory.x[k]).lpNorm<Eigen::Infinity>());
  EXPECT_LT(worst, 0.05);
  EXPECT_GT(d.sweeps.size(), 2u);  // it took best responses back and forth to get there
}

TEST(Decentralized, ThroughSolveGame) {
  SolveRequest request;
  request.mode = SolveMode::kDecentralized;
  const GameSolution s = solveGame(offsetPassing(), request);
  EXPECT_EQ(s.solver, "decentralized");
  EXPECT_EQ(s.sweeps.size() + 1, s.result.log.size());
  EXPECT_EQ(s.result.gains.size(), static_cast<std::size_t>(s.game.horizon));
  request.solver = SolverChoice::kIlqGames;
  EXPECT_THROW(solveGame(offsetPassing(), request), std::invalid_argument);
}

void expectRejected(const DecentralizedOptions& o, const std::string& field) {
  try {
    solveDecentralized(offsetPassing(), SolverOptions{}, o);
    ADD_FAILURE() << "accepted a bad " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(Decentralized, BadOptionsNameTheField) {
  DecentralizedOptions o;
  o.communication_radius = -1.0;
  expectRejected(o, "communication_radius");
  o = {};
  o.communication_radius = NAN;
  expectRejected(o, "communication_radius");
  o = {};
  o.max_sweeps = 0;
  expectRejected(o, "max_sweeps");
  o = {};
  o.max_contact_rounds = -1;
  expectRejected(o, "max_contact_rounds");
  o = {};
  o.max_cluster_size = 0;
  expectRejected(o, "max_cluster_size");
  Game asymmetric = offsetPassing();
  asymmetric.couplings[0].weight_second = 50.0;
  EXPECT_THROW(solveDecentralized(asymmetric, SolverOptions{}), std::invalid_argument);
  Game bounded = offsetPassing();
  bounded.agents[0].u_min = (Vector(2) << -1.0, -1.0).finished();
  bounded.agents[0].u_max = (Vector(2) << 1.0, 1.0).finished();
  EXPECT_THROW(solveDecentralized(bounded, SolverOptions{}), std::invalid_argument);
}

TEST(DecentralizedNeighbours, ColouringSeparatesNeighbours) {
  const Game game = smallCrossingField(3, 3);
  const auto x = rollout(game, Trajectory::zeros(game).u);
  const auto adjacency = sweptNeighboursBruteForce(game, x, 6.0);
  // Symmetric, and exactly the pairs within the radius.
  for (const auto& c : game.couplings) {
    const bool near = sweptPairDistance(game, c, x) <= 6.0;
    const auto& list = adjacency[c.first];
    EXPECT_EQ(std::find(list.begin(), list.end(), c.second) != list.end(), near);
    const auto& back = adjacency[c.second];
    EXPECT_EQ(std::find(back.begin(), back.end(), c.first) != back.end(), near);
  }
  const auto classes = colourClasses(adjacency);
  std::vector<int> colour(game.agentCount(), -1);
  int count = 0;
  for (std::size_t c = 0; c < classes.size(); ++c)
    for (int i : classes[c]) {
      EXPECT_EQ(colour[i], -1);
      colour[i] = static_cast<int>(c);
      ++count;
    }
  EXPECT_EQ(count, game.agentCount());
  for (int i = 0; i < game.agentCount(); ++i)
    for (int j : adjacency[i]) EXPECT_NE(colour[i], colour[j]);
  EXPECT_LT(classes.size(), static_cast<std::size_t>(game.agentCount()));  // not all coupled at 6 m
}

TEST(DecentralizedNeighbours, BroadPhaseFindsTheBruteForceNeighbours) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    const int N = 6 + 9 * trial;
    Game g;
    g.horizon = 15;
    for (int i = 0; i < N; ++i) g.agents.push_back(fieldUnicycle("r" + std::to_string(i), 0, 0, 0, 0, 0, 0, 0));
    coupleAllPairs(g, 1.0 + 0.5 * (trial % 3));
    // Pairs of other reach, and some pairs not coupled at all (never neighbours).
    for (std::size_t c = 0; c < g.couplings.size(); c += 5) g.couplings[c].term = std::make_shared<pilqr::ProximityTerm>(0.5);
    if (trial % 2 == 1) g.couplings.erase(g.couplings.begin() + g.couplings.size() / 2, g.couplings.end());
    const InteractionIndex index(g);
    const auto x = test::randomWalkPaths(N, g.horizon + 1, rng, 2.0 + trial % 4);
    for (double radius : {0.01, 0.7, 2.0, 4.5, 12.0}) {
      const auto fast = sweptNeighbours(index, x, radius);
      const auto slow = sweptNeighboursBruteForce(g, x, radius);
      ASSERT_EQ(fast, slow) << "trial " << trial << " radius " << radius;
    }
    // The contact pairs (within their own d_prox) of the sweeps' clusters.
    std::vector<int> contact;
    for (std::size_t c = 0; c < g.couplings.size(); ++c)
      if (sweptPairDistance(g, g.couplings[c], x) < g.couplings[c].reach()) contact.push_back(static_cast<int>(c));
    EXPECT_EQ(contactCouplings(index, x), contact) << "trial " << trial;
  }
}

int runDecentralizedCli(const std::string& args, std::string* output = nullptr) {
  const std::string command = std::string(PILQR_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string text;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe)) text += buffer;
  const int status = pclose(pipe);
  if (output) *output = text;
  return WEXITSTATUS(status);
}

TEST(DecentralizedCli, BadFlagValuesNameTheFlag) {
  const std::string scenario = std::string(PILQR_SCENARIO_DIR) + "/intersection3.yaml";
  std::string out;
  EXPECT_EQ(runDecentralizedCli("solve " + scenario + " --mode sideways -q", &out), 2);
  EXPECT_NE(out.find("--mode"), std::string::npos) << out;
  EXPECT_EQ(runDecentralizedCli("solve " + scenario + " --mode decentralized --communication-radius -3 -q", &out), 2);
  EXPECT_NE(out.find("--communication-radius"), std::string::npos) << out;
  EXPECT_EQ(runDecentralizedCli("solve " + scenario + " --mode decentralized --max-sweeps 0 -q", &out), 2);
  EXPECT_NE(out.find("--max-sweeps"), std::string::npos) << out;
  EXPECT_EQ(runDecentralizedCli("solve " + scenario + " --mode decentralized --max-cluster-size 0 -q", &out), 2);
  EXPECT_NE(out.find("--max-cluster-size"), std::string::npos) << out;
  EXPECT_EQ(runDecentralizedCli("solve " + scenario + " --mode decentralized --sweep-threads x -q", &out), 2);
  EXPECT_NE(out.find("--sweep-threads"), std::string::npos) << out;
}

TEST(DecentralizedCli, SolvesAndReportsSweeps) {
  const std::string scenario = std::string(PILQR_SCENARIO_DIR) + "/intersection3.yaml";
  std::string out;
  const int code = runDecentralizedCli("solve " + scenario + " --mode decentralized --sweep-threads 2", &out);
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("decentralized"), std::string::npos) << out;
  EXPECT_NE(out.find("potential after each sweep:"), std::string::npos) << out;
}

}  // namespace
}  // namespace pilqr
