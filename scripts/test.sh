#!/usr/bin/env bash
# Every test: builds, runs the C++ suite (ctest), then the Python checks that
# recompute results independently of the C++ code.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
ctest --test-dir build --output-on-failure -j2
PILQR_CLI="$PWD/build/pilqr" /usr/bin/python3 -m pytest -q tests/python
