#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Every test: builds, runs the C++ suite (ctest; again with PILQR_PORTABLE_KERNELS=1), the allocation checks under
# EIGEN_RUNTIME_NO_MALLOC, the suite under sanitizers, bounded fuzzing, then
# the Python checks that recompute results independently of the C++ code and
# the tests of the pilqr Python package (build/python), the installed package
# (scripts/test-install.sh), the ROS 1 node and the browser viewer's tests in Chromium.
# Each stage ends with a line "test.sh: <stage> done in N s (total M s)" on
# stderr, so that a CI log shows where the time goes; any failing stage fails the run.
set -euo pipefail
cd "$(dirname "$0")/.."
started=$SECONDS

# stage NAME COMMAND...: runs COMMAND (set -e stops the run if it fails), then reports its time.
stage() {
  local name=$1 begin=$SECONDS
  shift
  "$@"
  echo "test.sh: $name done in $((SECONDS - begin)) s (total $((SECONDS - started)) s)" >&2
}

# Eigen allocates with malloc, which the operator-new counter in
# test_no_allocation cannot see: a second build makes Eigen assert on any
# heap allocation inside solve() (assertions on, hence no NDEBUG). Only the
# four test targets and the library are built (none of them runs the CLI), the
# library in unity batches as in scripts/sanitizers.sh.
no_malloc() {
  local tests=(test_no_allocation test_planner_no_allocation test_shipped_scenarios test_best_response)
  local group
  group=$(IFS=';'; echo "${tests[*]}")
  cmake -S . -B build-nomalloc -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O2 \
    -DPILQR_CHECK_NO_MALLOC=ON -DPILQR_BUILD_PYTHON=OFF -DPILQR_BUILD_ROS=OFF -DCMAKE_UNITY_BUILD=ON \
    "-DPILQR_TEST_GROUP=$group" >/dev/null
  cmake --build build-nomalloc -j2 --target pilqr_test_group  # the four in parallel
  for t in "${tests[@]}"; do build-nomalloc/tests/$t --gtest_brief=1; done
}

# test_batch.py runs in test-install.sh, on the installed package.
python_tests() {
  PILQR_CLI="$PWD/build/pilqr" PYTHONPATH="$PWD/build/python" /usr/bin/python3 -m pytest -q tests/python \
    --ignore=tests/python/test_batch.py
}

# ctest ARGS..., and under CI=true a skipped test (a gtest GTEST_SKIP, which ctest reports as "***Skipped") fails
# the stage: what it needs is an install step, not a reason to test less.
ctest_without_skips() {
  local log status=0
  log=$(mktemp)
  ctest "$@" | tee "$log" || status=$?
  if [ "$status" = 0 ] && [ "${CI:-}" = "true" ] && grep -q '\*\*\*Skipped' "$log"; then
    echo "test.sh: under CI=true these skipped tests are failures:" >&2
    grep '\*\*\*Skipped' "$log" >&2
    status=1
  fi
  rm -f "$log"
  return "$status"
}

# COMMAND... with PILQR_PORTABLE_KERNELS=1 in its environment (a shell function, unlike env's commands).
env_portable() { PILQR_PORTABLE_KERNELS=1 "$@"; }

stage build scripts/build.sh
stage ctest ctest_without_skips --test-dir build --output-on-failure -j2
# Again with the run-time-chosen AVX2 kernels off, so that the portable
# branches they replace stay tested on machines that have AVX2.
stage ctest-portable env_portable ctest_without_skips --test-dir build --output-on-failure -j2
stage no-malloc no_malloc
stage sanitizers scripts/sanitizers.sh
# Bounded fuzzing: 30 s per target here (scripts/fuzz.sh alone: 60 s, or FUZZ_SECONDS).
stage fuzz env FUZZ_SECONDS="${FUZZ_SECONDS:-30}" scripts/fuzz.sh
stage python python_tests
# The installed package: prefix install, downstream builds, installed Python
# package and batch studies; then the .deb packages (as root).
stage install scripts/test-install.sh --deb
# The ROS 1 node against a real master on loopback (serial, real time: ~50 s).
stage ros scripts/test-ros.sh
stage viewer scripts/test-viewer.sh
