#!/usr/bin/env bash
# The nightly job: builds the release preset, runs the nightly sweep and the microbenchmarks,
# stores everything under a history directory keyed by date and commit, writes the report with
# the previous nightly as baseline, compares with the previous nightly (benchmarks with the
# false-discovery-rate adjustment, --fdr: many comparisons, many repetitions) and updates the
# history page. Exits 1 on a regression (results or benchmarks), 2 on an error.
#
# usage: ci/nightly.sh [options]        (each option also has an environment variable)
#   --sweep FILE        SWEEP            a sweep of the nightly grid (repeatable; SWEEP: files
#                                        separated by spaces); default assets/sweeps/nightly.json
#                                        and assets/sweeps/compare-all-nightly.json, each run into
#                                        parts/<name>/ and merged into results/ (adaptbench merge)
#   --history DIR       HISTORY          the history root (default out/history)
#   --jobs N            JOBS             cells in parallel (default: hardware threads)
#   --repetitions N     BENCH_REPS       benchmark repetitions (default 10)
#   --min-time S        BENCH_MIN_TIME   seconds per benchmark repetition (default 0.2)
#   --bench-filter RE   BENCH_FILTER     only the benchmarks matching RE (default all)
#   --baseline DIR      BASELINE         the history entry to compare with (default: the latest
#                                        complete one before this run)
#   --slurm N           SLURM_SHARDS     run the sweep on Slurm as N shards (ci/slurm/submit.sh
#                                        --wait; SLURM_ARGS are passed to sbatch)
#   --skip-build        SKIP_BUILD=1     use the existing build (BUILD_DIR, default build/release)
#   --alpha A, --min-effect E             passed to adaptbench compare
# A test run: SWEEP=assets/sweeps/smoke.json BENCH_REPS=3 BENCH_MIN_TIME=0.01 ci/nightly.sh
#
# An entry is HISTORY/<YYYYMMDDTHHMMSSZ>_<commit12>/ with
#   results/           the sweep's result directory (adaptbench run; with several sweeps the
#                      merge of parts/<name>/, one result directory per sweep)
#   bench/<name>.json  Google Benchmark JSON (context: commit, date)
#   compare.md, compare.json, bench_compare_<name>.md|json   against the baseline (if any)
#   report/            adaptbench report (when the binary has it)
#   nightly.json       commit, date, subject, sweep, baseline, exit codes; written last: an
#                      entry without it is incomplete and neither a baseline nor in the history
# The history page (adaptbench history) goes to HISTORY/page/index.html.
set -euo pipefail
caller=$(pwd)
cd "$(dirname "$0")/.."
root=$(pwd)
# relative paths in the arguments and variables are the caller's
rel() { if [[ -z $1 || $1 == /* ]]; then echo "$1"; else echo "$caller/$1"; fi; }

read -r -a sweeps <<<"${SWEEP:-assets/sweeps/nightly.json assets/sweeps/compare-all-nightly.json}"
sweeps_given=()
history=${HISTORY:-out/history}
jobs=${JOBS:-}
reps=${BENCH_REPS:-10}
min_time=${BENCH_MIN_TIME:-0.2}
bench_filter=${BENCH_FILTER:-}
baseline=${BASELINE:-}
slurm_shards=${SLURM_SHARDS:-}
skip_build=${SKIP_BUILD:-0}
build=${BUILD_DIR:-$root/build/release}
compare_opts=()
while (($#)); do
  case $1 in
    --sweep) sweeps_given+=("$2"); shift 2 ;;
    --history) history=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --repetitions) reps=$2; shift 2 ;;
    --min-time) min_time=$2; shift 2 ;;
    --bench-filter) bench_filter=$2; shift 2 ;;
    --baseline) baseline=$2; shift 2 ;;
    --slurm) slurm_shards=$2; shift 2 ;;
    --skip-build) skip_build=1; shift ;;
    --alpha | --min-effect) compare_opts+=("$1" "$2"); shift 2 ;;
    -h | --help) sed -n '2,37p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "nightly: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
((${#sweeps_given[@]})) && sweeps=("${sweeps_given[@]}")
((${#sweeps[@]})) || { echo "nightly: no sweep given" >&2; exit 2; }
for i in "${!sweeps[@]}"; do
  sweeps[i]=$(rel "${sweeps[i]}")
  [[ -f ${sweeps[i]} ]] || { echo "nightly: ${sweeps[i]}: no such sweep file" >&2; exit 2; }
done
history=$(rel "$history"); baseline=$(rel "$baseline"); build=$(rel "$build")
[[ $reps =~ ^[1-9][0-9]*$ ]] || { echo "nightly: --repetitions must be a positive integer, got '$reps'" >&2; exit 2; }

# the build
if [[ $skip_build != 1 ]]; then
  ci/setup.sh
  ci/build.sh release
fi
bin=$build/src/app/adaptbench
[[ -x $bin ]] || { echo "nightly: $bin missing (build the release preset)" >&2; exit 2; }

# this run's entry
commit=$(git rev-parse HEAD 2>/dev/null || echo unknown)
dirty=false
[[ -n $(git status --porcelain --untracked-files=no 2>/dev/null) ]] && dirty=true
subject=$(git log -1 --format=%s 2>/dev/null || echo "")
commit_date=$(git log -1 --format=%cI 2>/dev/null || echo "")
stamp=$(date -u +%Y%m%dT%H%M%SZ)
iso=$(date -u +%Y-%m-%dT%H:%M:%SZ)
mkdir -p "$history"
history=$(cd "$history" && pwd)
entry=$history/${stamp}_${commit:0:12}
mkdir -p "$entry/bench"
echo "nightly: $entry (commit ${commit:0:12}$([[ $dirty == true ]] && echo ", dirty"))"

# the baseline: the latest complete entry before this one
if [[ -z $baseline ]]; then
  for d in $(ls -1d "$history"/*_*/ 2>/dev/null | sort -r); do
    d=${d%/}
    [[ $d == "$entry" ]] && continue
    if [[ -f $d/nightly.json && -d $d/results ]]; then
      baseline=$d
      break
    fi
  done
fi
[[ -n $baseline ]] && echo "nightly: baseline $baseline" || echo "nightly: no earlier nightly; no baseline"

# the sweeps (exit 1: some cell failed, recorded in the results); one sweep runs into results/,
# several into parts/<name>/, merged into results/
sweep_code=0
set +e
run_sweep() {  # run_sweep SWEEP OUT [SLURM_DIR]
  local code
  if [[ -n $slurm_shards ]]; then
    read -r -a slurm_args <<<"${SLURM_ARGS:-}"
    ci/slurm/submit.sh --sweep "$1" --out "$3" --shards "$slurm_shards" --bin "$bin" \
      --wait -- "${slurm_args[@]}"
    code=$?
    [[ -d $3/results ]] && mv "$3/results" "$2"
  else
    run_args=(--sweep "$1" --out "$2")
    [[ -n $jobs ]] && run_args+=(--jobs "$jobs")
    "$bin" run "${run_args[@]}"
    code=$?
  fi
  return "$code"
}
if ((${#sweeps[@]} == 1)); then
  run_sweep "${sweeps[0]}" "$entry/results" "$entry/slurm"
  sweep_code=$?
else
  parts=()
  for s in "${sweeps[@]}"; do
    name=$(basename "$s" .json)
    echo "nightly: sweep $s"
    run_sweep "$s" "$entry/parts/$name" "$entry/slurm-$name"
    code=$?
    ((code > sweep_code)) && sweep_code=$code
    if ((code >= 2)) || [[ ! -f $entry/parts/$name/summary.json ]]; then
      echo "nightly: the sweep $s did not run (exit $code)" >&2
      exit 2
    fi
    parts+=("$entry/parts/$name")
  done
  "$bin" merge "${parts[@]}" --out "$entry/results" ||
    { echo "nightly: merging the sweeps' results failed" >&2; exit 2; }
fi
set -e
if ((sweep_code >= 2)) || [[ ! -f $entry/results/summary.json ]]; then
  echo "nightly: the sweep did not run (exit $sweep_code)" >&2
  exit 2
fi

# the microbenchmarks, with the commit in their context
bench_names=()
for b in "$build"/bench/*_bench; do
  [[ -x $b ]] || continue
  name=$(basename "$b")
  args=(--benchmark_repetitions="$reps" --benchmark_min_time="$min_time"
        --benchmark_format=json --benchmark_out="$entry/bench/$name.json" --benchmark_out_format=json
        --benchmark_context=commit="$commit" --benchmark_context=date="$iso"
        --benchmark_context=dirty="$dirty")
  [[ -n $bench_filter ]] && args+=(--benchmark_filter="$bench_filter")
  echo "nightly: $name ($reps repetitions)"
  (cd "$root" && "$b" "${args[@]}" >/dev/null) || { echo "nightly: $name failed" >&2; exit 2; }
  if [[ ! -s $entry/bench/$name.json ]]; then
    echo "nightly: $name: no benchmark matched '$bench_filter'"
    rm -f "$entry/bench/$name.json"
    continue
  fi
  bench_names+=("$name")
done

# the comparison with the baseline
regression=0
results_code=null
declare -A bench_codes=()
if [[ -n $baseline ]]; then
  set +e
  "$bin" compare "$baseline/results" "$entry/results" "${compare_opts[@]}" --format json --out "$entry/compare.json" >/dev/null
  "$bin" compare "$baseline/results" "$entry/results" "${compare_opts[@]}" --format markdown --out "$entry/compare.md" >/dev/null
  "$bin" compare "$baseline/results" "$entry/results" "${compare_opts[@]}"
  results_code=$?
  set -e
  ((results_code >= 2)) && { echo "nightly: compare failed (exit $results_code)" >&2; exit 2; }
  ((results_code == 1)) && regression=1
  for name in "${bench_names[@]}"; do
    [[ -f $baseline/bench/$name.json ]] || { echo "nightly: no $name in the baseline"; continue; }
    set +e
    bargs=(--bench "$baseline/bench/$name.json" "$entry/bench/$name.json" --counter items_per_second
           --fdr "${compare_opts[@]}")
    "$bin" compare "${bargs[@]}" --format json --out "$entry/bench_compare_$name.json" >/dev/null
    "$bin" compare "${bargs[@]}" --format markdown --out "$entry/bench_compare_$name.md" >/dev/null
    "$bin" compare "${bargs[@]}"
    code=$?
    set -e
    ((code >= 2)) && { echo "nightly: bench compare failed (exit $code)" >&2; exit 2; }
    ((code == 1)) && regression=1
    bench_codes[$name]=$code
  done
fi

# the report, when the binary has the command
report_code=null
if "$bin" report --help >/dev/null 2>&1; then
  report_args=("$entry/results" --out "$entry/report")
  [[ -n $baseline ]] && report_args+=(--baseline "$baseline/results")
  set +e
  "$bin" report "${report_args[@]}"
  report_code=$?
  set -e
  ((report_code != 0)) && echo "nightly: the report failed (exit $report_code)" >&2
else
  echo "nightly: this adaptbench has no report command; no report written"
fi

# the entry is complete: nightly.json last (written atomically)
bench_codes_text=$(for n in "${!bench_codes[@]}"; do printf '%s=%s\n' "$n" "${bench_codes[$n]}"; done)
N_COMMIT=$commit N_DIRTY=$dirty N_SUBJECT=$subject N_COMMIT_DATE=$commit_date N_DATE=$iso \
N_SWEEP="${sweeps[*]}" N_BASELINE=$([[ -n $baseline ]] && basename "$baseline") N_SWEEP_EXIT=$sweep_code \
N_COMPARE_EXIT=$results_code N_BENCH_CODES=$bench_codes_text N_REPORT_EXIT=$report_code \
N_REGRESSION=$regression N_BENCH="${bench_names[*]}" python3 - "$entry/nightly.json" <<'PY'
import json, os, sys
e = os.environ
code = lambda v: None if v in ("", "null") else int(v)
doc = {
    "schema_version": 1,
    "commit": e["N_COMMIT"], "dirty": e["N_DIRTY"] == "true", "subject": e["N_SUBJECT"],
    "commit_date": e["N_COMMIT_DATE"] or None, "date": e["N_DATE"], "sweep": e["N_SWEEP"],
    "baseline": e["N_BASELINE"] or None, "sweep_exit": code(e["N_SWEEP_EXIT"]),
    "compare_exit": code(e["N_COMPARE_EXIT"]),
    "bench_compare_exit": {k: int(v) for k, v in
                           (l.split("=") for l in e["N_BENCH_CODES"].splitlines() if l)},
    "report_exit": code(e["N_REPORT_EXIT"]), "regression": e["N_REGRESSION"] == "1",
    "bench": ["bench/%s.json" % n for n in e["N_BENCH"].split()],
}
tmp = sys.argv[1] + ".tmp"
with open(tmp, "w") as f:
    json.dump(doc, f, indent=1)
os.replace(tmp, sys.argv[1])
PY

# the history page
if "$bin" history --help >/dev/null 2>&1; then
  "$bin" history "$history" --out "$history/page" || echo "nightly: the history page failed" >&2
fi

echo "nightly: entry $entry"
if ((sweep_code != 0)); then
  echo "nightly: some cells failed (adaptbench run exit $sweep_code)" >&2
  exit 1
fi
if ((regression)); then
  echo "nightly: REGRESSION against $(basename "$baseline")" >&2
  exit 1
fi
if [[ $report_code != null && $report_code != 0 ]]; then exit 2; fi
echo "nightly: no regression"
