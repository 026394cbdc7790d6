#!/usr/bin/env python3
"""Checks the intervals of DIR/summary.json against the rule of src/results/summary.h
(BoundProblems), recomputed from DIR/cells/*.json independently of the C++ code:

  1. ci95 is null exactly when ci_method is, and then ci_note says why; n_distinct is the number
     of distinct per-seed values of the metric (bitwise), n is 1 exactly when n_distinct is 1, and
     then there is no interval;
  2. every bound lies in the metric's domain (times and counts >= 0, errors and nMSE >= 0, shares
     and accuracies in [0, 1]);
  3. an interval over per-seed values lies within [min - 1.5 r, max + 1.5 r] of those values on the
     interval's scale (the values, their logs for student_t_log, their logits for
     student_t_logit; r their range there);
  4. a ratio over n trials (bootstrap_percentile) lies within [0, n / 0.1 x the ratio].

Prints the widest bounds per metric (upper bound over the largest seed, lower bound for times)
and exits 1 when any bound breaks the rule. With --report-only it only prints (for summaries
written before the rule, whose intervals name no method: their bounds are checked as
student_t on the linear scale).

usage: check_intervals.py DIR [--report-only]
"""

import glob
import json
import math
import os
import struct
import sys

TOLERANCE = 0.1  # kTruthSpreadTolerance
FACTOR = 1.5  # kBoundRangeFactor


def domain(metric):
    """The metric's domain as the registry states it (a restatement, on purpose)."""
    if metric in ("feedback_ratio", "separation_accuracy") or metric.startswith("context_accuracy"):
        return (0.0, 1.0)
    if metric in ("adaptation_time", "adaptation_censored", "estimate_settling_time", "settling_time"):
        return (0.0, math.inf)
    if "nmse" in metric or metric.endswith("_error") or metric.endswith("_ratio"):
        return (0.0, math.inf)
    return (-math.inf, math.inf)


def on_scale(method, x):
    if method == "student_t_log":
        return math.log(x) if x > 0 else -math.inf
    if method == "student_t_logit":
        return math.log(x) - math.log1p(-x) if 0 < x < 1 else (-math.inf if x <= 0 else math.inf)
    return x


def from_scale(method, y):
    if method == "student_t_log":
        return math.exp(y) if y < 709 else math.inf
    if method == "student_t_logit":
        return 1 / (1 + math.exp(-y)) if y > -709 else 0.0
    return y


def bits(x):
    return struct.pack("<d", x)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    report_only = "--report-only" in sys.argv
    out = args[0]
    summary = json.load(open(os.path.join(out, "summary.json")))
    values = {}  # (robot, method, load, noise, metric) -> per-seed values of ok cells
    for path in glob.glob(os.path.join(out, "cells", "*.json")):
        c = json.load(open(path))
        if c.get("status") != "ok":
            continue
        l = c["labels"]
        for name, v in c.get("metrics", {}).get("summary", {}).items():
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                values.setdefault((l["robot"], l["method"], l["load"], l["noise"], name), []).append(float(v))
    problems = []
    worst = {}  # metric -> (how far beyond, text)
    intervals = 0
    for g in summary["groups"]:
        for name, m in g["metrics"].items():
            key = (g["robot"], g["method"], g["load"], g["noise"], name)
            where = "/".join(key)
            v = values.get(key, [])
            ci = m.get("ci95")
            method = m.get("ci_method", "student_t" if ci is not None else None)
            distinct = len({bits(x) for x in v})
            # 1. interval, method, note and counts agree
            if (ci is None) != (method is None):
                problems.append(f"{where}: ci95 {ci} with ci_method {method}")
            if ci is None and not m.get("ci_note"):
                problems.append(f"{where}: no interval and no ci_note")
            if "n_distinct" in m and m["n_distinct"] != distinct:
                problems.append(f"{where}: n_distinct {m['n_distinct']}, the cells have {distinct}")
            if distinct == 1 and (m["n"] != 1 or ci is not None):
                problems.append(f"{where}: identical seeds with n {m['n']} and ci95 {ci}")
            if ci is None:
                continue
            intervals += 1
            lo, hi = ci
            d_lo, d_hi = domain(name)
            # 2. the domain
            if lo < d_lo or hi > d_hi:
                problems.append(f"{where}: [{lo:.4g}, {hi:.4g}] outside the domain [{d_lo}, {d_hi}]")
            if method == "bootstrap_percentile":
                # 4. a ratio over trials
                cap = m["n_seeds"] / TOLERANCE * m["mean"]
                if hi > cap * (1 + 1e-12):
                    problems.append(f"{where}: ratio bound {hi:.4g} beyond {cap:.4g}")
                beyond = hi / m["mean"] if m["mean"] > 0 else 0.0
                text = f"{where}: ratio {m['mean']:.4g}, [{lo:.4g}, {hi:.4g}] ({method})"
            else:
                # 3. within the values widened by their range, on the interval's scale
                if not v:
                    continue
                y = [on_scale(method, x) for x in v]
                r = max(y) - min(y)
                slack = 1e-9 * (1 + abs(min(y)) + abs(max(y)))
                least = from_scale(method, min(y) - FACTOR * r - slack)
                most = from_scale(method, max(y) + FACTOR * r + slack)
                if not (lo >= least * (1 - 1e-12) - 1e-300 and hi <= most * (1 + 1e-12) + 1e-300):
                    problems.append(f"{where}: [{lo:.4g}, {hi:.4g}] ({method}) beyond the seeds "
                                    f"[{min(v):.4g}, {max(v):.4g}] widened by their range")
                y_lo, y_hi = on_scale(method, lo), on_scale(method, hi)
                beyond = max((y_hi - max(y)) / r, (min(y) - y_lo) / r) if r > 0 else 0.0
                text = (f"{where}: mean {m['mean']:.4g}, [{lo:.4g}, {hi:.4g}] ({method}), "
                        f"seeds [{min(v):.4g}, {max(v):.4g}]")
            if name not in worst or beyond > worst[name][0]:
                worst[name] = (beyond, text)
    print(f"{out}: {intervals} intervals; the widest per metric "
          "(bounds beyond the seeds in ranges on the interval's scale; a ratio's upper bound over it):")
    for name in sorted(worst):
        print(f"  {worst[name][0]:9.3g}  {worst[name][1]}")
    for p in problems:
        print("BEYOND THE RULE: " + p)
    print(f"{len(problems)} problems")
    return 0 if report_only or not problems else 1


if __name__ == "__main__":
    sys.exit(main())
