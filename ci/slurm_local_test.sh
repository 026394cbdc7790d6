#!/usr/bin/env bash
# Tests ci/slurm/ for real on a one-node Slurm cluster on this machine: installs Debian's
# slurm-wlm and munge when missing, starts munged, slurmctld and slurmd on 127.0.0.1 with a
# minimal slurm.conf in a private directory, submits a sweep as a job array of 3 shards plus the
# dependent merge job (ci/slurm/submit.sh --wait), runs the same sweep locally and checks that
# the merged result equals the local one: the same cell ids, and per cell the same status and
# metrics. Stops the daemons it started. Needs root (the daemons run as root here).
#
# usage: ci/slurm_local_test.sh [--sweep FILE] [--shards N] [--work DIR] [--bin ADAPTBENCH]
#                               [--keep] [--no-install] [--with-nightly]
#   defaults: assets/sweeps/smoke.json, 3 shards, work directory out/slurm_test, the release
#   build's adaptbench; --no-install skips (exit 77) instead of installing missing packages;
#   --with-nightly also runs ci/nightly.sh --slurm on the cluster (the sweep, one benchmark)
# exit 0 equal, 1 different or a job failed, 2 the cluster could not be set up, 77 skipped
# (not root, or packages missing with --no-install). Runs one at a time on a machine (a lock
# in /tmp): the test cluster's ports are fixed.
set -euo pipefail
caller=$(pwd)
cd "$(dirname "$0")/.."
root=$(pwd)
# relative paths in the arguments are the caller's
rel() { if [[ $1 == /* ]]; then echo "$1"; else echo "$caller/$1"; fi; }
sweep=assets/sweeps/smoke.json
shards=3
work=out/slurm_test
keep=0
install=1
with_nightly=0
bin=$root/build/release/src/app/adaptbench
while (($#)); do
  case $1 in
    --sweep) sweep=$(rel "$2"); shift 2 ;;
    --shards) shards=$2; shift 2 ;;
    --work) work=$(rel "$2"); shift 2 ;;
    --keep) keep=1; shift ;;
    --bin) bin=$(rel "$2"); shift 2 ;;
    --no-install) install=0; shift ;;
    --with-nightly) with_nightly=1; shift ;;
    *) echo "slurm_local_test.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
start=$(date +%s)
[[ -x $bin ]] || { echo "slurm_local_test: build the release preset first ($bin missing)" >&2; exit 2; }
if [[ $(id -u) -ne 0 ]]; then echo "slurm_local_test: skipped: must run as root" >&2; exit 77; fi

# the packages
missing=()
for p in slurm-wlm munge; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})) && ((!install)); then
  echo "slurm_local_test: skipped: ${missing[*]} not installed (run ci/slurm_local_test.sh without --no-install)" >&2
  exit 77
fi
if ((${#missing[@]})); then
  echo "slurm_local_test: installing ${missing[*]}" >&2
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}" >&2 ||
    { apt-get update -q >&2 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}" >&2; }
fi

# one test cluster at a time on this machine
exec 9>/tmp/adaptbench-slurm-test.lock
flock -w 600 9 || { echo "slurm_local_test: another run holds /tmp/adaptbench-slurm-test.lock" >&2; exit 2; }
rm -rf "$work"
mkdir -p "$work"
work=$(cd "$work" && pwd)
conf_dir=$work/slurm
mkdir -p "$conf_dir/state" "$conf_dir/spool"
export SLURM_CONF=$conf_dir/slurm.conf
pids=()
cleanup() {
  # stop only the daemons started here, by their pid files
  for f in "$conf_dir/slurmd.pid" "$conf_dir/slurmctld.pid" "$conf_dir/munge/munged.pid"; do
    [[ -f $f ]] && kill "$(cat "$f")" 2>/dev/null || true
  done
  if ((!keep)); then rm -rf "$work/local" "$work/run/shards"; fi
}
trap cleanup EXIT

# munge: its own socket, key and pid file, so a system munged is left alone
munge_dir=$conf_dir/munge
mkdir -p "$munge_dir"
chown munge:munge "$munge_dir" 2>/dev/null || true
[[ -f /etc/munge/munge.key ]] || { mungekey --create 2>/dev/null || /usr/sbin/create-munge-key -f; }
socket=$munge_dir/munge.socket
runuser -u munge -- /usr/sbin/munged --socket="$socket" --pid-file="$munge_dir/munged.pid" \
  --log-file="$munge_dir/munged.log" --seed-file="$munge_dir/munged.seed" ||
  { echo "slurm_local_test: munged did not start: $(cat "$munge_dir/munged.log" 2>/dev/null)" >&2; exit 2; }

# slurm.conf: this node as slurmd -C reports it, on 127.0.0.1, ports away from the defaults
node=$(slurmd -C | head -1)
node_name=$(sed -E 's/^NodeName=([^ ]+).*/\1/' <<<"$node")
cat >"$SLURM_CONF" <<CONF
ClusterName=adblocal
SlurmctldHost=$node_name(127.0.0.1)
SlurmctldPort=26817
SlurmdPort=26818
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$conf_dir/state
SlurmdSpoolDir=$conf_dir/spool
SlurmctldPidFile=$conf_dir/slurmctld.pid
SlurmdPidFile=$conf_dir/slurmd.pid
SlurmctldLogFile=$conf_dir/slurmctld.log
SlurmdLogFile=$conf_dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SlurmdTimeout=60
MinJobAge=600
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=local Nodes=$node_name Default=YES MaxTime=INFINITE State=UP
CONF
/usr/sbin/slurmctld -f "$SLURM_CONF" || { echo "slurm_local_test: slurmctld did not start" >&2; cat "$conf_dir/slurmctld.log" >&2; exit 2; }
/usr/sbin/slurmd -f "$SLURM_CONF" -N "$node_name" || { echo "slurm_local_test: slurmd did not start" >&2; cat "$conf_dir/slurmd.log" >&2; exit 2; }
for ((t = 0; t < 60; t++)); do
  state=$(sinfo -h -N -o '%T' 2>/dev/null | head -1 || true)
  [[ $state == idle* || $state == mixed* ]] && break
  sleep 1
done
if [[ $state != idle* && $state != mixed* ]]; then
  echo "slurm_local_test: the node is not idle after 60 s (state '$state')" >&2
  tail -20 "$conf_dir/slurmctld.log" "$conf_dir/slurmd.log" >&2
  exit 2
fi
echo "slurm_local_test: cluster up ($node_name, $(sinfo -h -o '%C' | head -1) CPUs A/I/O/T) after $(($(date +%s) - start)) s"

# the sweep as a job array plus the merge job, and the same sweep locally
set +e
ci/slurm/submit.sh --sweep "$sweep" --out "$work/run" --shards "$shards" --cpus 1 --bin "$bin" --wait
code=$?
set -e
if ((code != 0)); then
  echo "slurm_local_test: the merge job exited $code" >&2
  tail -n 20 "$work"/run/logs/*.out >&2 || true
  exit 1
fi
"$bin" run --sweep "$sweep" --out "$work/local" --jobs 2 --no-render 2>/dev/null >/dev/null

# the merged result against the local run: ids, status and metrics per cell
python3 - "$work/local" "$work/run/results" "$shards" <<'PY'
import json, pathlib, sys
local, merged, shards = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), int(sys.argv[3])
def cells(d):
    return {p.stem: json.loads(p.read_text()) for p in (d / "cells").glob("*.json")}
a, b = cells(local), cells(merged)
problems = []
if set(a) != set(b):
    problems.append(f"cell ids differ: only local {sorted(set(a) - set(b))}, only merged {sorted(set(b) - set(a))}")
for cid in sorted(set(a) & set(b)):
    for key in ["status", "metrics", "labels", "seed", "config"]:
        if a[cid][key] != b[cid][key]:
            problems.append(f"cell {cid}: {key} differs")
sweep = json.loads((merged / "sweep.json").read_text())
if len(sweep.get("merged_from", [])) != shards:
    problems.append(f"merged from {len(sweep.get('merged_from', []))} directories, expected {shards}")
if not a:
    problems.append("the local run has no cells")
for p in problems:
    print("slurm_local_test: FAIL:", p, file=sys.stderr)
if problems:
    sys.exit(1)
print(f"slurm_local_test: {len(a)} cells of the merged {shards}-shard Slurm run equal the local run (status, metrics, labels, seed, config)")
PY

# the nightly with its sweep on the cluster
if ((with_nightly)); then
  build=$(dirname "$(dirname "$(dirname "$bin")")")
  set +e
  SWEEP=$sweep HISTORY=$work/history SKIP_BUILD=1 BUILD_DIR=$build BENCH_REPS=2 BENCH_MIN_TIME=0.005 \
    BENCH_FILTER='BM_SimForwardKinematics/3' ci/nightly.sh --slurm "$shards" >"$work/nightly.log" 2>&1
  code=$?
  set -e
  entry=$(ls -1d "$work"/history/*_*/ | head -1)
  if ((code != 0)) || [[ ! -f $entry/nightly.json ]] ||
     [[ $(ls "$entry/results/cells" | wc -l) -ne $(ls "$work/local/cells" | wc -l) ]]; then
    echo "slurm_local_test: FAIL: ci/nightly.sh --slurm $shards exited $code" >&2
    tail -20 "$work/nightly.log" >&2
    exit 1
  fi
  echo "slurm_local_test: ci/nightly.sh --slurm $shards wrote $entry with $(ls "$entry/results/cells" | wc -l) cells"
fi
echo "slurm_local_test: passed in $(($(date +%s) - start)) s"
