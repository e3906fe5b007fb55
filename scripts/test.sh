#!/usr/bin/env bash
# Every test: builds, runs the C++ suite (ctest), the allocation checks under
# EIGEN_RUNTIME_NO_MALLOC, the suite under sanitizers, bounded fuzzing, then
# the Python checks that recompute results independently of the C++ code and
# the tests of the pilqr Python package (build/python), the installed package
# (scripts/test-install.sh), the ROS 1 node and the browser viewer's tests in Chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
ctest --test-dir build --output-on-failure -j2

# Eigen allocates with malloc, which the operator-new counter in
# test_no_allocation cannot see: a second build makes Eigen assert on any
# heap allocation inside solve() (assertions on, hence no NDEBUG).
cmake -S . -B build-nomalloc -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O2 \
  -DPILQR_CHECK_NO_MALLOC=ON >/dev/null
no_malloc_tests=(test_no_allocation test_planner_no_allocation test_shipped_scenarios test_best_response)
cmake --build build-nomalloc -j2 --target "${no_malloc_tests[@]}"
for t in "${no_malloc_tests[@]}"; do build-nomalloc/tests/$t --gtest_brief=1; done

scripts/sanitizers.sh
# Bounded fuzzing: 30 s per target here (scripts/fuzz.sh alone: 60 s, or FUZZ_SECONDS).
FUZZ_SECONDS=${FUZZ_SECONDS:-30} scripts/fuzz.sh

# test_batch.py runs in test-install.sh, on the installed package.
PILQR_CLI="$PWD/build/pilqr" PYTHONPATH="$PWD/build/python" /usr/bin/python3 -m pytest -q tests/python \
  --ignore=tests/python/test_batch.py

# The installed package: prefix install, downstream builds, installed Python
# package and batch studies; then the .deb packages (as root).
scripts/test-install.sh --deb

# The ROS 1 node against a real master on loopback (serial, real time: ~50 s).
scripts/test-ros.sh
scripts/test-viewer.sh
