// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Solve result -> result JSON (format: docs/result-format.md).
#include <string>

#include "pilqr/game/game.hpp"
#include "pilqr/games/nash_certificate.hpp"
#include "pilqr/decomposition/decomposition_stats.hpp"
#include "pilqr/equilibria/enumerate_equilibria.hpp"
#include "pilqr/equilibria/equilibrium_selection.hpp"
#include "pilqr/solver/solver_types.hpp"

namespace pilqr {

struct ResultJsonOptions {
  std::string solver = "potential_ilqr";
  std::string equilibrium;   // iLQGames: "feedback" or "open_loop"; omitted when empty
  bool symmetrized = false;  // the game solved is the scenario with each pair's weights averaged
  std::string warm_start;    // "potential" when iLQGames started from the potential minimizer
  bool include_gains = false;
  bool include_log = true;
  // When set, a "nash" block: each agent's gap and own-cost gradient norm,
  // the max gap, and the verdict at nash_tolerance (nashVerdict).
  const NashCertificate* nash = nullptr;
  double nash_tolerance = kDefaultNashTolerance;
  // The certificate is of a feedback equilibrium (certifyFeedbackNash): the
  // block says "feedback": true and its verdict names it.
  bool nash_feedback = false;
  // When set, a "decomposition" block (docs/scaling.md).
  const DecompositionStats* decomposition = nullptr;
  // When set (`pilqr solve --equilibria`): the "equilibria", "selection" and
  // "enumeration" blocks, and the result's own "topology" (docs/result-format.md).
  const EquilibriumSet* equilibria = nullptr;
  Selection selection;
  int selected = -1;
};

std::string resultToJson(const Game& game, const SolveResult& result, const ResultJsonOptions& options = {});

// Writes through a temporary file and a rename, so a failed write never
// leaves a half-written result behind. Throws IoError (pilqr/io/io_error.hpp).
void writeFileAtomically(const std::string& path, const std::string& contents);

}  // namespace pilqr
