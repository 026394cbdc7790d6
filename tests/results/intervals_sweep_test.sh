#!/usr/bin/env bash
# The rule no reported bound may break (src/results/summary.h, BoundProblems) on a shipped
# replication sweep with few seeds: assets/sweeps/paper001-stationary.json cut to its first 2, 3
# and 5 seeds, run through the real CLI, each summary.json checked against its cells by
# check_intervals.py (adaptation-time bounds never negative among the rest).
#
# usage: intervals_sweep_test.sh ADAPTBENCH SOURCE_DIR WORK_DIR
set -euo pipefail
bin=$1
src=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
failures=0
for n in 2 3 5; do
  python3 - "$src/assets/sweeps/paper001-stationary.json" "$work/p1s-$n.json" "$n" <<'PY'
import json, sys
sweep = json.load(open(sys.argv[1]))
sweep["seeds"] = sweep["seeds"][: int(sys.argv[3])]
json.dump(sweep, open(sys.argv[2], "w"), indent=2)
PY
  start=$(date +%s)
  "$bin" run --sweep "$work/p1s-$n.json" --out "$work/p1s-$n" --jobs 2 --no-render >"$work/run-$n.log" 2>&1 ||
    { echo "FAIL: the run with $n seeds: $(tail -5 "$work/run-$n.log")" >&2; failures=$((failures + 1)); continue; }
  echo "paper001-stationary, $n seeds: $(($(date +%s) - start)) s"
  python3 "$src/tests/results/check_intervals.py" "$work/p1s-$n" || failures=$((failures + 1))
done
if [[ $failures -ne 0 ]]; then
  echo "$failures failure(s)" >&2
  exit 1
fi
echo "intervals_sweep_test: ok"
