#!/usr/bin/env bash
# Tests for app/compare_command.cc through the real CLI: exit codes and messages on synthetic
# result sets (planted regression, planted improvement, noise, divergence, missing groups,
# seeds that pair and seeds that do not, too few seeds, different configurations, bad input)
# and on real Google Benchmark JSON files from sim_bench.
#
# usage: cli_test.sh ADAPTBENCH SOURCE_DIR WORK_DIR [SIM_BENCH]
set -uo pipefail

bin=$1
src=$2
work=$3
sim_bench=${4:-}
make_results="python3 $src/tests/compare/make_results.py"
rm -rf "$work"
mkdir -p "$work"
failures=0

fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}

# expect CODE PATTERN CMD...: CMD exits with CODE and its stdout+stderr contain PATTERN
expect() {
  local code=$1 pattern=$2
  shift 2
  "$@" >"$work/stdout" 2>"$work/stderr"
  local got=$?
  if [[ $got -ne $code ]]; then
    fail "$* exited $got, expected $code; stdout: $(cat "$work/stdout") stderr: $(cat "$work/stderr")"
  elif [[ -n $pattern ]] && ! grep -qF -- "$pattern" "$work/stdout" "$work/stderr"; then
    fail "$*: output lacks '$pattern': $(cat "$work/stdout" "$work/stderr")"
  fi
}

# --- help and the command list
expect 0 "adaptbench compare BASE NEW" "$bin" compare --help
"$bin" --help | grep -qE "^  compare +" || fail "the command list lacks compare"

# --- synthetic result sets with 6 seeds per side and 5 % noise
$make_results "$work/base" --seeds 6 --noise-seed 1
$make_results "$work/noise" --seeds 6 --noise-seed 2
$make_results "$work/regressed" --seeds 6 --noise-seed 3 --scale "arm3 lwpr sudden_1kg 0:nmse:1.5"
$make_results "$work/improved" --seeds 6 --noise-seed 4 --scale "arm3 pd static_1kg 0:tracking_error:0.6" \
  --scale "arm3 lwpr static_1kg 0:context_accuracy:1.2"
$make_results "$work/diverged" --seeds 6 --noise-seed 1 --status "arm3 lwpr static_1kg 0:3:diverged"
$make_results "$work/dropped" --seeds 6 --noise-seed 1 --drop "arm3 pd sudden_1kg 0"
$make_results "$work/three_a" --seeds 3 --noise-seed 5
$make_results "$work/three_b" --seeds 3 --noise-seed 6 --scale "arm3 lwpr sudden_1kg 0:nmse:2"
$make_results "$work/three_c" --seeds 3 --first-seed 4 --noise-seed 6 --scale "arm3 lwpr sudden_1kg 0:nmse:2"
$make_results "$work/other_config" --seeds 6 --noise-seed 1 --iterations 2

expect 0 "0 regressed, 0 improved, 0 unchanged, 0 insufficient data, 12 identical" "$bin" compare "$work/base" "$work/base"
[[ $(head -1 "$work/stdout") == "verdict: identical (all 12 comparisons have the same value on every seed)" ]] ||
  fail "a set against itself is not identical: $(cat "$work/stdout")"
expect 0 "0 regressed" "$bin" compare "$work/base" "$work/noise"
expect 1 "regressed  nmse mean 0.09691 -> 0.1493 (+53.9%, ratio 1.539 [1.391, 1.704]" "$bin" compare "$work/base" "$work/regressed"
grep -qF "arm3 lwpr sudden_1kg 0" "$work/stdout" || fail "the regressed group is not named"
grep -qF "1 regressed, 0 improved" "$work/stdout" || fail "not exactly one regression: $(cat "$work/stdout")"
[[ $(head -1 "$work/stdout") == "verdict: regression (1 regressed, 0 improved)" ]] ||
  fail "the first line is not the verdict: $(head -1 "$work/stdout")"
[[ $(tail -1 "$work/stdout") == "verdict: regression (1 regressed, 0 improved)" ]] ||
  fail "the last line is not the verdict: $(tail -1 "$work/stdout")"
expect 0 "0 regressed, 2 improved" "$bin" compare "$work/base" "$work/improved"
grep -qF "improved  tracking_error" "$work/stdout" || fail "the tracking_error improvement is not listed"
grep -qF "improved  context_accuracy" "$work/stdout" || fail "the context_accuracy improvement is not listed"
expect 0 "improved" "$bin" compare "$work/regressed" "$work/base"
expect 1 "regressed  seed 3: ok -> diverged (synthetic diverged)" "$bin" compare "$work/base" "$work/diverged"
expect 0 "missing in new: arm3 pd sudden_1kg 0" "$bin" compare "$work/base" "$work/dropped"
expect 1 "(--strict)" "$bin" compare "$work/base" "$work/dropped" --strict
expect 0 "missing in base: arm3 pd sudden_1kg 0" "$bin" compare "$work/dropped" "$work/base"
# 3 seeds per side that pair (same configuration, same seeds): the doubled nmse is found
expect 1 "regressed  nmse" "$bin" compare "$work/three_a" "$work/three_b"
grep -qF "3 seeds paired" "$work/stdout" || fail "3 seeds do not pair: $(cat "$work/stdout")"
# 3 seeds per side that do not pair (other seeds): a doubled nmse cannot be significant at 0.05
# by the U test; said, not hidden
expect 0 "smallest attainable p is 0.1, not below alpha 0.05" "$bin" compare "$work/three_a" "$work/three_c"
grep -qF "insufficient data  nmse" "$work/stdout" || fail "the doubled nmse is not listed: $(cat "$work/stdout")"
expect 1 "regressed  nmse" "$bin" compare "$work/three_a" "$work/three_c" --alpha 0.2
expect 1 "by effect size alone (--fail-on-effect" "$bin" compare "$work/three_a" "$work/three_c" --fail-on-effect
# the same labels and seeds under another configuration: listed, not compared; --strict exits 1
expect 0 "different configurations, not compared (4 groups: episode.iterations: missing -> 2)" \
  "$bin" compare "$work/base" "$work/other_config"
grep -qF "0 regressed, 0 improved, 0 unchanged" "$work/stdout" || fail "different configurations were compared"
expect 1 "4 groups ran different configurations" "$bin" compare "$work/base" "$work/other_config" --strict
# the false-discovery-rate adjustment over the 12 comparisons keeps it (q = 12 p)
expect 1 "p 0.000111, q 0.00133" "$bin" compare "$work/base" "$work/regressed" --fdr
# a larger minimum effect hides the 50 % regression
expect 0 "0 regressed" "$bin" compare "$work/base" "$work/regressed" --min-effect 0.6

# --- formats
expect 1 "" "$bin" compare "$work/base" "$work/regressed" --format json --out "$work/report.json"
python3 - "$work/report.json" <<'EOF' || fail "the JSON report is wrong"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["verdict"] == "regression" and r["counts"]["regressed"] == 1, r["counts"]
assert "overall" not in r and "regression" not in r, sorted(r)
bad = [c for i in r["items"] for c in i["comparisons"] if c["verdict"] == "regressed"]
assert len(bad) == 1 and bad[0]["quantity"] == "nmse" and bad[0]["direction"] == "lower", bad
assert bad[0]["p_value"] < 0.05 and bad[0]["rel_change"] > 0.3 and len(bad[0]["base"]) == 6
EOF
cmp -s "$work/report.json" "$work/stdout" || fail "--out differs from stdout"
expect 1 "| arm3 lwpr sudden_1kg 0 | nmse | regressed |" "$bin" compare "$work/base" "$work/regressed" --format markdown

# --- one verdict in text, markdown and JSON, and the exit code
# check_verdict CODE VERDICT_LINE BASE NEW [OPTIONS...]: every format exits CODE, the text's and
# the markdown's first lines are the verdict line, the JSON's verdict field its verdict
check_verdict() {
  local code=$1 line=$2
  shift 2
  local verdict=${line#verdict: }
  verdict=${verdict%% (*}
  expect "$code" "" "$bin" compare "$@"
  [[ $(head -1 "$work/stdout") == "$line" ]] || fail "compare $*: first line $(head -1 "$work/stdout"), expected $line"
  ! grep -q "overall" "$work/stdout" || fail "compare $*: a second verdict ('overall'): $(cat "$work/stdout")"
  expect "$code" "" "$bin" compare "$@" --format markdown
  [[ $(head -1 "$work/stdout") == "## $line" ]] || fail "compare $* markdown: first line $(head -1 "$work/stdout")"
  ! grep -q "overall" "$work/stdout" || fail "compare $* markdown: a second verdict: $(cat "$work/stdout")"
  expect "$code" "" "$bin" compare "$@" --format json
  python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); assert r["verdict"] == sys.argv[2] and "overall" not in r, (r["verdict"], sys.argv[2])' \
    "$work/stdout" "$verdict" || fail "compare $* json: verdict is not $verdict"
}
# a 1.3x plant in one method (lwpr's nmse and tracking_error, the same noise otherwise)
plant=()
for g in "arm3 lwpr static_1kg 0" "arm3 lwpr sudden_1kg 0"; do
  plant+=(--scale "$g:nmse:1.3" --scale "$g:tracking_error:1.3")
done
$make_results "$work/plant13" --seeds 6 --noise-seed 1 "${plant[@]}"
check_verdict 1 "verdict: regression (4 regressed, 0 improved)" "$work/base" "$work/plant13"
expect 1 "| arm3 lwpr static_1kg 0 | nmse | regressed: the same ratio on every seed |" \
  "$bin" compare "$work/base" "$work/plant13" --format markdown
grep -qF "| group | quantity | verdict | base mean | new mean |" "$work/stdout" || fail "the columns are not labelled means"
check_verdict 0 "verdict: improvement (0 regressed, 4 improved)" "$work/plant13" "$work/base"
# a result set against itself
check_verdict 0 "verdict: identical (all 12 comparisons have the same value on every seed)" "$work/base" "$work/base"
# mixed: lwpr's nmse worse, pd's tracking_error better; fails like a regression
$make_results "$work/mixed" --seeds 6 --noise-seed 1 --scale "arm3 lwpr sudden_1kg 0:nmse:1.3" \
  --scale "arm3 pd static_1kg 0:tracking_error:0.7"
check_verdict 1 "verdict: mixed (1 regressed, 1 improved)" "$work/base" "$work/mixed"
# unchanged: pure noise below the minimum effect
check_verdict 0 "verdict: unchanged (nothing regressed or improved)" "$work/base" "$work/noise"
# not comparable: every group of another configuration, or nothing in common
check_verdict 0 "verdict: not comparable (every group in common ran a different configuration)" \
  "$work/base" "$work/other_config"
expect 1 "" "$bin" compare "$work/base" "$work/other_config" --strict
$make_results "$work/empty" --seeds 6 --drop "arm3 pd static_1kg 0" --drop "arm3 pd sudden_1kg 0" \
  --drop "arm3 lwpr static_1kg 0" --drop "arm3 lwpr sudden_1kg 0"
check_verdict 0 "verdict: not comparable (no group in common)" "$work/base" "$work/empty"
# the seeds are copies (no noise, no variation): 1 distinct seed, no test, min-effect alone
$make_results "$work/copies" --seeds 3 --cv 0
$make_results "$work/copies13" --seeds 3 --cv 0 --scale "arm3 lwpr static_1kg 0:tracking_error:1.3"
$make_results "$work/copies102" --seeds 3 --cv 0 --scale "arm3 lwpr static_1kg 0:tracking_error:1.02"
check_verdict 1 "verdict: regression (1 regressed, 0 improved)" "$work/copies" "$work/copies13"
expect 1 "regressed  tracking_error mean 0.0001 -> 0.00013 (+30.0%, no test, 1 distinct seed (3 copies per side), lower is better): a deterministic change, by min-effect alone" \
  "$bin" compare "$work/copies" "$work/copies13"
! grep -qF "seeds paired" "$work/stdout" || fail "copies claimed as paired seeds: $(cat "$work/stdout")"
check_verdict 0 "verdict: unchanged (nothing regressed or improved)" "$work/copies" "$work/copies102"
check_verdict 0 "verdict: identical (all 12 comparisons have the same value on every seed)" "$work/copies" "$work/copies"
expect 0 "identical  nmse mean 0.1 -> 0.1 (+0.0%, ratio 1 [1, 1], no test, 1 distinct seed (3 copies per side)" \
  "$bin" compare "$work/copies" "$work/copies" --all
# a change of exactly --min-effect counts (ratio 1.1 on every seed: paired through logarithms,
# and on copies); just above it, not
$make_results "$work/plus10" --seeds 6 --noise-seed 1 --scale "arm3 lwpr sudden_1kg 0:nmse:1.1"
$make_results "$work/copies110" --seeds 3 --cv 0 --scale "arm3 lwpr sudden_1kg 0:nmse:1.1"
for pair in "base plus10" "copies copies110"; do
  read -r a b <<<"$pair"
  check_verdict 1 "verdict: regression (1 regressed, 0 improved)" "$work/$a" "$work/$b" --min-effect 0.1
  expect 1 "regressed  nmse" "$bin" compare "$work/$a" "$work/$b" --min-effect 0.1
  check_verdict 0 "verdict: unchanged (nothing regressed or improved)" "$work/$a" "$work/$b" --min-effect 0.100001
done

# --- bad input: exit 2, the file and the field named
expect 2 "no such result directory" "$bin" compare "$work/base" "$work/nowhere"
expect 2 "needs exactly two inputs" "$bin" compare "$work/base"
expect 2 "--alpha: must be in (0, 1), got 1.5" "$bin" compare "$work/base" "$work/noise" --alpha 1.5
expect 2 "--alpha: must be a number, got 'x'" "$bin" compare "$work/base" "$work/noise" --alpha x
expect 2 "--format: must be text, markdown or json" "$bin" compare "$work/base" "$work/noise" --format pdf
expect 2 "--bogus: unknown option" "$bin" compare "$work/base" "$work/noise" --bogus
cp -r "$work/base" "$work/broken"
cell=$(ls "$work/broken/cells" | head -1)
echo '{"id": "x", ' >"$work/broken/cells/$cell"
expect 2 "$cell: malformed JSON" "$bin" compare "$work/base" "$work/broken"
python3 - "$work/base/cells/$cell" "$work/broken/cells/$cell" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
d["metrics"]["summary"]["nmse"] = "fast"
json.dump(d, open(sys.argv[2], "w"))
EOF
expect 2 "$cell: /metrics/summary/nmse: must be a number or null" "$bin" compare "$work/base" "$work/broken"
# a cell of another schema version: refused with the message every reader gives
python3 - "$work/base/cells/$cell" "$work/broken/cells/$cell" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
d["schema_version"] = 99
json.dump(d, open(sys.argv[2], "w"))
EOF
expect 2 "$cell: /schema_version: 99 is not supported (this adaptbench reads version 3)" "$bin" compare "$work/base" "$work/broken"
[[ $(head -1 "$work/stdout") == "verdict: not comparable ("*"/schema_version: 99 is not supported"*")" ]] ||
  fail "another schema version is not 'not comparable': $(head -1 "$work/stdout")"
expect 2 "" "$bin" compare "$work/base" "$work/broken" --format json
python3 -c 'import json, sys; assert json.load(open(sys.argv[1]))["verdict"] == "not comparable"' "$work/stdout" ||
  fail "another schema version: the JSON verdict is not 'not comparable'"
expect 2 "$cell: /schema_version: 99 is not supported (this adaptbench reads version 3)" "$bin" report "$work/broken" --out "$work/broken_report"
[[ ! -e $work/broken_report/index.html ]] || fail "a report was written for another schema version"
rm "$work/broken/summary.json"
expect 2 "summary.json" "$bin" compare "$work/base" "$work/broken"

# --- real benchmark files
if [[ -n $sim_bench ]]; then
  "$sim_bench" --benchmark_filter='BM_SimForwardKinematics/3' --benchmark_min_time=0.002 \
    --benchmark_repetitions=6 --benchmark_format=json --benchmark_context=commit=abc123 \
    >"$work/bench_a.json" 2>"$work/bench_stderr" || fail "sim_bench failed: $(cat "$work/bench_stderr")"
  # the same file: no difference at all
  expect 0 "0 regressed, 0 improved, 0 unchanged, 0 insufficient data, 3 identical" "$bin" compare --bench "$work/bench_a.json" "$work/bench_a.json" \
    --counter items_per_second
  grep -qF "commit abc123" "$work/stdout" || fail "the benchmark context's commit is not shown"
  # a second real run: whatever the machine's noise says, a well-formed answer (0 or 1)
  "$sim_bench" --benchmark_filter='BM_SimForwardKinematics/3' --benchmark_min_time=0.002 \
    --benchmark_repetitions=6 --benchmark_format=json >"$work/bench_b.json" 2>/dev/null
  "$bin" compare --bench "$work/bench_a.json" "$work/bench_b.json" --counter items_per_second --all \
    >"$work/stdout" 2>"$work/stderr"
  code=$?
  [[ $code -le 1 ]] || fail "two real benchmark runs: exit $code: $(cat "$work/stderr")"
  grep -qF "SimFixture/BM_SimForwardKinematics/3" "$work/stdout" || fail "the benchmark is not named"
  # every repetition slowed by twice the slowest base time (separated from the base whatever
  # the noise) and the rate scaled below half the base's slowest: a regression on all three
  python3 - "$work/bench_a.json" "$work/bench_slow.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
runs = [b for b in d["benchmarks"] if b.get("run_type") == "iteration"]
for key in ["real_time", "cpu_time"]:
    worst = max(b[key] for b in runs)
    for b in runs:
        b[key] += 2 * worst
low = min(b["items_per_second"] for b in runs)
high = max(b["items_per_second"] for b in runs)
for b in runs:
    b["items_per_second"] *= low / high / 2  # the fastest now below half the slowest
json.dump(d, open(sys.argv[2], "w"))
EOF
  expect 1 "3 regressed" "$bin" compare --bench "$work/bench_a.json" "$work/bench_slow.json" --counter items_per_second
  grep -qF "regressed  real_time" "$work/stdout" || fail "real_time regression not listed"
  grep -qF "regressed  items_per_second" "$work/stdout" || fail "items_per_second regression not listed"
  expect 0 "3 improved" "$bin" compare --bench "$work/bench_slow.json" "$work/bench_a.json" --counter items_per_second
  # a counter named lower-better flips its verdict
  expect 1 "improved  items_per_second" "$bin" compare --bench "$work/bench_a.json" "$work/bench_slow.json" \
    --counter items_per_second:lower
  expect 2 "--counter: only with --bench" "$bin" compare "$work/base" "$work/noise" --counter x
  echo '{"benchmarks": [{"name": "BM_X"}]}' >"$work/bench_bad.json"
  expect 2 "bench_bad.json: benchmarks[0].real_time: missing" "$bin" compare --bench "$work/bench_a.json" "$work/bench_bad.json"
else
  echo "note: no sim_bench given; the benchmark-file checks are skipped"
fi

if ((failures)); then
  echo "$failures failure(s)" >&2
  exit 1
fi
echo "compare CLI: all checks passed"
