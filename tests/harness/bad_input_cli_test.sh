#!/usr/bin/env bash
# The bad-input corpus through the real CLI: sweep files (tests/testdata/sweeps/bad_input/) a
# careless or hostile user could write — keys given twice, payload and robot names that are
# paths out of the tree, counts the machine cannot hold, durations that overflow a step count,
# a URDF mass "nan" — each exits 2 naming the file and the field, and writes nothing.
#
# usage: bad_input_cli_test.sh ADAPTBENCH SOURCE_DIR WORK_DIR
set -uo pipefail

bin=$1
src=$2
work=$3
corpus=$src/tests/testdata/sweeps/bad_input
rm -rf "$work"
mkdir -p "$work"
source "$src/tests/cli_lib.sh"

# expect_bad FILE PATTERN: running the sweep FILE exits 2, its stderr holds "FILE: PATTERN"
# (fixed string) and no result directory is created
expect_bad() {
  local file=$1 pattern=$2
  local out=$work/out
  "$bin" run --sweep "$file" --out "$out" --jobs 1 >"$work/stdout" 2>"$work/stderr"
  local got=$?
  if [[ $got -ne 2 ]]; then
    fail "$(basename "$file") exited $got, expected 2; stderr: $(cat "$work/stderr")"
  elif ! grep -qF -- "$file: $pattern" "$work/stderr"; then
    fail "$(basename "$file"): stderr lacks '$file: $pattern': $(cat "$work/stderr")"
  fi
  [[ -e $out ]] && fail "$(basename "$file") created $out"
  rm -rf "$out"
}

# --- duplicate keys: the key's path and both lines
expect_bad "$corpus/duplicate_key.json" 'seeds: duplicate key "seeds" (line 3 and line 4)'
expect_bad "$corpus/duplicate_nested_key.json" \
  'loads[0].payload.mass: duplicate key "mass" (line 3 and line 4)'

# --- names resolve inside the assets folder; a path is relative, without '..'
expect_bad "$corpus/payload_absolute.json" "loads[0].payload: '/etc/passwd': an absolute path is not allowed"
expect_bad "$corpus/load_dotdot.json" "loads[0]: '../../../../../../tmp/x.json': '..' is not allowed"
expect_bad "$corpus/reference_load_path.json" \
  "methods[0].params.reference_loads[0]: '/etc/passwd': an absolute path is not allowed"
expect_bad "$corpus/robot_absolute.json" "robots[0]: '/etc/hostname.urdf': an absolute path is not allowed"
grep -q "root:" "$work/stderr" && fail "a message echoes a system file"

# --- counts the machine cannot hold: refused at parse time, naming the field
expect_bad "$corpus/huge_iterations.json" "episode.iterations: the test episode of 4e+12 control steps"
expect_bad "$corpus/huge_iterations_2e9.json" "episode.iterations: must be at most 1000000000, got 2000000000"
expect_bad "$corpus/huge_training_iterations.json" "episode.training_iterations: a training phase of 4e+12 control steps"
expect_bad "$corpus/huge_period.json" "robots[0].period: a trajectory period of 1e+15 control steps"
expect_bad "$corpus/huge_method_training_iterations.json" "methods[0].params.training_iterations: "

# --- durations counted in control steps: within a step and the span they divide
expect_bad "$corpus/pidm_update_interval.json" \
  "methods[0].params.update_interval: 3e+06 s is longer than the test episode (80 s)"
expect_bad "$corpus/spgp_test_sample_interval.json" \
  "methods[0].params.sample_interval: 1e+06 s is longer than a recorded phase"
expect_bad "$corpus/switch_interval.json" "loads[0].switch_interval: 1e+06 s is longer than the test episode"
expect_bad "$corpus/adaptation_window.json" "episode.adaptation_window: 1e+12 s is longer than the test episode"
expect_bad "$corpus/augmented_pd_iterations.json" \
  "methods[0].params.training_pd_iterations: 100 periods of PD are more than the training phase's 1"

# --- a URDF mass "nan" is reported as such, with the sweep file
sed '0,/<mass value="2.0"\/>/s//<mass value="nan"\/>/' "$src/assets/robots/arm3.urdf" >"$work/nan_arm.urdf"
cat >"$work/nan_mass.json" <<'EOF'
{"name": "nan", "robots": [{"urdf": "nan_arm.urdf"}], "methods": ["pd"], "loads": ["static_1kg"],
 "noise": [0], "seeds": [1]}
EOF
expect_bad "$work/nan_mass.json" "robots[0].urdf: $work/nan_arm.urdf: link 'upper_arm'.inertial.mass"
grep -qF "inertial.mass: must be a finite number, got 'nan'" "$work/stderr" ||
  fail "the nan mass is not reported as nan: $(cat "$work/stderr")"
grep -qF "got 0" "$work/stderr" && fail "the nan mass is reported as 0"

if [[ $failures -gt 0 ]]; then
  echo "$failures failure(s)" >&2
  exit 1
fi
echo "bad-input corpus: all refused"
