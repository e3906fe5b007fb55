#include "pilqr/bench/certified_time.hpp"

#include "pilqr/solvers/best_response.hpp"

namespace pilqr {
namespace {

bool sameControls(const Trajectory& a, const Trajectory& b) {
  for (size_t k = 0; k < a.u.size(); ++k)
    if (a.u[k] != b.u[k]) return false;
  return true;
}

}  // namespace

CertifiedTimes certifiedTimes(const IterateRecorder& recorder, const GapFunction& gap) {
  CertifiedTimes out;
  const int n = recorder.size();
  std::array<int, kMatchedGaps.size()> earliest;
  std::array<bool, kMatchedGaps.size()> holding;
  earliest.fill(n);
  holding.fill(true);
  double g = 0.0;
  for (int i = n - 1; i >= 0 && holding[0]; --i) {
    if (i == n - 1 || !sameControls(recorder.iterate(i), recorder.iterate(i + 1))) {
      g = gap(recorder.iterate(i));
      ++out.certified;
    }
    if (i == n - 1) out.final_gap = g;
    for (size_t t = 0; t < kMatchedGaps.size(); ++t) {
      holding[t] = holding[t] && g <= kMatchedGaps[t];  // false for NaN
      if (holding[t]) earliest[t] = i;
    }
  }
  for (size_t t = 0; t < kMatchedGaps.size(); ++t)
    if (earliest[t] < n) out.time_to_gap_ms[t] = recorder.timeMs(earliest[t]);
  return out;
}

GapFunction openLoopGap(const Game& game) {
  SolverOptions certify;
  certify.tolerance = 1e-10;  // the gap cannot be resolved below the best response's tolerance
  return [&game, certify](const Trajectory& t) { return certifyNash(game, t, certify).max_gap; };
}

}  // namespace pilqr
