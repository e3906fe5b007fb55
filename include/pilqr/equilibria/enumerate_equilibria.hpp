// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Many equilibria of a potential game (docs/equilibria.md). Every local
// minimizer of the potential is an open-loop Nash equilibrium (generalized,
// under bounds and hard constraints), and a descent from one start finds
// one of them. The enumeration starts from:
//   - the default start (zero controls, or the caller's): today's solve;
//   - one start per topology class of the close pairs (topology_seeds.hpp):
//     a short solve of the game with guides that put each pair on the
//     class's side, from the agents' free paths;
//   - perturbed starts: the default solution's controls plus noise;
//   - under round obstacles, the best so far with one agent round an
//     obstacle's other side (obstacle_sides.hpp);
// solves each (warm, in parallel), certifies the converged ones by each
// agent's best response, merges duplicates (potential and trajectories
// within tolerances) and returns the distinct certified ones by potential.
//
// Games the decomposed solve takes (unconstrained potential games that
// split into independent groups, decomposed_solve.hpp) are enumerated group
// by group; the groups' equilibria are combined, the lowest sums first, and
// each combination is solved warm on the whole game (which merges groups
// whose new paths meet) and certified.
#include <vector>

#include "pilqr/decomposition/decomposed_solve.hpp"
#include "pilqr/equilibria/found_equilibrium.hpp"
#include "pilqr/equilibria/topology_seeds.hpp"
#include "pilqr/solver/solver_types.hpp"

namespace pilqr {

struct EnumerationOptions {
  int count = 8;                // distinct equilibria to return, at most
  int max_topology_seeds = 64;  // topology classes seeded (every class when there are fewer)
  // Perturbed starts: a hedge for classes the topology misses (obstacles);
  // each control entry's noise has `perturbation` times the entry's RMS
  // over the default solution (at least 0.1) as its std. dev.
  int perturbed_starts = 2;
  double perturbation = 0.5;
  unsigned seed = 1;
  int threads = 0;              // <= 0: every core
  TopologyOptions topology;
  GuideOptions guide = {1.5, 1000.0, 5};
  int guide_iterations = 2;     // of each guided solve (measured: enough to set the class, docs/equilibria.md)
  // Under round obstacles: each pass of the best equilibrium so far flipped to the obstacle's other side
  // (obstacle_sides.hpp), round by round while the best potential improves.
  bool obstacle_sides = true;
  DuplicateTolerance duplicates;
  // Certify each equilibrium (each agent's best response, `pilqr verify`'s
  // verdict at this tolerance) and list only those that pass.
  bool certify = true;
  double certificate_tolerance = 1e-6;
  // Groups of more agents than this are not enumerated (their default
  // solution only): 2^pairs classes, and a joint solve per class.
  int max_group_agents = 12;
  // The decomposed solve's options (decomposition.min_agents: below it the game is one group).
  bool decompose = true;
  DecompositionOptions decomposition;
};

struct EquilibriumSet {
  // Distinct, converged (and certified, with `certify`), ascending potential;
  // at most `count`.
  std::vector<FoundEquilibrium> equilibria;
  // The default start's solve, whatever its status (the answer today's solve gives).
  SolveResult default_result;
  int requested = 0;         // the count asked for
  int starts = 0;            // solves run (each combination of groups counts one)
  int converged = 0;         // of them
  int duplicates = 0;        // converged starts that reached an equilibrium already found
  int uncertified = 0;       // distinct converged solutions whose certificate failed (left out)
  int topology_classes = 0;  // classes seeded
  int groups = 1;            // interacting groups enumerated apart
  int threads = 1;
  double solve_time_ms = 0.0;    // wall time of the starts' solves
  double certify_time_ms = 0.0;  // wall time of the certificates
};

// `initial_controls` (K joint controls, or empty: zeros) is the default
// start. A potential game only (a constrained one: its generalized
// equilibria), std::invalid_argument otherwise. The options' iteration
// observer is not called (the solves run in parallel).
EquilibriumSet enumerateEquilibria(const Game& game, const SolverOptions& options,
                                   const EnumerationOptions& enumeration = {},
                                   const std::vector<Vector>& initial_controls = {});

}  // namespace pilqr
