#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The benchmark report (docs/benchmarks.md): one run of the headline benchmarks into docs/benchmarks/report.json,
# then the doc's tables regenerated from it. A few minutes on 2 cores; --quick runs a few instances for tests
# (into out/bench-report/, the doc untouched). Needs build/pilqr, build/pilqr_solve_instances and valgrind
# (callgrind_annotate for the CommonRoad section's instruction counts).
#   scripts/bench-report.sh [--quick] [-o REPORT.json] [--doc DOC.md] [--build DIR]
#   scripts/bench-report.sh render REPORT.json DOC.md [--check]    (tables only; --check: compare)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "render" ]; then
  exec /usr/bin/python3 scripts/bench_report.py "$@"
fi
exec /usr/bin/python3 scripts/bench_report.py run "$@"
