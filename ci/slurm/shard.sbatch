#!/usr/bin/env bash
# One shard of a sweep, as one task of a Slurm job array (submitted by ci/slurm/submit.sh):
# task i of N runs `adaptbench run --shard i/N` into $ADB_OUT/shards/i. The result directory
# is on a file system every node sees; --resume keeps the cells of an earlier, interrupted try.
#
# environment (set by submit.sh): ADB_BIN (the adaptbench binary), ADB_SWEEP (the sweep file),
# ADB_OUT (the run's directory), ADB_SHARDS (N), ADB_ASSETS (optional)
#SBATCH --job-name=adb-shard
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
i=${SLURM_ARRAY_TASK_ID:?not a job array task}
jobs=${SLURM_CPUS_PER_TASK:-1}
mkdir -p "$ADB_OUT/shards"
echo "shard $i/$ADB_SHARDS of $ADB_SWEEP on $(hostname) with $jobs thread(s)"
# exit 1 (some cell failed) is recorded in the cells; the merge job reports it
set +e
"$ADB_BIN" run --sweep "$ADB_SWEEP" --out "$ADB_OUT/shards/$i" --shard "$i/$ADB_SHARDS" \
  --jobs "$jobs" --resume --no-render
code=$?
set -e
echo "shard $i/$ADB_SHARDS: exit $code"
exit "$code"
