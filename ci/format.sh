#!/usr/bin/env bash
# Applies the repository's .clang-format to the C++ sources, or checks them (--check: lists the
# files that differ and exits 1). The files are the tracked *.h and *.cc under src, bench, tests.
#   ci/format.sh           reformat in place
#   ci/format.sh --check   check only (CI)
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-fix}
if ! command -v clang-format >/dev/null; then
  echo "format: clang-format is missing (ci/setup.sh installs it)" >&2
  exit 2
fi
mapfile -t files < <(git ls-files -- 'src/*.h' 'src/*.cc' 'bench/*.h' 'bench/*.cc' 'tests/*.h' 'tests/*.cc')
case $mode in
  fix)
    clang-format -i --style=file "${files[@]}"
    ;;
  --check)
    bad=()
    for f in "${files[@]}"; do
      if ! clang-format --style=file --dry-run --Werror "$f" >/dev/null 2>&1; then bad+=("$f"); fi
    done
    if ((${#bad[@]})); then
      echo "format: ${#bad[@]} file(s) differ from .clang-format (run ci/format.sh):" >&2
      printf '  %s\n' "${bad[@]}" >&2
      exit 1
    fi
    echo "format: ${#files[@]} files match .clang-format ($(clang-format --version | head -1))" >&2
    ;;
  *)
    echo "usage: ci/format.sh [--check]" >&2
    exit 2
    ;;
esac
