#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Configures and builds pilqr (Release) into build/; the CLI lands at build/pilqr.
# With arguments, builds only those targets (scripts/run.sh: the CLI and the
# Python module); without, everything (tests too).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
# The library in unity batches and twelve test files per test binary (CMakeLists.txt, tests/CMakeLists.txt): a clean
# build compiles shared template code once per batch instead of once per file.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 -DPILQR_UNITY_LIBRARY=ON \
  -DPILQR_TESTS_PER_BINARY=12 >/dev/null
if [ "$#" -gt 0 ]; then
  targets=()
  for target in "$@"; do targets+=(--target "$target"); done
  cmake --build build -j2 "${targets[@]}"
else
  cmake --build build -j2
fi
