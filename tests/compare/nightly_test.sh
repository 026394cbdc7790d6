#!/usr/bin/env bash
# Tests ci/nightly.sh on the smoke sweep and one microbenchmark: the history entries it writes,
# the choice of the baseline (the latest complete entry), and exit 1 on a planted benchmark
# regression (the baseline's times doctored to a tenth).
#
# usage: nightly_test.sh SOURCE_DIR BUILD_DIR WORK_DIR
set -uo pipefail
src=$1
build=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
failures=0
fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}
hist=$work/history
nightly() {
  SWEEP=$src/assets/sweeps/smoke.json HISTORY=$hist BUILD_DIR=$build SKIP_BUILD=1 BENCH_MIN_TIME=0.005 \
    BENCH_FILTER='BM_SimForwardKinematics/3' "$@" bash "$src/ci/nightly.sh" >"$work/out" 2>"$work/err"
}
entries() { ls -1d "$hist"/*_*/ 2>/dev/null | sort; }

# a first nightly: no baseline
nightly env BENCH_REPS=3
code=$?
((code == 0)) || fail "first nightly exited $code: $(tail -5 "$work/err")"
first=$(entries | tail -1)
first=${first%/}
[[ -f $first/nightly.json ]] || fail "no nightly.json in $first"
[[ -f $first/results/summary.json ]] || fail "no results in $first"
[[ $(basename "$first") =~ ^[0-9]{8}T[0-9]{6}Z_[0-9a-f]{12}$ ]] || fail "entry name $(basename "$first") is not <date>_<commit>"
python3 - "$first" "$(git -C "$src" rev-parse HEAD)" <<'PY' || fail "the first entry is wrong"
import json, sys
d, commit = sys.argv[1], sys.argv[2]
n = json.load(open(d + "/nightly.json"))
assert n["commit"] == commit and n["baseline"] is None and n["regression"] is False, n
b = json.load(open(d + "/bench/sim_bench.json"))
assert b["context"]["commit"] == commit, b["context"]
assert sum(1 for x in b["benchmarks"] if x["run_type"] == "iteration") == 3
PY
grep -qF "no baseline" "$work/out" || fail "the first nightly does not say it has no baseline"

# the baseline doctored to be absurdly fast: the next nightly (8 repetitions against 3: p >= 0.012, and
# the false-discovery-rate adjustment over 3 comparisons) must find a regression;
# an incomplete entry (no nightly.json) that sorts last must not be the baseline
python3 - "$first/bench/sim_bench.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
# times of a picosecond and a rate of 1e15/s: any real run is far slower, whatever the load
for i, b in enumerate(d["benchmarks"]):
    b["real_time"] = b["cpu_time"] = 1e-3 * (1 + 0.01 * i)
    b["time_unit"] = "ns"
    if "items_per_second" in b: b["items_per_second"] = 1e15 * (1 + 0.01 * i)
json.dump(d, open(sys.argv[1], "w"))
PY
mkdir -p "$hist/29991231T000000Z_000000000000/results"
nightly env BENCH_REPS=8
code=$?
((code == 1)) || fail "the nightly after a planted regression exited $code, expected 1: $(tail -5 "$work/err")"
grep -qF "REGRESSION against $(basename "$first")" "$work/err" || fail "no REGRESSION line naming the baseline: $(tail -3 "$work/err")"
second=$(entries | grep -v 29991231 | tail -1)
second=${second%/}
[[ $second != "$first" ]] || fail "no second entry"
python3 - "$second" "$(basename "$first")" <<'PY' || fail "the second entry is wrong"
import json, sys
n = json.load(open(sys.argv[1] + "/nightly.json"))
assert n["baseline"] == sys.argv[2] and n["regression"] is True, n
assert n["bench_compare_exit"]["sim_bench"] == 1, n
c = json.load(open(sys.argv[1] + "/bench_compare_sim_bench.json"))
assert c["counts"]["regressed"] >= 1, c["counts"]
PY
[[ -f $second/compare.md ]] || fail "no compare.md in the second entry"
[[ -s $hist/page/index.html ]] || fail "no history page"
if "$build/src/app/adaptbench" report --help >/dev/null 2>&1; then
  [[ -s $second/report/index.html ]] || fail "no report in the second entry"
fi

# bad input: exit 2, no entry
nightly env SWEEP=$work/missing.json
code=$?
((code == 2)) || fail "a missing sweep exited $code, expected 2"

if ((failures)); then
  echo "$failures failure(s)" >&2
  exit 1
fi
echo "nightly: all checks passed"
