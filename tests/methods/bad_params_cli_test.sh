#!/usr/bin/env bash
# Tests for the multi-model, em-separation and load-estimation parameter checks through the real CLI: a bad
# parameter in a sweep file exits 2 and names the file and the JSON path; nothing is written.
#
# usage: bad_params_cli_test.sh ADAPTBENCH SOURCE_DIR WORK_DIR
set -uo pipefail

bin=$1
src=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
failures=0

# expect PATTERN SWEEP_JSON: running the sweep exits 2 with PATTERN (fixed string) on stderr
expect_bad() {
  local pattern=$1 body=$2
  local file=$work/bad.json
  printf '%s\n' "$body" >"$file"
  "$bin" run --sweep "$file" --out "$work/out" >"$work/stdout" 2>"$work/stderr"
  local got=$?
  if [[ $got -ne 2 ]]; then
    echo "FAIL: exit $got, expected 2, for $body: $(cat "$work/stderr")" >&2
    failures=$((failures + 1))
  elif ! grep -qF -- "$file: $pattern" "$work/stderr"; then
    echo "FAIL: stderr lacks '$file: $pattern': $(cat "$work/stderr")" >&2
    failures=$((failures + 1))
  fi
  if [[ -e $work/out ]]; then
    echo "FAIL: bad input created $work/out" >&2
    failures=$((failures + 1))
  fi
}

head='"robots": ["arm3"], "loads": ["switch_2"], "noise": [0], "seeds": [1]'
expect_bad 'methods[1].params.stay_probability: must be in [0, 1], got 1.5' \
  "{$head, \"methods\": [\"pd\", {\"name\": \"multi-model\", \"params\": {\"stay_probability\": 1.5}}]}"
expect_bad 'methods[0].params.sigma: must be positive, got -0.2' \
  "{$head, \"methods\": [{\"name\": \"em-separation\", \"params\": {\"sigma\": -0.2}}]}"
expect_bad 'methods[0].params.sigma: must be positive, got 0' \
  "{$head, \"methods\": [{\"name\": \"multi-model\", \"params\": {\"variance\": \"constant\", \"sigma\": 0}}]}"
expect_bad 'methods[0].params.variance: must be "lwpr" or "lwpr_pooled" or "constant", got "gaussian"' \
  "{$head, \"methods\": [{\"name\": \"multi-model\", \"params\": {\"variance\": \"gaussian\"}}]}"
expect_bad 'methods[0].params.em_iterations: must be at least 1, got 0' \
  "{$head, \"methods\": [{\"name\": \"em-separation\", \"params\": {\"em_iterations\": 0}}]}"

# load estimation: checks that need the robot run while the sweep is read
head='"robots": ["arm3"], "loads": ["paper001_random_load"], "noise": [0], "seeds": [1]'
expect_bad "methods[1].params: link: 'elbow' is not a link of the robot" \
  "{$head, \"methods\": [\"pd\", {\"name\": \"load-est\", \"params\": {\"link\": \"elbow\"}}]}"
expect_bad 'methods[0].params: reference_loads: 3 reference loads cannot determine 5 parameters' \
  "{$head, \"methods\": [{\"name\": \"load-est\", \"params\": {\"reference_loads\": [\"ref_load_a\", \"ref_load_b\", \"ref_load_c\"]}}]}"
expect_bad 'methods[0].params: dimensions: J = 5 is more than the 4 conditions' \
  "{$head, \"methods\": [{\"name\": \"pidm\", \"params\": {\"dimensions\": 5}}]}"
expect_bad 'methods[0].params.forgetting: must be in (0, 1], got 1.5' \
  "{$head, \"methods\": [{\"name\": \"pidm\", \"params\": {\"forgetting\": 1.5}}]}"
expect_bad 'methods[0].params.forgetting: must be in (0, 1], got 0' \
  "{$head, \"methods\": [{\"name\": \"adaptive-analytic\", \"params\": {\"estimator\": \"rls\", \"forgetting\": 0}}]}"
expect_bad "methods[0].params.reference_loads[1]: the same payload as methods[0].params.reference_loads[0]" \
  "{$head, \"methods\": [{\"name\": \"load-est-unlabeled\", \"params\": {\"reference_loads\": [\"ref_load_a\", {\"name\": \"again\", \"mass\": 0.5, \"com\": [0, 0, 0], \"inertia\": {\"sphere\": 0.04}}]}}]}"

# the replication sweeps parse (a bad path would exit 2 before any cell runs)
for s in paper000-fig6 paper000-em paper000-augmented paper000-augmented-discrete paper000-augmented-iiwa paper001-stationary paper001-nonstationary paper001-imperfect \
  paper001-unlabeled paper001-iiwa paper002; do
  "$bin" run --sweep "$src/assets/sweeps/$s.json" --out "$work/$s" --shard 99999/100000 >"$work/stdout" 2>"$work/stderr"
  got=$?
  if [[ $got -ne 0 ]]; then
    echo "FAIL: $s.json: exit $got: $(cat "$work/stderr")" >&2
    failures=$((failures + 1))
  fi
done

if [[ $failures -gt 0 ]]; then
  echo "$failures failure(s)" >&2
  exit 1
fi
echo "all bad-parameter checks passed"
