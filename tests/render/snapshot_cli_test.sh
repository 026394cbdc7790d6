#!/usr/bin/env bash
# Snapshots through the real CLI: `run` draws the selected cells and lists the files in their
# cell JSON, `--no-render` gives the same numbers without pictures, `--resume` keeps drawn cells
# and redraws a cell whose picture went missing, shards + merge carry the pictures along, bad
# snapshot settings exit 2, and `snapshot` draws one pose.
#
# usage: snapshot_cli_test.sh ADAPTBENCH SOURCE_DIR WORK_DIR
set -uo pipefail

bin=$1
src=$2
work=$3
sweep=$src/tests/testdata/sweeps/snapshots.json
rm -rf "$work"
mkdir -p "$work"
failures=0
fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}

# png_size FILE: "W H" from the PNG header
png_size() {
  python3 -c 'import struct,sys; d=open(sys.argv[1],"rb").read(24); assert d[:8]==b"\x89PNG\r\n\x1a\n"; print(*struct.unpack(">II", d[16:24]))' "$1"
}

# check_listed DIR: every cell's listed snapshots exist and have the sweep's size; prints the count
check_listed() {
  python3 - "$1" <<'PY'
import json, pathlib, struct, sys
d = pathlib.Path(sys.argv[1])
n = 0
for f in sorted((d / "cells").glob("*.json")):
    doc = json.loads(f.read_text())
    files = [s["file"] for s in doc.get("snapshots", [])] + ([doc["filmstrip"]] if "filmstrip" in doc else [])
    for rel in files:
        p = d / rel
        if not p.is_file():
            sys.exit(f"{f}: lists {rel}, missing")
        w, h = struct.unpack(">II", p.read_bytes()[16:24])
        if rel.endswith("filmstrip.png"):
            if h != 60 + 12:
                sys.exit(f"{rel}: height {h}")
        elif (w, h) != (160, 120):
            sys.exit(f"{rel}: size {w}x{h}")
    n += len(doc.get("snapshots", []))
print(n)
PY
}

# numbers DIR: the metrics and series of every cell, by id
numbers() {
  python3 -c '
import json, pathlib, sys
d = pathlib.Path(sys.argv[1])
sys.path.insert(0, sys.argv[2])
from read_series import load_series
print(json.dumps({f.stem: [json.loads(f.read_text())[k] for k in ("status", "metrics")] + [load_series(f)]
                  for f in sorted((d / "cells").glob("*.json"))}, sort_keys=True))' "$1" "$src/tests/results"
}

# --- a run with snapshots
"$bin" run --sweep "$sweep" --out "$work/drawn" --jobs 2 2>"$work/stderr" || fail "run with snapshots: $(cat "$work/stderr")"
count=$(check_listed "$work/drawn") || fail "drawn: $count"
[[ $count == 4 ]] || fail "expected 4 snapshots (start, end_of_learning, switch, end), got $count"
[[ $(ls "$work/drawn/snapshots" | wc -l) == 1 ]] || fail "only the lwpr cell should be drawn"
ls "$work/drawn/snapshots"/*/ | grep -qx "00_start.png" || fail "no 00_start.png"
ls "$work/drawn/snapshots"/*/ | grep -qx "02_switch.png" || fail "no 02_switch.png"
python3 "$src/tests/harness/validate_schema.py" "$work/drawn" || fail "drawn results fail the schema"

# --- --no-render: the same numbers, no pictures
"$bin" run --sweep "$sweep" --out "$work/plain" --no-render 2>/dev/null || fail "run --no-render"
[[ ! -e $work/plain/snapshots ]] || fail "--no-render wrote snapshots"
grep -q '"snapshots"' "$work"/plain/cells/*.json && fail "--no-render cells list snapshots"
[[ $(numbers "$work/drawn") == "$(numbers "$work/plain")" ]] || fail "rendering changed the numbers"

# --- resume keeps drawn cells (pictures untouched) and redraws a cell whose picture is missing
cell_dir=$(ls -d "$work"/drawn/snapshots/*)
before=$(stat -c %Y.%N "$cell_dir/03_end.png" 2>/dev/null || stat -c %Y "$cell_dir/03_end.png")
sleep 1
"$bin" run --sweep "$sweep" --out "$work/drawn" --resume 2>"$work/stderr" || fail "resume"
grep -q "2 kept from an earlier run" "$work/stderr" || fail "resume did not keep both cells: $(cat "$work/stderr")"
after=$(stat -c %Y.%N "$cell_dir/03_end.png" 2>/dev/null || stat -c %Y "$cell_dir/03_end.png")
[[ $before == "$after" ]] || fail "resume redrew a kept cell"
rm "$cell_dir/01_end_of_learning.png"
"$bin" run --sweep "$sweep" --out "$work/drawn" --resume 2>"$work/stderr" || fail "resume after a lost picture"
grep -q "1 kept from an earlier run" "$work/stderr" || fail "the cell with a lost picture was not re-run: $(cat "$work/stderr")"
[[ -f $cell_dir/01_end_of_learning.png ]] || fail "the lost picture was not redrawn"

# --- shards + merge carry the pictures
"$bin" run --sweep "$sweep" --out "$work/s0" --shard 0/2 2>/dev/null || fail "shard 0"
"$bin" run --sweep "$sweep" --out "$work/s1" --shard 1/2 2>/dev/null || fail "shard 1"
"$bin" merge "$work/s0" "$work/s1" --out "$work/merged" 2>/dev/null || fail "merge"
count=$(check_listed "$work/merged") || fail "merged: $count"
[[ $count == 4 ]] || fail "merged: expected 4 snapshots, got $count"
[[ $(numbers "$work/merged") == "$(numbers "$work/plain")" ]] || fail "merged numbers differ"
# a listed picture missing from an input: bad input
rm "$(ls "$work"/s*/snapshots/*/00_start.png | head -1)"
"$bin" merge "$work/s0" "$work/s1" --out "$work/merged2" 2>"$work/stderr"
[[ $? == 2 ]] || fail "merge with a missing picture should exit 2"
grep -qF "00_start.png, which is missing" "$work/stderr" || fail "merge message: $(cat "$work/stderr")"
[[ ! -e $work/merged2/cells ]] || fail "merge with a missing picture wrote cells"

# --- bad snapshot settings: exit 2, file and JSON path named, nothing written
"$bin" run --sweep "$src/tests/testdata/sweeps/bad_snapshots.json" --out "$work/never" 2>"$work/stderr"
[[ $? == 2 ]] || fail "bad snapshots should exit 2"
grep -qF "bad_snapshots.json: snapshots.methods[0]: 'lwpr' is not one of the sweep's methods" "$work/stderr" ||
  fail "bad snapshots message: $(cat "$work/stderr")"
[[ ! -e $work/never ]] || fail "bad snapshots wrote $work/never"

# --- one pose
"$bin" snapshot --robot iiwa14 --q 0,0.5,0,-1,0,0.5,0 --payload bag_3kg --width 200 --height 150 \
  --supersample 2 --out "$work/pose.png" >/dev/null 2>"$work/stderr" || fail "snapshot: $(cat "$work/stderr")"
[[ $(png_size "$work/pose.png") == "200 150" ]] || fail "snapshot size $(png_size "$work/pose.png")"
"$bin" snapshot --robot iiwa14 --q 0,1 --out "$work/bad.png" 2>"$work/stderr"
[[ $? == 2 ]] || fail "snapshot with 2 angles for 7 joints should exit 2"
grep -qF -- "--q: expected 7 joint angles" "$work/stderr" || fail "snapshot --q message: $(cat "$work/stderr")"
[[ ! -e $work/bad.png ]] || fail "a failed snapshot wrote its file"
"$bin" snapshot --robot arm3 --width x --out "$work/bad.png" 2>/dev/null
[[ $? == 2 ]] || fail "snapshot --width x should exit 2"

if ((failures)); then
  echo "snapshot_cli_test: $failures failure(s)" >&2
  exit 1
fi
echo "snapshot_cli_test: all passed" >&2
