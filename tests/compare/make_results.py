#!/usr/bin/env python3
"""Writes a synthetic adaptbench result directory (cells/<id>.json and summary.json) for tests.

usage: make_results.py OUT_DIR --seeds N [--first-seed F] [--iterations I] [--noise-seed S] [--cv CV]
                       [--scale GROUP:METRIC:FACTOR]... [--status GROUP:SEED:STATUS]... [--drop GROUP]

Groups are arm3 x {pd, lwpr} x {static_1kg, sudden_1kg} x noise 0 ("arm3 lwpr sudden_1kg 0"
names one); every ok cell has the summary metrics nmse, tracking_error and context_accuracy,
log-normal around fixed medians with coefficient of variation CV (default 0.05). --scale
multiplies one group's metric, --status sets one cell's status, --drop leaves a group out.
Seeds are F .. F + N - 1 (default 1); --iterations sets the cells' config.episode.iterations (a
different configuration under the same labels).
"""

import argparse
import hashlib
import json
import math
import pathlib
import random

MEDIANS = {"nmse": 0.1, "tracking_error": 1e-4, "context_accuracy": 0.8}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--seeds", type=int, required=True)
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--iterations", type=int, default=None)
    ap.add_argument("--noise-seed", type=int, default=1)
    ap.add_argument("--cv", type=float, default=0.05)
    ap.add_argument("--scale", action="append", default=[])
    ap.add_argument("--status", action="append", default=[])
    ap.add_argument("--drop", action="append", default=[])
    args = ap.parse_args()
    rng = random.Random(args.noise_seed)
    scale = {}
    for s in args.scale:
        group, metric, factor = s.split(":")
        scale[(group, metric)] = float(factor)
    status = {}
    for s in args.status:
        group, seed, st = s.split(":")
        status[(group, int(seed))] = st
    out = pathlib.Path(args.out)
    (out / "cells").mkdir(parents=True, exist_ok=True)
    groups = []
    for method in ["pd", "lwpr"]:
        for load in ["static_1kg", "sudden_1kg"]:
            labels = {"robot": "arm3", "method": method, "load": load, "noise": "0"}
            name = " ".join(labels[k] for k in ["robot", "method", "load", "noise"])
            if name in args.drop:
                continue
            groups.append({**labels, "metrics": {}})
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                st = status.get((name, seed), "ok")
                summary = {}
                for metric, median in MEDIANS.items():
                    summary[metric] = (median * scale.get((name, metric), 1.0)
                                       * math.exp(rng.gauss(0.0, args.cv)))
                cell_id = hashlib.sha1(f"{name} {seed}".encode()).hexdigest()[:16]
                doc = {"schema_version": 3, "id": cell_id, "labels": labels, "seed": seed,
                       "status": st, "error": None if st == "ok" else "synthetic " + st,
                       "config": {"robot": {"name": labels["robot"]}, "method": {"name": labels["method"]},
                                  "load": {"name": labels["load"]}, "noise": {"name": labels["noise"]},
                                  "seed": seed,
                                  "episode": {} if args.iterations is None else {"iterations": args.iterations}},
                       "metrics": {"summary": summary if st == "ok" else {}},
                       "series": {}, "timing": {},
                       "meta": {"adaptbench_version": "0.1.0", "compiler": "synthetic", "cxx_flags": "",
                                "build_type": "Release", "host": None, "duration_s": 0.0,
                                "git": {"commit": "0" * 40, "dirty": False},
                                "start_time": "2026-01-01T00:00:00.000Z"}}
                (out / "cells" / f"{cell_id}.json").write_text(json.dumps(doc, indent=1))
    (out / "summary.json").write_text(json.dumps({"schema_version": 3, "groups": groups}))


if __name__ == "__main__":
    main()
