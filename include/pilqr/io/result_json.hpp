#pragma once
// Solve result -> result JSON (format: docs/result-format.md).
#include <string>

#include "pilqr/game.hpp"
#include "pilqr/solvers/solver_types.hpp"

namespace pilqr {

struct ResultJsonOptions {
  std::string solver = "potential_ilqr";
  bool include_gains = false;
  bool include_log = true;
};

std::string resultToJson(const Game& game, const SolveResult& result, const ResultJsonOptions& options = {});

// Writes through a temporary file and a rename, so a failed write never
// leaves a half-written result behind. Throws std::runtime_error.
void writeFileAtomically(const std::string& path, const std::string& contents);

}  // namespace pilqr
