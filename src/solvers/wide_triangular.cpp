#include "pilqr/solvers/wide_triangular.hpp"

#include "pilqr/solvers/wide_gram.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define PILQR_WIDE_TRIANGULAR 1
#endif

namespace pilqr::detail {

#ifdef PILQR_WIDE_TRIANGULAR

namespace {

// x_i = (x_i - sum_{p < i} L_ip x_p) / L_ii, the sum taken from p = 0 up.
template <int N>
__attribute__((target("avx2"))) std::ptrdiff_t lowerAvx2(const double* L, const double* inverse_diagonal, double* X,
                                                         std::ptrdiff_t rows, std::ptrdiff_t ld) {
  const std::ptrdiff_t blocks = rows / 4 * 4;
  for (std::ptrdiff_t r = 0; r < blocks; r += 4) {
    __m256d x[N];
    for (int i = 0; i < N; ++i) {
      x[i] = _mm256_loadu_pd(X + i * ld + r);
      for (int p = 0; p < i; ++p) x[i] = _mm256_sub_pd(x[i], _mm256_mul_pd(_mm256_broadcast_sd(L + i + p * N), x[p]));
      x[i] = _mm256_mul_pd(x[i], _mm256_broadcast_sd(inverse_diagonal + i));
      _mm256_storeu_pd(X + i * ld + r, x[i]);
    }
  }
  return blocks;
}

// x_i = (x_i - sum_{p > i} L_pi x_p) / L_ii, from i = N - 1 down, the sum from p = i + 1 up.
template <int N>
__attribute__((target("avx2"))) std::ptrdiff_t upperAvx2(const double* L, const double* inverse_diagonal, double* X,
                                                         std::ptrdiff_t rows, std::ptrdiff_t ld) {
  const std::ptrdiff_t blocks = rows / 4 * 4;
  for (std::ptrdiff_t r = 0; r < blocks; r += 4) {
    __m256d x[N];
    for (int i = N - 1; i >= 0; --i) {
      x[i] = _mm256_loadu_pd(X + i * ld + r);
      for (int p = i + 1; p < N; ++p)
        x[i] = _mm256_sub_pd(x[i], _mm256_mul_pd(_mm256_broadcast_sd(L + p + i * N), x[p]));
      x[i] = _mm256_mul_pd(x[i], _mm256_broadcast_sd(inverse_diagonal + i));
      _mm256_storeu_pd(X + i * ld + r, x[i]);
    }
  }
  return blocks;
}

}  // namespace

bool wideTriangularAvailable() {
  static const bool available = wideGramAvailable();
  return available;
}

template <int N>
std::ptrdiff_t solveLowerOnRowsWide(const double* L, const double* inverse_diagonal, double* X, std::ptrdiff_t rows,
                                    std::ptrdiff_t ld) {
  return lowerAvx2<N>(L, inverse_diagonal, X, rows, ld);
}
template <int N>
std::ptrdiff_t solveUpperOnRowsWide(const double* L, const double* inverse_diagonal, double* X, std::ptrdiff_t rows,
                                    std::ptrdiff_t ld) {
  return upperAvx2<N>(L, inverse_diagonal, X, rows, ld);
}

#else

bool wideTriangularAvailable() { return false; }

template <int N>
std::ptrdiff_t solveLowerOnRowsWide(const double*, const double*, double*, std::ptrdiff_t, std::ptrdiff_t) {
  return 0;
}
template <int N>
std::ptrdiff_t solveUpperOnRowsWide(const double*, const double*, double*, std::ptrdiff_t, std::ptrdiff_t) {
  return 0;
}

#endif
#undef PILQR_WIDE_TRIANGULAR  // unity builds: the next source of the batch starts clean

#define PILQR_INSTANTIATE(N)                                                                                   \
  template std::ptrdiff_t solveLowerOnRowsWide<N>(const double*, const double*, double*, std::ptrdiff_t,     \
                                                  std::ptrdiff_t);                                           \
  template std::ptrdiff_t solveUpperOnRowsWide<N>(const double*, const double*, double*, std::ptrdiff_t,     \
                                                  std::ptrdiff_t);
PILQR_INSTANTIATE(1)
PILQR_INSTANTIATE(2)
PILQR_INSTANTIATE(3)
PILQR_INSTANTIATE(4)
PILQR_INSTANTIATE(5)
PILQR_INSTANTIATE(6)
PILQR_INSTANTIATE(7)
PILQR_INSTANTIATE(8)
PILQR_INSTANTIATE(9)
PILQR_INSTANTIATE(10)
PILQR_INSTANTIATE(11)
PILQR_INSTANTIATE(12)
#undef PILQR_INSTANTIATE

}  // namespace pilqr::detail
