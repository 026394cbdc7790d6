#!/usr/bin/env bash
# Tests app/history_command.cc through the real CLI on a synthetic history (make_history.py: a
# 50 % nmse regression and doubled benchmark times from the fifth of eight nightlies): the
# regressions found at that step and nowhere else, the change points, the skipped unfinished
# entry, and bad input. Leaves WORK_DIR/page/index.html for the browser test.
#
# usage: history_cli_test.sh ADAPTBENCH SOURCE_DIR WORK_DIR
set -uo pipefail
bin=$1
src=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
failures=0
fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}
python3 "$src/tests/compare/make_history.py" "$work/history" || fail "make_history.py failed"
"$bin" history "$work/history" --out "$work/page" >"$work/stdout" 2>"$work/stderr" ||
  fail "history exited $?: $(cat "$work/stderr")"
grep -qF "history: 8 nightlies" "$work/stdout" || fail "not 8 nightlies: $(cat "$work/stdout")"
grep -qF "skipped: 20991231T000000Z_ffffffffffff (no nightly.json)" "$work/stdout" || fail "the unfinished entry is not reported"
[[ -s $work/page/index.html ]] || fail "no index.html"
python3 - "$work/page/history.json" <<'PY' || fail "history.json is wrong"
import json, sys
m = json.load(open(sys.argv[1]))
assert len(m["entries"]) == 8, len(m["entries"])
flagged = {}
for s in m["series"]:
    for i, p in enumerate(s["points"]):
        if p["verdict"] in ("regressed", "improved"):
            flagged[(s["item"], s["quantity"], i)] = p["verdict"]
expected = {("arm3 lwpr sudden_1kg 0", "nmse", 4): "regressed",
            ("BM_Slow", "real_time", 4): "regressed", ("BM_Slow", "cpu_time", 4): "regressed",
            ("BM_Slow", "items_per_second", 4): "regressed"}
assert flagged == expected, flagged
cps = {(s["item"], s["quantity"]): [c["index"] for c in s["change_points"]] for s in m["series"] if s["change_points"]}
assert cps == {k[:2]: [4] for k in expected}, cps
first = m["series"][0]["points"][0]
assert first["verdict"] == "insufficient data", first
PY
grep -qF "20260105T030000Z_050505050505" "$work/page/index.html" || fail "the page does not list the nightlies"
# the page describes the test that runs: paired t on per-seed log ratios, U test otherwise
grep -qF "paired Student t test of the per-seed log ratios" "$work/page/index.html" ||
  fail "the page does not name the paired t test"
grep -qF "1 distinct seed" "$work/page/index.html" || fail "the page does not say how copies of seeds are decided"
"$bin" history --help | grep -qF "paired t test of the per-seed log ratios" || fail "history --help does not name the paired test"
grep -qF '"commit":"0505050' "$work/page/index.html" || fail "the charts' data lack the commit"

# bad input
"$bin" history "$work/nowhere" --out "$work/never" >/dev/null 2>"$work/stderr"
[[ $? -eq 2 ]] || fail "a missing history directory did not exit 2"
grep -qF "no such history directory" "$work/stderr" || fail "missing directory message: $(cat "$work/stderr")"
"$bin" history "$work/history" >/dev/null 2>"$work/stderr"
[[ $? -eq 2 ]] || fail "a missing --out did not exit 2"
cp -r "$work/history" "$work/broken"
echo '{"commit": 5}' >"$work/broken/20260103T030000Z_030303030303/nightly.json"
"$bin" history "$work/broken" --out "$work/never" >/dev/null 2>"$work/stderr"
[[ $? -eq 2 ]] || fail "a malformed nightly.json did not exit 2"
grep -qF "20260103T030000Z_030303030303/nightly.json: commit: missing or not a string" "$work/stderr" ||
  fail "malformed nightly.json message: $(cat "$work/stderr")"
[[ -e $work/never ]] && fail "bad input wrote $work/never"

if ((failures)); then
  echo "$failures failure(s)" >&2
  exit 1
fi
echo "history CLI: all checks passed"
