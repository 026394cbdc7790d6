#!/usr/bin/env bash
# Submits a sweep to Slurm as a job array, one task per shard, plus a dependent merge-and-report
# job (ci/slurm/shard.sbatch, ci/slurm/merge.sbatch).
#
# usage: ci/slurm/submit.sh --sweep FILE --out DIR [--shards N] [--cpus C] [--baseline DIR]
#                           [--bin ADAPTBENCH] [--wait] [-- SBATCH_OPTIONS...]
#   --sweep FILE     the sweep file (default assets/sweeps/nightly.json)
#   --out DIR        the run's directory on a file system all nodes see: shards/<i>/,
#                    results/ (merged), compare.md, report/ and the jobs' logs go there
#   --shards N       array tasks (default 8)
#   --cpus C         CPUs per task, passed to --jobs (default 2)
#   --baseline DIR   a result directory to compare the merged results with (merge exits 1 on
#                    a regression)
#   --bin PATH       the adaptbench binary (default build/release/src/app/adaptbench)
#   --wait           block until the merge job ends and exit with its exit code
#   after --, options for both sbatch calls (--partition, --account, --time, --qos, ...)
# Prints the array's and the merge job's ids. Paths are made absolute: the jobs run elsewhere.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
sweep=$root/assets/sweeps/nightly.json
out=
shards=8
cpus=2
baseline=
bin=$root/build/release/src/app/adaptbench
wait=0
extra=()
while (($#)); do
  case $1 in
    --sweep) sweep=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --shards) shards=$2; shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --baseline) baseline=$2; shift 2 ;;
    --bin) bin=$2; shift 2 ;;
    --wait) wait=1; shift ;;
    --) shift; extra=("$@"); break ;;
    -h | --help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "submit.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [[ -z $out ]]; then echo "submit.sh: --out is required" >&2; exit 2; fi
if ! [[ $shards =~ ^[1-9][0-9]*$ ]]; then echo "submit.sh: --shards must be a positive integer, got '$shards'" >&2; exit 2; fi
if ! [[ $cpus =~ ^[1-9][0-9]*$ ]]; then echo "submit.sh: --cpus must be a positive integer, got '$cpus'" >&2; exit 2; fi
[[ -f $sweep ]] || { echo "submit.sh: $sweep: no such sweep file" >&2; exit 2; }
[[ -x $bin ]] || { echo "submit.sh: $bin: no adaptbench binary (build the release preset)" >&2; exit 2; }
if [[ -n $baseline && ! -d $baseline ]]; then echo "submit.sh: $baseline: no such baseline directory" >&2; exit 2; fi
mkdir -p "$out/logs"
abs() { (cd "$(dirname "$1")" && echo "$(pwd)/$(basename "$1")"); }
out=$(cd "$out" && pwd)
sweep=$(abs "$sweep")
bin=$(abs "$bin")
[[ -n $baseline ]] && baseline=$(cd "$baseline" && pwd)

export ADB_BIN=$bin ADB_SWEEP=$sweep ADB_OUT=$out ADB_SHARDS=$shards ADB_BASELINE=$baseline
export ADB_ASSETS=${ADB_ASSETS:-$root/assets}
array=$(sbatch --parsable --export=ALL --array="0-$((shards - 1))" --cpus-per-task="$cpus" \
  --chdir="$out" --output="$out/logs/shard-%A_%a.out" "${extra[@]}" "$here/shard.sbatch")
array=${array%%;*}
wait_flag=()
((wait)) && wait_flag=(--wait)
echo "submitted shards: job array $array (${shards} tasks)"
echo "merge job after the array (afterany:$array); output in $out/logs/"
set +e
merge=$(sbatch --parsable --export=ALL --dependency="afterany:$array" --kill-on-invalid-dep=yes \
  --chdir="$out" --output="$out/logs/merge-%j.out" "${wait_flag[@]}" "${extra[@]}" "$here/merge.sbatch")
code=$?
set -e
echo "merge job: ${merge%%;*}"
if ((wait)); then
  echo "merge job ended with exit $code; merged results in $out/results"
  exit "$code"
fi
((code == 0)) || exit "$code"
