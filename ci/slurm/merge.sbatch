#!/usr/bin/env bash
# The job that runs after every shard of the array (submitted by ci/slurm/submit.sh with
# --dependency=afterany on the array): merges the shards into $ADB_OUT/results, compares them
# with a baseline result directory when one is given (exit 1 on a regression) and writes the
# report when the adaptbench binary has the report command.
#
# environment: ADB_BIN, ADB_OUT, ADB_SHARDS, ADB_BASELINE (optional result directory)
#SBATCH --job-name=adb-merge
#SBATCH --output=%x-%j.out
set -euo pipefail
shards=()
for ((i = 0; i < ADB_SHARDS; i++)); do
  shards+=("$ADB_OUT/shards/$i")
done
# a shard that did not finish leaves cells missing: merge refuses with exit 2
"$ADB_BIN" merge "${shards[@]}" --out "$ADB_OUT/results"
code=0
if [[ -n ${ADB_BASELINE:-} ]]; then
  set +e
  "$ADB_BIN" compare "$ADB_BASELINE" "$ADB_OUT/results" --format markdown --out "$ADB_OUT/compare.md"
  code=$?
  set -e
  if ((code > 1)); then exit "$code"; fi
fi
if "$ADB_BIN" report --help >/dev/null 2>&1; then
  report_args=("$ADB_OUT/results" --out "$ADB_OUT/report")
  if [[ -n ${ADB_BASELINE:-} ]]; then report_args+=(--baseline "$ADB_BASELINE"); fi
  "$ADB_BIN" report "${report_args[@]}"
fi
exit "$code"
