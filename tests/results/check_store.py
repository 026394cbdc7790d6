#!/usr/bin/env python3
"""Checks that a result directory's store (results.sqlite) and its cell files agree.

usage: check_store.py DIR [--subset]

Every row of `cells` has its cell file, with the same id, status and series file (whose size and
CRC-32 match), and its `metrics` rows are the cell's metrics.summary, value for value. Without
--subset every valid cell file also has its row (the state after a finished run or --resume);
with it, valid files without rows are allowed (a run killed between a cell's files and its row).
"""
import json
import sqlite3
import sys
import zlib
from pathlib import Path


def valid_cell(path):
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if doc.get("id") != path.stem:
        return None
    ref = doc.get("series_file")
    if ref is not None:
        try:
            data = (path.parent / ref["name"]).read_bytes()
        except OSError:
            return None
        if len(data) != ref["bytes"] or f"{zlib.crc32(data):08x}" != ref["crc32"]:
            return None
    return doc


def main():
    d = Path(sys.argv[1])
    subset = "--subset" in sys.argv[2:]
    problems = []
    files = {p.stem: valid_cell(p) for p in (d / "cells").glob("*.json") if not p.name.startswith(".")}
    files = {k: v for k, v in files.items() if v is not None}
    db = sqlite3.connect(f"file:{d / 'results.sqlite'}?mode=ro", uri=True)
    rows = {r[0]: r for r in db.execute(
        "SELECT id, status, cell_file, series_file, series_bytes, series_crc32 FROM cells")}
    for cid, (_, status, cell_file, series_file, series_bytes, series_crc32) in rows.items():
        doc = files.get(cid)
        if doc is None:
            problems.append(f"{cid}: a row without a valid cell file")
            continue
        if cell_file != cid + ".json" or status != doc["status"]:
            problems.append(f"{cid}: the row's file or status differs from the cell's")
        ref = doc.get("series_file") or {}
        if (series_file, series_bytes, series_crc32) != (ref.get("name"), ref.get("bytes"), ref.get("crc32")):
            problems.append(f"{cid}: the row's series file differs from the cell's")
        stored = {m: v for m, v in db.execute("SELECT metric, value FROM metrics WHERE cell_id = ?", (cid,))}
        summary = doc["metrics"].get("summary", {})
        if stored != {k: (float(v) if v is not None else None) for k, v in summary.items()}:
            problems.append(f"{cid}: the row's metrics differ from the cell's summary")
    if not subset:
        for cid in sorted(set(files) - set(rows)):
            problems.append(f"{cid}: a valid cell file without a row")
    for p in problems:
        print(f"{d}: {p}", file=sys.stderr)
    print(f"{d}: {len(rows)} rows, {len(files)} valid cell files, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
