#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The C++ suite under AddressSanitizer + UndefinedBehaviorSanitizer, and the
# multithreaded Monte Carlo runner's, the decomposition pool's and the decomposed planner's tests under ThreadSanitizer. Any report
# fails the run. Called by scripts/test.sh (dependencies already installed).
set -euo pipefail
cd "$(dirname "$0")/.."

# -O1 -g1: line tables are all a report needs, and the build takes ~11 min
# instead of ~18 at RelWithDebInfo's -O2 -g on 2 cores (same suite, same result).
# Tests only: no Python module, ROS node or benchmark programs; the library and
# the CLI in unity batches (CMakeLists.txt says what that asks of sources).
# The test binaries themselves at -O0: their code is set-up and assertions, the
# solving is the library's; that takes about a quarter off their compile time.
# Twelve test files per binary, each binary one unity source (tests/CMakeLists.txt):
# the files share their Eigen, GoogleTest and pilqr template code, and the build
# takes about a third less.
flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
       -DPILQR_BUILD_PYTHON=OFF -DPILQR_BUILD_ROS=OFF -DPILQR_BUILD_BENCHMARKS=OFF -DCMAKE_UNITY_BUILD=ON
       -DPILQR_TEST_CXX_FLAGS=-O0)
cmake -S . -B build-asan "${flags[@]}" -DPILQR_SANITIZE=address,undefined -DPILQR_TESTS_PER_BINARY=12 >/dev/null
cmake --build build-asan -j2
# Each test binary runs whole, two at a time: one process per test (ctest) would
# start a 170 MB instrumented binary some 800 times, about a third of the run.
# A failing binary's output is printed, and the run fails.
run_whole() {
  local log status=0
  log=$(mktemp)
  "$1" --gtest_brief=1 >"$log" 2>&1 || status=$?
  if [ "$status" = 0 ]; then echo "sanitizers: $(basename "$1") passed"; else cat "$log"; echo "sanitizers: $(basename "$1") FAILED"; fi
  rm -f "$log"
  return "$status"
}
export -f run_whole
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
find build-asan/tests -maxdepth 1 -type f -executable -name 'test_*' | sort | xargs -P2 -n1 bash -c 'run_whole "$0"'
unset ASAN_OPTIONS UBSAN_OPTIONS

# The same -O1 -g1; the two TSan tests run no CLI test, so the CLI is not built.
cmake -S . -B build-tsan "${flags[@]}" -DPILQR_SANITIZE=thread -DPILQR_TESTS_BUILD_CLI=OFF \
  "-DPILQR_TEST_GROUP=test_bench;test_decomposition;test_decomposed_planner" >/dev/null
cmake --build build-tsan -j2 --target pilqr_test_group  # both tests, in parallel
TSAN_OPTIONS=halt_on_error=1 build-tsan/tests/test_bench --gtest_brief=1
# The decomposition's thread pool: component solves on two threads (bounded: two small games).
TSAN_OPTIONS=halt_on_error=1 build-tsan/tests/test_decomposition --gtest_brief=1 \
  --gtest_filter='ParallelFor.*:Decomposition.EqualsTheJointSolveWhenComponentsStayApart'
# The decomposed receding-horizon replan: its component solves on two threads.
TSAN_OPTIONS=halt_on_error=1 build-tsan/tests/test_decomposed_planner --gtest_brief=1 \
  --gtest_filter='DecomposedPlanner.EqualsTheJointPlannerWhileGroupsStayApart:DecomposedPlanner.MergesWhenGroupsMeetAndStaysAnEquilibrium'
