#!/usr/bin/env python3
"""compare_dirs.py BEFORE AFTER: two result directories of one sweep (cells inline or with series files): every cell's config, status, error, metrics identical (JSON text),
series identical after decoding (every double bit for bit: repr and type), summary.json equal."""
import json, struct, sys
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parent))
from read_series import load_series

def canon(v):
    # floats by their bits, ints by value and kind
    if isinstance(v, dict): return {k: canon(x) for k, x in v.items()}
    if isinstance(v, list): return [canon(x) for x in v]
    if isinstance(v, float): return ("f", struct.pack("<d", v).hex())
    if isinstance(v, bool): return ("b", v)
    if isinstance(v, int): return ("i", v)
    return v

a, b = Path(sys.argv[1]), Path(sys.argv[2])
ida = sorted(p.stem for p in (a / "cells").glob("*.json"))
idb = sorted(p.stem for p in (b / "cells").glob("*.json"))
assert ida == idb, f"cell sets differ: {len(ida)} vs {len(idb)}"
bad = 0
npoints = 0
for cid in ida:
    da = json.loads((a / "cells" / f"{cid}.json").read_text())
    db = json.loads((b / "cells" / f"{cid}.json").read_text())
    for d in (da, db):
        if isinstance(d.get("costs"), dict): d["costs"].pop("cpu", None)  # CPU times: measured
    for k in ("config", "status", "error", "metrics", "labels", "seed", "costs"):
        if json.dumps(da.get(k), sort_keys=True) != json.dumps(db.get(k), sort_keys=True):
            print(cid, "differs in", k); bad += 1
    sa = da["series"]; sb = load_series(b / "cells" / f"{cid}.json")
    if canon(sa) != canon(sb) or json.dumps(sa) != json.dumps(sb):
        print(cid, "series differ"); bad += 1
    npoints += len(json.dumps(sa))
sa = json.loads((a / "summary.json").read_text()); sb = json.loads((b / "summary.json").read_text())
if sa != sb:
    print("summary.json differs"); bad += 1
print(f"{len(ida)} cells compared, {bad} differences")
sys.exit(1 if bad else 0)
