// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Linear least squares with some unknowns free and the others nonnegative,
//   min_x || A x - b ||  subject to x_j >= 0 for j >= free_count,
// by Lawson and Hanson's active-set method (the free unknowns always in the
// passive set). The inverse-KKT start's unknowns: parameter steps (free) and
// the multipliers of inequality constraints (nonnegative). Each subproblem
// is the minimum-norm solution of a truncated SVD (singular values below
// rcond of the largest left out), so directions that A does not determine
// stay at zero, as in the unconstrained start.
#include "pilqr/core/types.hpp"

namespace pilqr {

struct PartlyNonnegativeSolution {
  Vector x;
  int rank = 0;        // of the final passive columns
  int passive = 0;     // nonnegative unknowns in the passive set (free to move off zero)
  int iterations = 0;  // subproblems solved
  bool converged = false;  // the dual conditions hold (false: the iteration cap was reached)
};

PartlyNonnegativeSolution partlyNonnegativeLeastSquares(const Matrix& A, const Vector& b, int free_count,
                                                        double rcond = 1e-9);

}  // namespace pilqr
