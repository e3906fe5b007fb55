#pragma once
// Measures how a trajectory meets a game's bounds and hard constraints
// (ConstraintReport, solver_types.hpp): controls at k = 0..K-1, states and
// hard constraints at the knots k = 1..K, violations in the constraint's own
// units. Shared by the constrained solver, the certificate and the CLI.
#include "pilqr/constraints/constraint_set.hpp"
#include "pilqr/solvers/solver_types.hpp"

namespace pilqr {

// Shapes `report` for the game (the five by_type keys, the multipliers'
// layout multipliers[c][k - 1][j], all zero) so that measuring into it later
// does not allocate.
void shapeConstraintReport(const Game& game, const ConstraintSet& set, ConstraintReport& report);

// Fills present, max_violation, by_type and worst (not tolerance, multipliers
// or outer_iterations). No allocation once `report` is shaped.
void measureConstraints(const Game& game, const ConstraintSet& set, const Trajectory& trajectory,
                        ConstraintReport& report);

// Convenience: a shaped and measured report, with `tolerance` set.
ConstraintReport measureConstraints(const Game& game, const Trajectory& trajectory, double tolerance = 1e-4);

}  // namespace pilqr
