// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Every number of DecompositionOptions, listed once with the smallest value it
// accepts (the idea of solver_option_table.hpp for SolverOptions): the
// decomposed solve checks them all before any work, so a NaN or negative
// margin is an error at once instead of a wrong partition that reads as
// converged.
#include <string>
#include <variant>
#include <vector>

#include "pilqr/decomposition/decomposed_solve.hpp"

namespace pilqr {

struct DecompositionOptionSpec {
  const char* name;  // the member's name
  // The smallest accepted value, and whether it is itself excluded.
  double minimum;
  bool minimum_excluded;
  bool infinity_accepted;  // max_gains_bytes = inf: no limit
  std::variant<int DecompositionOptions::*, double DecompositionOptions::*> member;
};

// validateDecompositionOptions (decomposed_solve.hpp) checks every entry.
const std::vector<DecompositionOptionSpec>& decompositionOptionTable();

}  // namespace pilqr
