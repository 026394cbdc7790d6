#!/usr/bin/env bash
# The README's main job: installs what is missing, builds the release preset, runs the default
# sweep (assets/sweeps/default.json) into out/default, writes its HTML report into
# out/default/report and prints where both are.
# Extra arguments go to `adaptbench run` (e.g. --jobs 1). A second run keeps the finished
# cells of the first (--resume, said in its output); --overwrite starts afresh.
set -euo pipefail
cd "$(dirname "$0")/.."
ci/setup.sh
ci/build.sh release
out=${ADB_OUT:-out/default}
mkdir -p "$(dirname "$out")"
# a sweep with failed cells (exit 1) still gets its report, which lists them
rc=0
mode=(--resume)
for a in "$@"; do if [[ $a == --overwrite || $a == --resume ]]; then mode=(); fi; done
build/release/src/app/adaptbench run --sweep assets/sweeps/default.json --out "$out" "${mode[@]}" "$@" || rc=$?
if ((rc > 1)); then exit "$rc"; fi
build/release/src/app/adaptbench report "$out" --out "$out/report"
echo "main job done: per-cell results in $out/cells/, aggregates in $out/summary.json,"
echo "report in $out/report/index.html (open it in a browser; it needs no network)"
exit "$rc"
