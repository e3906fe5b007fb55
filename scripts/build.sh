#!/usr/bin/env bash
# Configures and builds pilqr (Release) into build/; the CLI lands at build/pilqr.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
cmake --build build -j2
