#pragma once
// The small Cholesky factor's triangular solves on the rows of X
// (small_cholesky::solveLowerOnRows / solveUpperOnRows), four rows at a
// time with AVX2, chosen at run time like the rank updates of wide_gram.hpp.
// Each four-row block keeps its N columns in registers through the whole
// substitution; every entry sees the scalar loops' operations in their order
// and, without FMA, their rounding: the same bits.
#include <cstddef>

namespace pilqr::detail {

// True when this CPU runs the solves below (the CPU test and the
// PILQR_PORTABLE_KERNELS switch of wideGramAvailable()).
bool wideTriangularAvailable();

// For N = 1..12: rows 0 .. rows - rows % 4 - 1 of X (column-major, leading
// dimension ld) solved as small_cholesky's loops solve them; returns the
// first row left to the caller. Only where wideTriangularAvailable().
template <int N>
std::ptrdiff_t solveLowerOnRowsWide(const double* L, const double* inverse_diagonal, double* X, std::ptrdiff_t rows,
                                    std::ptrdiff_t ld);
template <int N>
std::ptrdiff_t solveUpperOnRowsWide(const double* L, const double* inverse_diagonal, double* X, std::ptrdiff_t rows,
                                    std::ptrdiff_t ld);

}  // namespace pilqr::detail
