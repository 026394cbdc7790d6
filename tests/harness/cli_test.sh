#!/usr/bin/env bash
# Tests for app/run_command.cc and app/merge_command.cc through the real CLI:
# exit codes, bad input writes nothing, and on a tiny real sweep: schema-valid outputs,
# determinism, resume, and shards + merge equal to the full run.
#
# usage: cli_test.sh ADAPTBENCH SOURCE_DIR WORK_DIR
set -uo pipefail

bin=$1
src=$2
work=$3
sweeps=$src/tests/testdata/sweeps
rm -rf "$work"
mkdir -p "$work"
source "$src/tests/cli_lib.sh"

# --- help
expect 0 "" "$bin" run --help
grep -qF -- "--shard i/N" "$work/stdout" || fail "run --help does not describe --shard"
expect 0 "" "$bin" merge --help
grep -qF "merge DIR... --out OUT" "$work/stdout" || fail "merge --help has no usage line"
"$bin" --help | grep -qE "^  run +" || fail "the command list lacks run"
"$bin" --help | grep -qE "^  merge +" || fail "the command list lacks merge"

# --- bad options and bad sweep files: exit 2, nothing written
out=$work/never
expect 2 "--jobs: must be a positive integer, got '0'" "$bin" run --sweep "$sweeps/tiny.json" --out "$out" --jobs 0
expect 2 "--shard: must be i/N with 0 <= i < N, got '2/2'" "$bin" run --sweep "$sweeps/tiny.json" --out "$out" --shard 2/2
expect 2 "--bogus: unknown option" "$bin" run --sweep "$sweeps/tiny.json" --out "$out" --bogus
expect 2 "tiny.json: unexpected argument: options are named (see 'adaptbench run --help')" "$bin" run "$sweeps/tiny.json" --out "$out"
expect 2 "--resume: takes no value, got 'yes'" "$bin" run --sweep "$sweeps/tiny.json" --out "$out" --resume=yes
expect 2 "--out: needs a value" "$bin" merge "$work" --out
expect 2 "--iterations: expected an integer in [1, 100000], got '0'" "$bin" demo --iterations 0
expect 2 "--out: required" "$bin" run --sweep "$sweeps/tiny.json"
expect 2 "--sweep: required" "$bin" run --out "$out"
expect 2 "does not exist" "$bin" run --sweep "$sweeps/tiny.json" --out "$out" --assets "$work/no_assets"
expect 2 "no such file" "$bin" run --sweep "$sweeps/missing.json" --out "$out"
expect 2 "bad_unknown_key.json: epsiode: unknown key" "$bin" run --sweep "$sweeps/bad_unknown_key.json" --out "$out"
expect 2 "bad_unknown_method.json: methods[1]: unknown method 'mystery'; known methods: " \
  "$bin" run --sweep "$sweeps/bad_unknown_method.json" --out "$out"
grep -qF "lwpr" "$work/stderr" || fail "the unknown-method message does not list lwpr"
expect 2 "bad_unknown_robot.json: robots[1]" "$bin" run --sweep "$sweeps/bad_unknown_robot.json" --out "$out"
expect 2 "bad_negative_noise.json: noise[1]: must be >= 0, got -0.01" \
  "$bin" run --sweep "$sweeps/bad_negative_noise.json" --out "$out"
expect 2 "bad_empty_axis.json: loads: must list at least one entry, got []" \
  "$bin" run --sweep "$sweeps/bad_empty_axis.json" --out "$out"
expect 2 "bad_seeds.json: seeds[2]: duplicate seed 2 (also seeds[1])" \
  "$bin" run --sweep "$sweeps/bad_seeds.json" --out "$out"
expect 2 "bad_method_param.json: methods[0].params" "$bin" run --sweep "$sweeps/bad_method_param.json" --out "$out"
expect 2 "bad_malformed.json: malformed JSON at line 3" "$bin" run --sweep "$sweeps/bad_malformed.json" --out "$out"
# a robot the sweep names that is not there, and trajectories the arm cannot follow: refused at
# parse time, naming the sweep file and the robot entry's field
expect 2 "bad_missing_urdf.json: robots[1]: does/not/exist.urdf: no such URDF file" \
  "$bin" run --sweep "$sweeps/bad_missing_urdf.json" --out "$out"
expect 2 "bad_missing_urdf_key.json: robots[1].urdf: no such file does/not/exist.urdf" \
  "$bin" run --sweep "$sweeps/bad_missing_urdf_key.json" --out "$out"
expect 2 "bad_figure_eight_reach.json: robots[1].figure_eight: figure-eight out of reach for robot 'iiwa14'" \
  "$bin" run --sweep "$sweeps/bad_figure_eight_reach.json" --out "$out"
expect 2 "bad_joint_limits.json: robots[1].amplitude: the trajectory of robot 'arm3_wide' takes joint 0" \
  "$bin" run --sweep "$sweeps/bad_joint_limits.json" --out "$out"
grep -qF "beyond its limits [-2.6, 2.6]" "$work/stderr" || fail "the joint-limit message lacks the limits: $(cat "$work/stderr")"
expect 2 "--schedule: must be longest-first or grid, got 'random'" \
  "$bin" run --sweep "$sweeps/tiny.json" --out "$out" --schedule random
[[ -e $out ]] && fail "bad input created $out"
expect 2 "no result directories" "$bin" merge --out "$out"
expect 2 "nowhere: no such result directory" "$bin" merge "$work/nowhere" --out "$out"
[[ -e $out ]] && fail "a failed merge created $out"

# --- a tiny real sweep: full, again, shards, resume, merge
expect 0 "" "$bin" run --sweep "$sweeps/tiny.json" --out "$work/full" --jobs 2
grep -qF "summary: $work/full/summary.json" "$work/stdout" || fail "run does not say where the summary is"
grep -qE "^\[6/6\] " "$work/stderr" || fail "no per-cell progress lines on a non-terminal stderr"
grep -qxF "report:  adaptbench report $work/full" "$work/stdout" || fail "run does not print the report command"
[[ $(tail -1 "$work/stdout") == "report:  adaptbench report $work/full" ]] || fail "run does not end with the report command"
grep -qE "^parallel efficiency: [0-9]+\.[0-9]{2} \(CPU time of the 6 cells run [0-9.]+ s / \([0-9.]+ s x 2 jobs\)\)$" "$work/stdout" ||
  fail "run does not print its parallel efficiency: $(cat "$work/stdout")"
python3 - "$work/full/sweep.json" <<'PY' || fail "sweep.json does not record the run's parallel efficiency"
import json, sys
run = json.load(open(sys.argv[1]))["run"]
assert run["jobs"] == 2 and run["cells_run"] == 6, run
assert abs(run["parallel_efficiency"] - run["cpu_s"] / (run["wall_s"] * run["jobs"])) < 1e-9, run
PY

# --- the version, and labels that would drive the terminal
"$bin" --version | grep -qE "^adaptbench [0-9]+\.[0-9]+\.[0-9]+ \((commit [0-9a-f]{12}(, modified)?|unknown commit)\), result schema [0-9]+$" ||
  fail "--version: $("$bin" --version)"
python3 - "$sweeps/tiny.json" "$work/escape.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["methods"] = ["pd"]
s["loads"] = [{"name": "evil\u001b]0;PWNED\u0007\u001b[2J", "type": "static", "payload": "none"}]
s["seeds"] = s["seeds"][:1]
json.dump(s, open(sys.argv[2], "w"))
PY
expect 0 "" "$bin" run --sweep "$work/escape.json" --out "$work/escape" --jobs 1
grep -qF 'evil\x1b]0;PWNED\x07\x1b[2J' "$work/stderr" || fail "the progress line does not escape the label: $(cat -v "$work/stderr")"
LC_ALL=C grep -q $'\x1b' "$work/stderr" "$work/stdout" && fail "an escape character reached the terminal"
# a number beyond a double: the file and the field, exit 2, nothing written
sed 's/"noise": \[0\]/"noise": [1e400]/' "$sweeps/tiny.json" >"$work/overflow.json"
expect 2 "overflow.json: noise[0]: number out of range (beyond a double's largest, 1.8e308): 1e400" \
  "$bin" run --sweep "$work/overflow.json" --out "$work/overflow"
[[ -e $work/overflow ]] && fail "an overflowing sweep created its result directory"
# values that parse but make no sense: a noise level no sensor has, a switch after the episode
sed 's/"noise": \[0\]/"noise": [1e300]/' "$sweeps/tiny.json" >"$work/noisy.json"
expect 2 "noisy.json: noise[0]: must be at most 0.5 (rad and rad/s)" \
  "$bin" run --sweep "$work/noisy.json" --out "$work/noisy"
python3 - "$sweeps/tiny.json" "$work/late.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["loads"] = [{"name": "late", "type": "sudden", "before": "none", "after": "point_1kg", "time": 1e6}]
json.dump(s, open(sys.argv[2], "w"))
PY
expect 2 "late.json: loads[0].time: the switch at 1e+06 s is not within the test episode (2 periods of 4 s: 8 s)" \
  "$bin" run --sweep "$work/late.json" --out "$work/late"
# episode.variation: bad bounds name their path; a variation whose largest draw leaves the joint
# limits is refused at parse time, though the nominal trajectory fits
python3 - "$sweeps/tiny.json" "$work" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s.setdefault("episode", {})["variation"] = {"amplitude": 0.7}
json.dump(s, open(sys.argv[2] + "/wide_variation.json", "w"))
s["episode"]["variation"] = {"initial_q": "0.01"}  # JSON has no NaN: a string instead
json.dump(s, open(sys.argv[2] + "/text_variation.json", "w"))
s["episode"]["variation"] = {"initial_q": 0.1}
s["robots"] = [{"name": "arm3", "amplitude": [2.7, 0.6, 0.6]}]  # 2.53 of 2.6 rad nominally
json.dump(s, open(sys.argv[2] + "/limit_variation.json", "w"))
PY
expect 2 "wide_variation.json: episode.variation.amplitude: must be in [0, 0.5]" \
  "$bin" run --sweep "$work/wide_variation.json" --out "$work/wide_variation"
expect 2 "text_variation.json: episode.variation.initial_q: must be a number" \
  "$bin" run --sweep "$work/text_variation.json" --out "$work/text_variation"
expect 2 "limit_variation.json: robots[0].amplitude: the trajectory of robot 'arm3' takes joint 0" \
  "$bin" run --sweep "$work/limit_variation.json" --out "$work/limit_variation"
grep -qF "episode.variation's largest draws" "$work/stderr" ||
  fail "the joint-limit error does not name the variation: $(cat "$work/stderr")"
# a switch in trajectory periods: refused past the episode, never together with a time; the
# robot's period makes the seconds (1 period of arm3: the switch at 4 s)
python3 - "$sweeps/tiny.json" "$work" <<'PY'
import json, os, sys
s = json.load(open(sys.argv[1]))
base = {"name": "p", "type": "sudden", "before": "none", "after": "point_1kg"}
for name, extra in (("late_periods", {"periods": 3}), ("both", {"periods": 1, "time": 2.0}),
                    ("periods", {"periods": 1})):
    s["loads"] = [dict(base, **extra)]
    json.dump(s, open(os.path.join(sys.argv[2], name + ".json"), "w"))
PY
expect 2 "late_periods.json: loads[0].periods: the switch at 12 s is not within the test episode (2 periods of 4 s: 8 s)" \
  "$bin" run --sweep "$work/late_periods.json" --out "$work/late_periods"
expect 2 "both.json: loads[0].time: give time (seconds) or periods, not both" \
  "$bin" run --sweep "$work/both.json" --out "$work/both"
expect 0 "" "$bin" run --sweep "$work/periods.json" --out "$work/periods" --jobs 1
python3 - "$work/periods" <<'PY' || fail "a switch at 1 period did not come at 4 s on arm3"
import glob, json, sys
starts = {json.load(open(f))["labels"]["robot"]: json.load(open(f))["metrics"]["segments"][1]["start"]
          for f in glob.glob(sys.argv[1] + "/cells/*.json")}
sys.exit(0 if abs(starts["arm3"] - 4.0) < 1e-9 else 1)
PY
[[ -e $work/noisy || -e $work/late || -e $work/late_periods || -e $work/both ]] &&
  fail "a sweep refused at parse time created its directory"
expect 0 "" "$bin" run --sweep "$sweeps/tiny.json" --out "$work/again" --jobs 1
expect 0 "" "$bin" run --sweep "$sweeps/tiny.json" --out "$work/s0" --shard 0/2
expect 0 "" "$bin" run --sweep "$sweeps/tiny.json" --out "$work/s1" --shard 1/2
expect 0 "" "$bin" merge "$work/s0" "$work/s1" --out "$work/merged"
grep -qF "6 cells (" "$work/stdout" || fail "merge did not report 6 cells: $(cat "$work/stdout")"
cp -r "$work/full" "$work/resumed"
rm "$work/resumed/cells/$(ls "$work/resumed/cells" | head -1)"
expect 0 "" "$bin" run --sweep "$sweeps/tiny.json" --out "$work/resumed" --resume
grep -qF "5 kept from an earlier run" "$work/stdout" || fail "resume did not keep 5 cells: $(cat "$work/stdout")"

# --- a directory with results: refused without --resume or --overwrite; --overwrite reruns
expect 2 "holds the results of an earlier run (6 cell files)" \
  "$bin" run --sweep "$sweeps/tiny.json" --out "$work/full" --jobs 1
expect 2 "--overwrite: contradicts --resume" \
  "$bin" run --sweep "$sweeps/tiny.json" --out "$work/full" --resume --overwrite
cp -r "$work/full" "$work/overwritten"
expect 0 "" "$bin" run --sweep "$sweeps/tiny.json" --out "$work/overwritten" --jobs 1 --overwrite
grep -qF "0 kept from an earlier run" "$work/stdout" || fail "--overwrite kept cells: $(cat "$work/stdout")"
# --- an edited sweep resumed into the directory: the old cells are set aside, not mixed in
sed 's/"iterations": 2/"iterations": 3/' "$sweeps/tiny.json" >"$work/tiny3.json"
cp -r "$work/full" "$work/edited"
expect 0 "" "$bin" run --sweep "$work/tiny3.json" --out "$work/edited" --jobs 2 --resume
grep -qF "set aside: 6 cell files of another configuration, moved to $work/edited/set_aside" \
  "$work/stdout" || fail "resume of an edited sweep did not set the old cells aside: $(cat "$work/stdout")"
[[ $(ls "$work/edited/cells" | grep -c "\.json$") -eq 6 ]] || fail "cells/ of the edited sweep: $(ls "$work/edited/cells")"
# --- SIGINT: no new cell, the finished ones summarised, exit 130, the resume command printed
python3 - "$sweeps/tiny.json" "$work/long.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["methods"] = ["lwpr"]
s["seeds"] = list(range(1, 13))
s["episode"]["iterations"] = 6
json.dump(s, open(sys.argv[2], "w"))
PY
"$bin" run --sweep "$work/long.json" --out "$work/interrupted" --jobs 1 >"$work/stdout" 2>"$work/stderr" &
pid=$!
for _ in $(seq 100); do
  [[ $(ls "$work/interrupted/cells" 2>/dev/null | grep -c json) -ge 2 ]] && break
  sleep 0.1
done
kill -INT "$pid"
wait "$pid"
code=$?
[[ $code -eq 130 ]] || fail "SIGINT: exit $code, expected 130: $(cat "$work/stderr")"
grep -qF "interrupted by SIGINT:" "$work/stderr" || fail "SIGINT: no message: $(cat "$work/stderr")"
grep -qF "resume:  adaptbench run --sweep $work/long.json --out $work/interrupted --resume" \
  "$work/stderr" || fail "SIGINT: no resume command: $(cat "$work/stderr")"
finished=$(ls "$work/interrupted/cells" | grep -c '^[0-9a-f]*\.json$')
python3 -c "import json,sys; c=json.load(open(sys.argv[1]))['counts']; assert c['total']==int(sys.argv[2]), c" \
  "$work/interrupted/summary.json" "$finished" || fail "SIGINT: summary does not cover the $finished finished cells"
((finished < 12)) || fail "SIGINT: every cell ran"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert len(d['not_run'])==12-int(sys.argv[2]), d.get('not_run')" \
  "$work/interrupted/sweep.json" "$finished" || fail "SIGINT: sweep.json does not list the cells not run"
expect 0 "" "$bin" report "$work/interrupted" --out "$work/interrupted_report"
grep -qF "cells were not run: the run was interrupted" "$work/interrupted_report/index.html" ||
  fail "the report of an interrupted run does not list the cells still to run"
expect 0 "" "$bin" run --sweep "$work/long.json" --out "$work/interrupted" --jobs 2 --resume
grep -qF "$finished kept from an earlier run" "$work/stdout" || fail "resume after SIGINT: $(cat "$work/stdout")"

python3 "$src/tests/harness/validate_schema.py" "$work/full" "$work/merged" "$work/resumed" ||
  fail "outputs do not validate against assets/schema"
for d in full merged resumed s0 s1; do
  python3 "$src/tests/results/check_store.py" "$work/$d" >/dev/null ||
    fail "$d: results.sqlite and the cell files disagree"
done
# adaptbench index rebuilds the merged store from cells/: the same rows
cp "$work/merged/results.sqlite" "$work/merged.sqlite"
expect 0 "" "$bin" index "$work/merged"
python3 - "$work/merged.sqlite" "$work/merged/results.sqlite" <<'PY' || fail "index: the rebuilt store differs from the merged one"
import sqlite3, sys
def rows(f):
    db = sqlite3.connect(f)
    return [sorted(db.execute(f"SELECT * FROM {t}"), key=repr)
            for t in ("cells", "metrics", "iteration_metrics", "segment_metrics")]
a, b = rows(sys.argv[1]), rows(sys.argv[2])
assert a == b, [len(x) for x in a] + [len(x) for x in b]
assert len(a[0]) == 6, len(a[0])
PY
expect 2 "no such result directory" "$bin" index "$work/nowhere"
python3 - "$work" "$src/tests/results" <<'EOF' || fail "result sets differ"
import json, pathlib, sys
work = pathlib.Path(sys.argv[1])
sys.path.insert(0, sys.argv[2])
from read_series import load_series
def cells(d):
    out = {}
    for p in sorted((work / d / "cells").glob("*.json")):
        doc = json.loads(p.read_text())
        doc["series"] = load_series(p)
        out[doc["id"]] = json.dumps({k: doc[k] for k in ("config", "status", "error", "metrics", "series")},
                                    sort_keys=True)
    return out
full = cells("full")
assert len(full) == 6, f"{len(full)} cells"
for d in ("again", "merged", "resumed"):
    assert cells(d) == full, f"{d} differs from full"
shards = [set(cells(d)) for d in ("s0", "s1")]
assert not (shards[0] & shards[1]), "a cell in both shards"
assert shards[0] | shards[1] == set(full), "shards do not cover the sweep"
for d in ("again", "merged", "resumed"):
    assert (work / d / "summary.json").read_text() == (work / "full" / "summary.json").read_text(), d
statuses = {json.loads(v)["status"] for v in full.values()}
assert statuses <= {"ok", "diverged"}, statuses
EOF

if ((failures)); then
  echo "cli_test: $failures failures" >&2
  exit 1
fi
echo "cli_test: all passed" >&2
rm -rf "$work"
