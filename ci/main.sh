#!/usr/bin/env bash
# The README's main job: installs what is missing, builds the release preset, runs the default
# sweep (assets/sweeps/default.json) into out/default and prints where the results are.
# Extra arguments go to `adaptbench run` (e.g. --jobs 1, --resume).
set -euo pipefail
cd "$(dirname "$0")/.."
ci/setup.sh
ci/build.sh release
out=${ADB_OUT:-out/default}
mkdir -p "$(dirname "$out")"
build/release/src/app/adaptbench run --sweep assets/sweeps/default.json --out "$out" "$@"
echo "main job done: per-cell results in $out/cells/, aggregates in $out/summary.json"
