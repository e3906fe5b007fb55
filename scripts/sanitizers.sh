#!/usr/bin/env bash
# The C++ suite under AddressSanitizer + UndefinedBehaviorSanitizer, and the
# multithreaded Monte Carlo runner's and the decomposition pool's tests under ThreadSanitizer. Any report
# fails the run. Called by scripts/test.sh (dependencies already installed).
set -euo pipefail
cd "$(dirname "$0")/.."

# -O1 -g1: line tables are all a report needs, and the build takes ~11 min
# instead of ~18 at RelWithDebInfo's -O2 -g on 2 cores (same suite, same result).
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
  -DPILQR_SANITIZE=address,undefined -DPILQR_BUILD_PYTHON=OFF -DPILQR_BUILD_ROS=OFF >/dev/null
cmake --build build-asan -j2
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j2

cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPILQR_SANITIZE=thread \
  -DPILQR_BUILD_PYTHON=OFF >/dev/null
cmake --build build-tsan -j2 --target test_bench test_decomposition
TSAN_OPTIONS=halt_on_error=1 build-tsan/tests/test_bench --gtest_brief=1
# The decomposition's thread pool: component solves on two threads (bounded: two small games).
TSAN_OPTIONS=halt_on_error=1 build-tsan/tests/test_decomposition --gtest_brief=1 \
  --gtest_filter='ParallelFor.*:Decomposition.EqualsTheJointSolveWhenComponentsStayApart'
