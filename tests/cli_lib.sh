# Shared by the CLI test scripts (source it after setting `work`): `fail` counts a failure in
# `failures`; `expect` runs a command with its output in $work/stdout and $work/stderr.

failures=0

fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}

# expect CODE PATTERN CMD...: CMD exits with CODE and its stderr contains PATTERN (fixed string)
expect() {
  local code=$1 pattern=$2
  shift 2
  "$@" >"$work/stdout" 2>"$work/stderr"
  local got=$?
  if [[ $got -ne $code ]]; then
    fail "$* exited $got, expected $code; stderr: $(cat "$work/stderr")"
  elif [[ -n $pattern ]] && ! grep -qF -- "$pattern" "$work/stderr"; then
    fail "$*: stderr lacks '$pattern': $(cat "$work/stderr")"
  fi
}
