#!/usr/bin/env bash
# Result integrity through the real CLI: what merge, report, compare and run --resume refuse or
# set aside (shards of different configurations, missing shards, an output that holds results,
# a summary that disagrees with its cells, edited cells, metrics on one side only, a result
# directory's own files as output, foreign files in cells/), a second SIGINT, and a report that
# is always one report.
#
# usage: integrity_cli_test.sh ADAPTBENCH SOURCE_DIR WORK_DIR
set -uo pipefail

bin=$1
src=$2
work=$3
sweeps=$src/tests/testdata/sweeps
rm -rf "$work"
mkdir -p "$work"
source "$src/tests/cli_lib.sh"

# stdout_has PATTERN: the last command's stdout contains PATTERN
stdout_has() {
  grep -qF -- "$1" "$work/stdout" || fail "stdout lacks '$1': $(cat "$work/stdout")"
}

# a tiny sweep (6 cells), its three shards, and shard 2 of the same sweep with 3 iterations
tiny=$sweeps/tiny.json
sed 's/"iterations": 2/"iterations": 3/' "$tiny" >"$work/tiny3.json"
expect 0 "" "$bin" run --sweep "$tiny" --out "$work/full" --jobs 2
for i in 0 1 2; do
  expect 0 "" "$bin" run --sweep "$tiny" --out "$work/s$i" --shard "$i/3" --jobs 1
done
expect 0 "" "$bin" run --sweep "$work/tiny3.json" --out "$work/s2_it3" --shard 2/3 --jobs 1
expect 0 "" "$bin" merge "$work/s0" "$work/s1" "$work/s2" --out "$work/merged"
cmp -s "$work/merged/summary.json" "$work/full/summary.json" || fail "the merge of 3 shards differs from the full run"

# --- 1. shards of different configurations: refused, naming the field; nothing written
expect 2 "/config/episode/iterations: is 2 here and 3 in $work/s2_it3/cells/" \
  "$bin" merge "$work/s0" "$work/s1" "$work/s2_it3" --out "$work/mixed"
grep -qF "the inputs ran different configurations" "$work/stderr" || fail "merge of mixed configurations: $(cat "$work/stderr")"
[[ -e $work/mixed ]] && fail "a refused merge created its output"

# --- 2. a missing shard: refused naming it; --partial keeps the whole grid, the rest not run
expect 2 "/shard: the inputs are 2 of the 3 shards of sweep" "$bin" merge "$work/s0" "$work/s1" --out "$work/two"
grep -qF "shard 2/3 missing" "$work/stderr" || fail "the missing shard is not named: $(cat "$work/stderr")"
[[ -e $work/two ]] && fail "a refused merge created its output"
expect 0 "" "$bin" merge "$work/s0" "$work/s1" --out "$work/two" --partial
stdout_has "partial: shards 2 missing; 2 cells listed as not run"
python3 - "$work/two/sweep.json" "$work/full/sweep.json" <<'PY' || fail "--partial does not keep the whole grid"
import json, sys
two, full = (json.load(open(p)) for p in sys.argv[1:])
assert sorted(g["id"] for g in two["grid"]) == sorted(g["id"] for g in full["grid"]), two["grid"]
assert sorted(two["cells"]) == sorted(full["cells"]), two["cells"]
missing = {g["id"] for g in full["grid"] if g["index"] % 3 == 2}
assert set(two["not_run"]) == missing, (two["not_run"], missing)
PY
expect 0 "" "$bin" report "$work/two" --out "$work/two_report"

# --- 3. merge into a directory that holds results: refused; --overwrite replaces them whole
cp -r "$work/s2_it3" "$work/occupied"
expect 2 "holds results (2 cell files)" "$bin" merge "$work/s0" "$work/s1" "$work/s2" --out "$work/occupied"
cmp -s "$work/occupied/summary.json" "$work/s2_it3/summary.json" || fail "a refused merge changed its output"
expect 2 "is one of the inputs" "$bin" merge "$work/s0" "$work/s1" --out "$work/s1" --overwrite
expect 0 "" "$bin" merge "$work/s0" "$work/s1" "$work/s2" --out "$work/occupied" --overwrite
[[ $(ls "$work/occupied/cells"/*.json | wc -l) -eq 6 && $(ls "$work/occupied/cells"/*.series | wc -l) -eq 6 ]] ||
  fail "--overwrite left old cells: $(ls "$work/occupied/cells")"
cmp -s "$work/occupied/summary.json" "$work/full/summary.json" || fail "merge --overwrite: another summary"

# --- 4. report and compare take every number from the cells
cp -r "$work/full" "$work/edited_mean"
python3 - "$work/edited_mean/summary.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
g = next(g for g in d["groups"] if g["method"] == "lwpr")
m = sorted(k for k, v in g["metrics"].items() if v["mean"] is not None)[0]
g["metrics"][m]["mean"] = g["metrics"][m]["mean"] * 0.5 + 1.0
json.dump(d, open(sys.argv[1], "w"), indent=1)
PY
expect 2 "summary.json: /groups/arm3 lwpr static_1kg 0/metrics/" "$bin" report "$work/edited_mean" --out "$work/r_edited"
grep -qF "disagrees with the cells" "$work/stderr" || fail "report of an edited mean: $(cat "$work/stderr")"
[[ -e $work/r_edited ]] && fail "a refused report wrote its directory"
expect 2 "disagrees with the cells" "$bin" compare "$work/full" "$work/edited_mean"
expect 0 "" "$bin" report "$work/edited_mean" --out "$work/r_edited" --allow-invalid
stdout_has "disagrees with the cells"
# a summary copied from another run
cp -r "$work/full" "$work/copied"
cp "$work/s0/summary.json" "$work/copied/summary.json"
expect 2 "disagrees with the cells" "$bin" report "$work/copied" --out "$work/r_copied"
# a cell deleted, sweep.json edited to match
cp -r "$work/full" "$work/deleted"
victim=$(ls "$work/deleted/cells" | head -1)
rm "$work/deleted/cells/$victim"
python3 - "$work/deleted/sweep.json" "${victim%.json}" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["cells"].remove(sys.argv[2])
d["grid"] = [g for g in d["grid"] if g["id"] != sys.argv[2]]
json.dump(d, open(sys.argv[1], "w"), indent=1)
PY
expect 2 "summary.json: /counts" "$bin" report "$work/deleted" --out "$work/r_deleted"

# --- 5. --resume sets aside a cell whose labels disagree with its configuration, runs it again
cp -r "$work/full" "$work/relabelled"
python3 - "$work/relabelled/cells" <<'PY'
import glob, json, sys
for f in sorted(glob.glob(sys.argv[1] + "/*.json")):
    d = json.load(open(f))
    if d["labels"]["method"] == "pd":
        d["labels"]["method"] = "oracle"
        json.dump(d, open(f, "w"), indent=1)
        break
PY
expect 0 "" "$bin" run --sweep "$tiny" --out "$work/relabelled" --resume --jobs 1
stdout_has "5 kept from an earlier run"
stdout_has "set aside: 1 cell files whose labels, seed or configuration disagree with their id"
[[ $(ls "$work/relabelled/set_aside"/*.json | wc -l) -eq 1 ]] || fail "the edited cell was not set aside"
cmp -s "$work/relabelled/summary.json" "$work/full/summary.json" || fail "resume after an edited cell: another summary"
python3 -c "import json,sys; assert len(json.load(open(sys.argv[1]))['run']['set_aside']) == 1" \
  "$work/relabelled/sweep.json" || fail "sweep.json does not record the cell set aside"

# --- 6. compare: a metric null on one side for a seed is a difference; --strict fails
cp -r "$work/full" "$work/nulled_src"
metric=$(python3 - "$work/nulled_src/cells" <<'PY'
import glob, json, sys
for f in sorted(glob.glob(sys.argv[1] + "/*.json")):
    d = json.load(open(f))
    if d["labels"]["method"] == "lwpr" and d["status"] == "ok":
        m = sorted(k for k, v in d["metrics"]["summary"].items() if isinstance(v, (int, float)))[0]
        d["metrics"]["summary"][m] = None
        json.dump(d, open(f, "w"), indent=1)
        print(m + " (seed " + str(d["seed"]) + ")")
        break
PY
)
rm "$work/nulled_src/summary.json"  # merge derives a summary that agrees with the edited cell
expect 0 "" "$bin" merge "$work/nulled_src" --out "$work/nulled"
expect 1 "items missing in" "$bin" compare "$work/full" "$work/nulled" --strict
stdout_has "missing in new: $metric"
expect 0 "" "$bin" compare "$work/nulled" "$work/full"
stdout_has "missing in base: $metric"

# --- 8. a second SIGINT: the finished cells summarised, the interruption recorded, resumable
python3 - "$tiny" "$work/long.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["methods"] = ["lwpr"]
s["seeds"] = list(range(1, 13))
s["episode"]["iterations"] = 30
json.dump(s, open(sys.argv[2], "w"))
PY
"$bin" run --sweep "$work/long.json" --out "$work/abandoned" --jobs 1 >"$work/stdout" 2>"$work/stderr" &
pid=$!
for _ in $(seq 600); do
  [[ $(ls "$work/abandoned/cells" 2>/dev/null | grep -c json) -ge 1 ]] && break
  sleep 0.1
done
kill -INT "$pid"
sleep 0.3
kill -INT "$pid"
wait "$pid"
code=$?
[[ $code -eq 130 ]] || fail "second SIGINT: exit $code, expected 130: $(cat "$work/stderr")"
grep -qF "interrupted by SIGINT twice: 1 running cells abandoned" "$work/stderr" ||
  fail "second SIGINT: no message: $(cat "$work/stderr")"
grep -qF "resume:  adaptbench run --sweep $work/long.json --out $work/abandoned --resume" "$work/stderr" ||
  fail "second SIGINT: no resume command: $(cat "$work/stderr")"
finished=$(ls "$work/abandoned/cells" | grep -c '^[0-9a-f]*\.json$')
python3 - "$work/abandoned" "$finished" <<'PY' || fail "second SIGINT: summary or sweep.json wrong"
import json, sys
d, finished = sys.argv[1], int(sys.argv[2])
assert json.load(open(d + "/summary.json"))["counts"]["total"] == finished
sweep = json.load(open(d + "/sweep.json"))
assert len(sweep["not_run"]) == 12 - finished, sweep["not_run"]
assert sweep["run"]["interrupted"] == {"signal": "SIGINT", "abandoned": 1}, sweep["run"]
PY
expect 0 "" "$bin" report "$work/abandoned" --out "$work/abandoned_report"

# --- 9. a report directory is always one report: written aside and swapped in whole
expect 0 "" "$bin" report "$work/full" --out "$work/rep"
touch "$work/rep/left_over.txt"
mkdir -p "$work/.rep.tmp.99999"
expect 0 "" "$bin" report "$work/full" --out "$work/rep"
[[ -e $work/rep/left_over.txt ]] && fail "a second report left the first one's files"
[[ -e $work/.rep.tmp.99999 ]] && fail "a stale temporary report directory was not removed"
ls -a "$work/rep" | grep -q '\.tmp\.' && fail "temporary files in the report directory"
mkdir -p "$work/notareport" && touch "$work/notareport/mine.txt"
expect 2 "holds files but no report" "$bin" report "$work/full" --out "$work/notareport"
[[ -e $work/notareport/mine.txt ]] || fail "a refused report removed a user's file"
expect 2 "is a result directory" "$bin" report "$work/full" --out "$work/s0"
# killed at random points: the directory is the old report or the new one, never a mix
for delay in 0.05 0.2 0.4 0.7 1.0; do
  "$bin" report "$work/full" --out "$work/rep" >/dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  [[ -f $work/rep/index.html && -f $work/rep/summary.csv ]] || fail "killed report ($delay s): incomplete report"
  ls -a "$work/rep" | grep -q '\.tmp\.' && fail "killed report ($delay s): temporary files in the report"
done

# --- 18. compare --out over a result directory's own files: refused, nothing written
cp "$work/full/summary.json" "$work/summary.before"
expect 2 "is a file of the result directory" "$bin" compare "$work/full" "$work/merged" --out "$work/full/summary.json"
cmp -s "$work/full/summary.json" "$work/summary.before" || fail "compare --out overwrote summary.json"
expect 2 "is a file of the result directory" "$bin" compare "$work/full" "$work/merged" --out "$work/full/cells/x.txt"
[[ -e $work/full/cells/x.txt ]] && fail "compare wrote into cells/"
expect 0 "" "$bin" compare "$work/full" "$work/merged" --out "$work/full/compare.txt"

# --- 17. a foreign file in cells/: named and skipped by report, compare, merge and resume alike
for d in foreign_a foreign_b; do
  cp -r "$work/full" "$work/$d"
  echo '{"not": "a cell"}' >"$work/$d/cells/extra.json"
done
cp "$(ls "$work/full/cells"/*.json | head -1)" "$work/foreign_b/cells/0000000000000000.json"
expect 0 "" "$bin" report "$work/foreign_a" --out "$work/foreign_report"
stdout_has "skipped: $work/foreign_a/cells/extra.json"
expect 0 "" "$bin" report "$work/foreign_b" --out "$work/foreign_report" --allow-invalid
stdout_has "skipped: $work/foreign_b/cells/0000000000000000.json"
expect 0 "" "$bin" compare "$work/full" "$work/foreign_a"
stdout_has "skipped $work/foreign_a/cells/extra.json"
expect 0 "" "$bin" merge "$work/foreign_b" --out "$work/foreign_merged"
stdout_has "skipped: $work/foreign_b/cells/extra.json"
[[ $(ls "$work/foreign_merged/cells"/*.json | wc -l) -eq 6 ]] || fail "merge took a foreign file"
expect 0 "" "$bin" run --sweep "$tiny" --out "$work/foreign_a" --resume --jobs 1
stdout_has "set aside: 1 cell files of another configuration"

if ((failures)); then
  echo "integrity_cli_test: $failures failures" >&2
  exit 1
fi
echo "integrity_cli_test: all passed" >&2
rm -rf "$work"
