#!/usr/bin/env bash
# The result store survives SIGKILL: `run` of the smoke sweep is killed at 10 random points (each
# a --resume of the last); after every kill each row of results.sqlite has its valid cell file,
# and after the final --resume rows and valid cell files agree one to one (check_store.py).
#
# usage: store_kill_test.sh ADAPTBENCH SOURCE_DIR WORK_DIR [SEED]
set -uo pipefail

bin=$1
src=$2
work=$3
seed=${4:-$(date +%s)}
# the number of kills (ADB_STORE_KILLS: fewer under the sanitizers, where a run takes ten times
# as long and each kill runs the same code)
kills=${ADB_STORE_KILLS:-10}
out=$work/killed
rm -rf "$work"
mkdir -p "$work"
failures=0
fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}
check=$src/tests/results/check_store.py
sweep=$src/assets/sweeps/smoke.json
echo "store_kill_test: seed $seed" >&2

# the delays: uniform over the time a whole run of the sweep takes
start=$(date +%s.%N)
"$bin" run --sweep "$sweep" --out "$work/whole" --jobs 2 >/dev/null 2>&1 || fail "the whole run failed"
span=$(python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$start" "$(date +%s.%N)")
delays=$(python3 -c "import random, sys; r = random.Random(int(sys.argv[1]));
print(' '.join(f'{r.uniform(0.05, float(sys.argv[2])):.3f}' for _ in range(int(sys.argv[3]))))" \
  "$seed" "$span" "$kills")

resume=()
for delay in $delays; do
  "$bin" run --sweep "$sweep" --out "$out" --jobs 2 "${resume[@]}" >/dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  resume=(--resume)
  if [[ -f $out/results.sqlite ]]; then
    python3 "$check" "$out" --subset >/dev/null || fail "after a kill at ${delay} s: a row without its cell"
  fi
done
"$bin" run --sweep "$sweep" --out "$out" --jobs 2 --resume >"$work/stdout" 2>"$work/stderr" ||
  fail "the final --resume failed: $(cat "$work/stderr")"
python3 "$check" "$out" || fail "after --resume the store and the cell files disagree"
python3 "$check" "$work/whole" || fail "the whole run's store and cell files disagree"
# the window between a cell's files and its row is short: a kill inside it, made by hand (a row
# deleted), and a cell file lost after its row was put; --resume repairs both
python3 - "$out" <<'PY'
import sqlite3, sys
db = sqlite3.connect(f"{sys.argv[1]}/results.sqlite")
(victim,) = db.execute("SELECT id FROM cells ORDER BY id LIMIT 1").fetchone()
for t, col in (("metrics", "cell_id"), ("iteration_metrics", "cell_id"), ("segment_metrics", "cell_id"), ("cells", "id")):
    db.execute(f"DELETE FROM {t} WHERE {col} = ?", (victim,))
db.commit()
PY
lost=$(ls "$out/cells" | grep '\.json$' | sed -n 2p)  # not the cell whose row was deleted
rm "$out/cells/$lost"
python3 "$check" "$out" >/dev/null 2>&1 && fail "check_store.py does not see a missing row or a lost file"
"$bin" run --sweep "$sweep" --out "$out" --jobs 2 --resume >"$work/stdout" 2>"$work/stderr" ||
  fail "--resume after a lost row failed: $(cat "$work/stderr")"
python3 "$check" "$out" || fail "after --resume of a lost row and a lost file the store and the cell files disagree"
# and the same rows as the run that was never killed (except when and how long)
python3 - "$work/whole" "$out" <<'PY' || fail "the resumed store differs from the whole run's"
import sqlite3, sys
def rows(d):
    db = sqlite3.connect(f"{d}/results.sqlite")
    cells = sorted(db.execute("SELECT id, robot, method, method_label, load, noise, seed, status, "
                              "config_hash, series_bytes, series_crc32 FROM cells"))
    metrics = sorted(db.execute("SELECT * FROM metrics"), key=repr)
    return cells, metrics
a, b = rows(sys.argv[1]), rows(sys.argv[2])
assert a == b, "differ"
assert len(a[0]) >= 8, len(a[0])
PY

if ((failures)); then
  echo "store_kill_test: $failures failures (seed $seed)" >&2
  exit 1
fi
echo "store_kill_test: all passed" >&2
rm -rf "$work"
