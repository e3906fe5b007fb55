// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Potential iLQR by interaction-graph decomposition (docs/scaling.md).
//
// The potential is a sum of tracking terms and pair terms, and a pair term is
// exactly zero (with its derivatives) while the pair is farther apart than
// d_prox. Agents that never come within range of each other therefore form
// independent sub-games: the connected components of the interaction graph.
// Each is solved as its own game (subGame) by Potential iLQR, in parallel. The
// combined solution is checked by the broad phase: components whose
// solutions come within range of each other are merged and re-solved from
// the combined controls, until no pair across components is within
// d_prox + margin. At that fixed point every cross-component term is zero in
// a neighbourhood of the solution, so the joint gradient and Hessian are the
// components' ones side by side: the combined solution is a stationary point
// (local minimizer) of the joint potential, an open-loop Nash equilibrium of
// the whole game, exactly as if the joint problem had been solved there.
//
// A component's value function is dense (Riccati fill-in): its joint solve
// costs O((n S)^3 K) time per iteration and O((n S)^2 K) memory for S agents.
// Components of more than `max_component_agents` agents are therefore solved
// by Gauss-Seidel best-response sweeps over their contact clusters
// (decentralized.hpp: colouring, clusters of a few agents planning jointly,
// the exact commit check that keeps the potential from rising, the inner
// iLQR's saddle escape), and each of their agents is certified by a local
// best response (local_certificate.hpp).
#include <optional>
#include <vector>

#include "pilqr/game/game.hpp"
#include "pilqr/decomposition/decentralized.hpp"
#include "pilqr/decomposition/decomposition_stats.hpp"
#include "pilqr/solver/solver_types.hpp"

namespace pilqr {

struct DecompositionOptions {
  int threads = 0;  // <= 0: the hardware concurrency
  // solveDecomposedIfSplit leaves games of fewer agents to the joint solve:
  // it is as fast there, and their iterates stay those of Algorithm 1.
  int min_agents = 8;
  // A pair joins (or merges) components when it comes within
  // d_prox + margin_fraction * d_prox; one component only splits along pairs
  // farther than d_prox + 2 * margin_fraction * d_prox (hysteresis).
  double margin_fraction = 0.1;
  // Solve / re-check rounds before giving up on the partition and solving
  // the joint game from the combined controls (exact, just slower).
  int max_rounds = 12;
  // Joint gains (m x n per step, block diagonal, so O(N^2) memory and time
  // to fill) are assembled only up to this size in bytes (K m n 8); above it
  // SolveResult::gains stays empty. 4 MiB: about 30 unicycles at K = 50.
  double max_gains_bytes = 4.0 * 1024 * 1024;
  // Components of more agents are solved by Gauss-Seidel sweeps instead of
  // jointly (docs/scaling.md, "Large components": on the crowd the joint
  // solve is still faster than the sweeps at 100 agents, with a 92 MB
  // process; beyond, its workspace grows as S^2, about 1 GiB near 330
  // unicycles, and its time as S^3). <= 0: no cap.
  int max_component_agents = 100;
  // The sweeps' options (threads: set by the decomposition, one per
  // component solved side by side, all of them for a component solved alone).
  DecentralizedOptions gauss_seidel;
  // gauss_seidel.communication_radius 0: this many times the largest d_prox
  // (the decentralized mode's automatic radius, 3 d_prox plus a step, makes
  // every best response of a crowd plan against twice as many agents; the
  // contact re-plans and the exact commit check keep a smaller one exact).
  double gauss_seidel_radius_factor = 1.5;
  // The joint step (docs/scaling.md, "The joint step"): one iLQR over the
  // whole game, one mu and one step size for all components, its backward
  // pass block by block over the components of each iterate (every pair
  // still counted in each candidate's cost). Its iterates are the joint
  // solve's up to rounding; by default each component takes its own mu and
  // step size, which may reach another local equilibrium. Ignores
  // max_component_agents, max_rounds and threads (one solve, one thread).
  bool joint_step = false;
  // Certify every agent of a swept component by a local best response
  // (certifyNashLocally on the component) and report the largest gap.
  bool certify_gauss_seidel = true;
};

// Every number of `options` against decompositionOptionTable()
// (decomposition_option_table.hpp), and gauss_seidel's sweep options
// (decentralizedOptionProblem; their threads are the decomposition's):
// std::invalid_argument naming the first that is not acceptable ("decomposition
// option margin_fraction: expected a non-negative number, got nan"). The
// decomposed solves call it before any work.
void validateDecompositionOptions(const DecompositionOptions& options);

struct DecomposedSolution {
  SolveResult result;
  DecompositionStats stats;
  // Per Gauss-Seidel component solve (in solve order): its potential at the
  // start and after each sweep; non-increasing (decentralized.hpp).
  std::vector<std::vector<double>> sweep_potentials;
};

// The agents' components (ascending agent lists, components ordered by their
// first agent) of the interaction graph of a joint state trajectory.
// margin_fraction as in DecompositionOptions (std::invalid_argument unless >= 0).
std::vector<std::vector<int>> interactionComponents(const Game& game, const std::vector<Vector>& x,
                                                    double margin_fraction = 0.1);

// The largest group of agents the decomposed solve plans jointly at first,
// when the game is one it takes (an unconstrained potential game that splits,
// or whose one component exceeds the cap): the largest component of the
// zero-control rollout, or its first `max_component_agents` agents when it
// is swept (a sweep plans clusters of far fewer); empty otherwise. The
// scenario loader sizes its workspace guard by it.
std::vector<int> largestInitialComponent(const Game& game, int max_component_agents = DecompositionOptions{}.max_component_agents);

// Potential iLQR on a potential game without hard constraints or bounds, by
// decomposition. `initial_controls` empty: zero controls. Bad options throw
// std::invalid_argument (validateSolverOptions, validateDecompositionOptions).
DecomposedSolution solveDecomposed(const Game& game, const SolverOptions& options,
                                   const DecompositionOptions& decomposition = {},
                                   const std::vector<Vector>& initial_controls = {});

// solveGame's entry: the decomposed solve when the game is an unconstrained
// potential game of at least `min_agents` agents whose initial rollout
// already splits into more than one component, or is one component of more
// than `max_component_agents`; nullopt otherwise (the joint solve then runs as before).
std::optional<DecomposedSolution> solveDecomposedIfSplit(const Game& game, const SolverOptions& options,
                                                         const DecompositionOptions& decomposition,
                                                         const std::vector<Vector>& initial_controls);

}  // namespace pilqr
