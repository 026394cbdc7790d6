#!/usr/bin/env python3
"""Writes a synthetic history directory of nightlies (as ci/nightly.sh lays it out) for tests.

usage: make_history.py OUT_DIR [--entries N] [--shift-at K]

N entries (default 8) <date>_<commit>/ with nightly.json, results/ (make_results.py, 6 seeds)
and bench/sim_bench.json (Google Benchmark JSON, 6 repetitions of two benchmarks). From entry K
on (default 4) the nmse of "arm3 lwpr sudden_1kg 0" is 50 % higher and BM_Slow's times are
doubled; everything else is 1 % noise. One more directory without nightly.json (an unfinished
run) is added last.
"""

import argparse
import json
import pathlib
import random
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent


def bench(path, rng, commit, slow_factor):
    runs = []
    for name, base in [("BM_Fast", 100.0), ("BM_Slow", 5000.0)]:
        factor = slow_factor if name == "BM_Slow" else 1.0
        for i in range(6):
            t = base * factor * (1 + rng.gauss(0, 0.01))
            runs.append({"name": name, "run_name": name, "run_type": "iteration", "repetitions": 6,
                         "repetition_index": i, "iterations": 1000, "real_time": t,
                         "cpu_time": t * 0.99, "time_unit": "ns", "items_per_second": 1e9 / t})
        runs.append({"name": name + "_mean", "run_name": name, "run_type": "aggregate",
                     "aggregate_name": "mean", "real_time": base, "cpu_time": base, "time_unit": "ns"})
    path.write_text(json.dumps({"context": {"commit": commit}, "benchmarks": runs}, indent=1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--entries", type=int, default=8)
    ap.add_argument("--shift-at", type=int, default=4)
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rng = random.Random(5)
    for i in range(args.entries):
        commit = f"{i + 1:02x}" * 20
        date = f"2026-01-{i + 1:02d}T03:00:00Z"
        entry = out / f"202601{i + 1:02d}T030000Z_{commit[:12]}"
        (entry / "bench").mkdir(parents=True, exist_ok=True)
        shifted = i >= args.shift_at
        cmd = [sys.executable, str(HERE / "make_results.py"), str(entry / "results"), "--seeds", "6",
               "--noise-seed", str(100 + i), "--cv", "0.01"]
        if shifted:
            cmd += ["--scale", "arm3 lwpr sudden_1kg 0:nmse:1.5"]
        subprocess.run(cmd, check=True)
        bench(entry / "bench" / "sim_bench.json", rng, commit, 2.0 if shifted else 1.0)
        (entry / "nightly.json").write_text(json.dumps(
            {"schema_version": 1, "commit": commit, "dirty": False, "subject": f"change {i + 1}",
             "date": date, "sweep": "synthetic"}, indent=1))
    (out / "20991231T000000Z_ffffffffffff" / "results").mkdir(parents=True, exist_ok=True)


if __name__ == "__main__":
    main()
