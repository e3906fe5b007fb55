#!/usr/bin/env bash
# The main job: build, then solve the paper's three-car intersection.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
mkdir -p out
build/pilqr solve scenarios/intersection3.yaml -o out/intersection3.json
echo "result: out/intersection3.json"
