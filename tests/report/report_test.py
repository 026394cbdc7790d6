#!/usr/bin/env python3
"""Tests for report/html_report.cc through `adaptbench report` on a real result set.

    report_test.py ADAPTBENCH RESULTS_DIR WORK_DIR

RESULTS_DIR is a finished run (the smoke sweep). Checks the report's sections, tables and
charts against the result JSON (values parsed back from the page), the comparison with a
baseline (a regression made significant over five seeds is flagged), and the bad-input paths
(exit 2 with the file and the field named; --allow-invalid lists the cell). Writes
WORK_DIR/report/index.html and WORK_DIR/report/expected_charts for the browser test.
Exit 0 when every check passes; each failure is printed.
"""
import copy
import csv
import glob
import html.parser
import json
import re
import math
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "results"))
from read_series import load_series  # noqa: E402

FAILURES = []


def check(cond, msg):
    if not cond:
        FAILURES.append(msg)
        print("FAIL:", msg)
    return cond


class PageParser(html.parser.HTMLParser):
    """Collects sections, tables (with each cell's attributes and text) and the specs."""

    def __init__(self):
        super().__init__()
        self.sections, self.charts, self.tables, self.images = [], [], [], []
        self.ids = set()
        self.specs_text, self._in_specs, self._cell, self.specs_count = None, False, None, None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "section":
            self.sections.append(a.get("id"))
        elif tag == "div" and "data-chart" in a:
            self.charts.append((self.sections[-1], int(a["data-chart"])))
        elif tag == "table":
            self.tables.append({"section": self.sections[-1] if self.sections else None,
                                "class": a.get("class", ""), "rows": []})
        elif tag == "tr" and self.tables:
            self.tables[-1]["rows"].append({"attrs": a, "cells": []})
        elif tag in ("td", "th") and self.tables and self.tables[-1]["rows"]:
            self._cell = {"attrs": a, "text": ""}
            self.tables[-1]["rows"][-1]["cells"].append(self._cell)
        elif tag == "script" and a.get("id") == "adb-specs":
            self._in_specs, self.specs_text = True, ""
            self.specs_count = int(a["data-count"])
        elif tag == "img":
            self.images.append(a.get("src"))
        elif tag == "a" and self._cell is not None and "href" in a:
            self._cell.setdefault("links", []).append(a["href"])
        if "id" in a:
            self.ids.add(a["id"])

    def handle_endtag(self, tag):
        if tag == "script":
            self._in_specs = False
        if tag in ("td", "th"):
            self._cell = None

    def handle_data(self, data):
        if self._in_specs:
            self.specs_text += data
        elif self._cell is not None:
            self._cell["text"] += data


def parse_page(path):
    p = PageParser()
    with open(path, encoding="utf-8") as f:
        text = f.read()
    p.feed(text)
    p.specs = json.loads(p.specs_text)
    p.text = text
    return p


def run(cmd, env=None):
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run(cmd, capture_output=True, text=True, env=e)


def joint_mean(v):
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return float(v)
    if isinstance(v, list):
        xs = [x for x in v if isinstance(x, (int, float))]
        return sum(xs) / len(xs) if xs else None
    return None


def layers(spec):
    """Every unit spec (one mark) of a Vega-Lite spec: layers, facets' inner specs."""
    if "layer" in spec:
        for l in spec["layer"]:
            yield from layers(l)
    elif "spec" in spec:
        yield from layers(spec["spec"])
    elif "mark" in spec:
        yield spec


def close(a, b):
    return a == b or abs(a - b) <= 1e-12 * max(abs(a), abs(b))


def method_bounds(cells):
    """The bound of each method label, by the rule of src/results/bounds.h restated: privileged
    when any of its cells' costs say privileged, else feedback only when any says feedback_only
    (cells without the field: the method named pd; cells without costs: pd, or oracle as
    privileged), else None (a learned method)."""
    out = {}
    for c in cells:
        label, name = c["labels"]["method"], c["config"]["method"]["name"]
        k = c.get("costs")
        if not isinstance(k, dict):
            b = "feedback-only" if name == "pd" else "privileged" if name == "oracle" else None
        elif k.get("privileged") is True:
            b = "privileged"
        elif "feedback_only" in k:
            b = "feedback-only" if k["feedback_only"] else None
        else:
            b = "feedback-only" if name == "pd" else None
        have = out.get(label)
        out[label] = "privileged" if "privileged" in (have, b) else (have or b)
    return out


def headline_metric(summary, robot):
    return "task_space_error" if any(
        g["robot"] == robot and isinstance(g["metrics"].get("task_space_error", {}).get("mean"), (int, float))
        for g in summary["groups"]) else "tracking_error"


def iqm(xs):
    """scipy.stats.trim_mean(xs, 0.25): drop floor(n / 4) at each end."""
    xs = sorted(xs)
    cut = len(xs) // 4
    mid = xs[cut:len(xs) - cut]
    return sum(mid) / len(mid)


def check_bounds(page, summary, cells, where):
    """No bound (privileged or feedback only, from the cells) is the best learned method, starred,
    ranked among the learned, on the learned Pareto front or painted on a heatmap's colour scale,
    in any section; every bound is labelled as one; the aggregates across loads leave them out and
    match the cells. Returns the number of bound rows seen (so a caller can require some)."""
    bounds = method_bounds(cells)
    seen = 0
    for t in page.tables:
        cls = t["class"].split()
        for row in t["rows"][1:]:
            a = row["attrs"]
            m = a.get("data-method")
            if m is None or "data-not-applicable" in a:
                continue
            b = bounds.get(m)
            if "summary" in cls or "compared" in cls or "compared-cpu" in cls:
                check((a.get("data-bound") or None) == b,
                      f"{where}: {t['class']} row {m}: data-bound {a.get('data-bound')}, cells say {b}")
                seen += b is not None
            if "summary" in cls and b is not None:
                check(not any("best" in c["attrs"].get("class", "").split() for c in row["cells"]),
                      f"{where}: bound {m} is starred")
            if "compared" in cls:
                rank = row["cells"][0]["text"].strip()
                check((rank == "bound") == (b is not None), f"{where}: {m} ({b}) ranked '{rank}'")
            if "aggregate" in cls:
                check(b is None, f"{where}: bound {m} ({b}) in the aggregates across loads")
        if "headline" in cls:
            for row in t["rows"][1:]:
                best = row["attrs"].get("data-best")
                check(best is None or bounds.get(best) is None,
                      f"{where}: headline best learned method {best} is a bound ({bounds.get(best)})")
    # the learned Pareto front and the heatmaps' colour scales leave the bounds out
    for sec, i in page.charts:
        spec = page.specs[i]
        values = spec.get("data", {}).get("values", [])
        if sec == "compared":
            for v in values:
                if "pareto_data" not in v:
                    continue
                check(v["bound"] == (bounds.get(v["method"]) is not None),
                      f"{where}: Pareto chart {v['method']} bound {v['bound']}")
                if v["bound"]:
                    check(not v["pareto_data"] and not v["pareto_cpu"],
                          f"{where}: bound {v['method']} on the learned Pareto front")
        if sec == "heatmaps":
            cond = None
            for unit in layers(spec):
                color = unit.get("encoding", {}).get("color", {})
                if color.get("field") == "mean":
                    cond = color.get("condition")
                    domain = color.get("scale", {}).get("domain")
                    learned = [v["mean"] for v in values if not v["bound"] and not v.get("censored")]
                    if learned and domain:
                        check(domain[1] == max(learned), f"{where}: heatmap {spec['title']}: domain {domain}")
            for v in values:
                check(v["bound"] == (bounds.get(v["method"]) is not None),
                      f"{where}: heatmap {spec['title']} {v['method']} bound {v['bound']}")
            if any(v["bound"] for v in values):
                check(cond is not None and cond.get("test") == "datum.bound",
                      f"{where}: heatmap {spec['title']} paints the bounds on its colour scale")
    # the aggregates across loads: the IQM of each learned method's scores (its headline metric
    # over the feedback-only bound's mean on the load) from the cells, inside its interval
    groups = {(g["robot"], g["method"], g["load"], g["noise"]): g for g in summary["groups"]}
    sim = [m for m, b in bounds.items() if b == "feedback-only"]
    for t in [t for t in page.tables if "aggregate" in t["class"].split()]:
        for row in t["rows"][1:]:
            a = row["attrs"]
            robot, noise, m = a["data-robot"], a["data-noise"], a["data-method"]
            metric = headline_metric(summary, robot)
            scores = []
            for c in cells:
                l = c["labels"]
                if (l["robot"], l["method"], l["noise"]) != (robot, m, noise) or c["status"] != "ok":
                    continue
                g = groups.get((robot, sim[0], l["load"], noise)) if sim else None
                x = c["metrics"]["summary"].get(metric)
                if g is not None and isinstance(x, (int, float)):
                    scores.append(x / g["metrics"][metric]["mean"])
            cell = row["cells"][1]["attrs"]
            if check(scores, f"{where}: aggregate {m} has no scores in the cells"):
                got, lo, hi = float(cell["data-iqm"]), float(cell["data-lo"]), float(cell["data-hi"])
                check(abs(got - iqm(scores)) <= 1e-9 * abs(got), f"{where}: IQM {m} {got}, cells {iqm(scores)}")
                check(lo <= got <= hi, f"{where}: IQM {m} {got} outside its interval [{lo}, {hi}]")
            for c in row["cells"][3:]:
                if "data-p" in c["attrs"]:
                    p = float(c["attrs"]["data-p"])
                    check(0 <= p <= 1, f"{where}: P({m} < {c['attrs']['data-vs']}) = {p}")
    return seen


def check_report(adaptbench, results, out):
    r = run([adaptbench, "report", results, "--out", out])
    if not check(r.returncode == 0, f"report exit {r.returncode}: {r.stderr}"):
        return None
    check("charts" in r.stdout and "index.html" in r.stdout, f"report output: {r.stdout}")
    page = parse_page(os.path.join(out, "index.html"))
    summary = json.load(open(os.path.join(results, "summary.json")))
    cells = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(results, "cells", "*.json")))]

    # sections in order
    want = ["headline", "summary", "papers", "compared", "learning", "switches", "noise", "heatmaps", "estimates",
            "snapshots", "failures", "metadata"]
    check(page.sections == want, f"sections {page.sections}, expected {want}")
    check("cdn" not in page.text.lower() and "<script src" not in page.text,
          "the page loads nothing from outside")
    check(page.text.count("sourceMappingURL") == 0, "no source-map references")

    # charts: placeholders, specs and the page's own count agree
    check(len(page.charts) == len(page.specs) == page.specs_count,
          f"{len(page.charts)} placeholders, {len(page.specs)} specs, data-count {page.specs_count}")
    check(sorted(i for _, i in page.charts) == list(range(len(page.specs))), "chart indices 0..n-1")
    for i, spec in enumerate(page.specs):
        check(spec.get("$schema", "").endswith("vega-lite/v6.json"), f"chart {i}: Vega-Lite v6 schema")
        for unit in layers(spec):
            mark = unit["mark"]
            has_tip = (isinstance(mark, dict) and mark.get("tooltip")) or "tooltip" in unit.get("encoding", {})
            check(has_tip, f"chart {i} ({spec.get('title')}): a mark without tooltip")

    # expected charts from the data: learning curves per robot x metric in per_iteration,
    # heatmaps per robot x metric with a mean (not the censored count); the smoke sweep has
    # one noise level and static loads, so no noise or switch charts
    robots = []
    for c in cells:
        if c["labels"]["robot"] not in robots:
            robots.append(c["labels"]["robot"])
    known = ["nmse", "feedback_ratio", "tracking_error", "task_space_error", "adaptation_time",
             "adaptation_censored", "context_accuracy", "context_accuracy_smoothed",
             "context_accuracy_viterbi", "separation_accuracy", "load_nmse", "mass_nmse"]
    expected_learning, expected_heat = 0, 0
    for robot in robots:
        names = set()
        for c in cells:
            if c["labels"]["robot"] != robot or c["status"] == "failed":
                continue
            for it in c["metrics"].get("per_iteration", []):
                for k, v in it.items():
                    if k in known and joint_mean(v) is not None:
                        names.add(k)
        expected_learning += len(names)
        heat = set()
        for g in summary["groups"]:
            if g["robot"] == robot:
                heat |= {k for k, m in g["metrics"].items()
                         if isinstance(m.get("mean"), (int, float))
                         and k not in ("adaptation_censored", "settling_censored", "adaptation_censored_at")}
                # a group whose every switch is censored still has its (grey) adaptation cell
                if "adaptation_recovered" in g["metrics"]:
                    heat.add("adaptation_time")
        expected_heat += len(heat)
    per_section = {}
    for sec, _ in page.charts:
        per_section[sec] = per_section.get(sec, 0) + 1
    check(per_section.get("learning", 0) == expected_learning,
          f"learning curves: {per_section.get('learning', 0)}, expected {expected_learning}")
    check(per_section.get("heatmaps", 0) == expected_heat,
          f"heatmaps: {per_section.get('heatmaps', 0)}, expected {expected_heat}")
    # methods compared: per robot accuracy against training data and against compute, the noise
    # chart with several noise levels, a chart per load with one switch
    noises = {c["labels"]["noise"] for c in cells}
    expected_compared = 0
    if any("costs" in c for c in cells):
        expected_compared = len(robots) * (2 + (len(noises) > 1))
        expected_compared += len({(c["labels"]["robot"], c["labels"]["load"]) for c in cells
                                  if len(c["metrics"].get("segments", [])) == 2})
    check(per_section.get("compared", 0) == expected_compared,
          f"methods compared: {per_section.get('compared', 0)} charts, expected {expected_compared}")
    # the tracking error around switches: one chart per (robot, load, noise) whose cells switch
    expected_switches = len({(c["labels"]["robot"], c["labels"]["load"], c["labels"]["noise"]) for c in cells
                             if len(c["metrics"].get("segments", [])) > 1})
    check(per_section.get("switches", 0) == expected_switches,
          f"switch charts: {per_section.get('switches', 0)}, expected {expected_switches}")
    expected_all = expected_learning + expected_heat + expected_compared + expected_switches
    check(sum(per_section.values()) == expected_all, f"charts {per_section}, expected {expected_all} in all")

    # summary tables: one per robot; every mean of summary.json is in its row, exactly
    tables = [t for t in page.tables if "summary" in t["class"].split()]
    check(len(tables) >= len(robots), f"{len(tables)} summary tables for {len(robots)} robots")
    shown, texts = {}, {}
    for t in tables:
        for row in t["rows"][1:]:
            a = row["attrs"]
            key = (a.get("data-robot"), a.get("data-method"), a.get("data-load"), a.get("data-noise"))
            for cell in row["cells"]:
                if "data-mean" in cell["attrs"]:
                    shown[key + (cell["attrs"]["data-metric"],)] = float(cell["attrs"]["data-mean"])
                    texts[key + (cell["attrs"]["data-metric"],)] = cell["text"]
    n_means = 0
    for g in summary["groups"]:
        key = (g["robot"], g["method"], g["load"], g["noise"])
        for name, m in g["metrics"].items():
            # adaptation_censored_at is the T of a censored adaptation time's "> T s", not a column
            if not isinstance(m.get("mean"), (int, float)) or name == "adaptation_censored_at":
                continue
            n_means += 1
            got = shown.get(key + (name,))
            check(got is not None and close(got, m["mean"]),
                  f"summary table {key} {name}: {got}, summary.json {m['mean']}")
            # an interval is shown exactly when the summary has one: "±" for student_t, else
            # "[lo, hi]"; none for identical seeds (n = 1) or too few
            text = texts.get(key + (name,), "")
            if m.get("ci95") is None or m.get("n", 0) <= 1:
                check("\u00b1" not in text and "[" not in text,
                      f"summary table {key} {name}: '{text}' shows an interval the summary lacks")
            elif m.get("ci_method") in (None, "student_t"):
                check("\u00b1" in text, f"summary table {key} {name}: '{text}' lacks ±")
            else:
                check("[" in text, f"summary table {key} {name}: '{text}' lacks [lo, hi]")
    check(len(shown) == n_means, f"{len(shown)} means in the tables, {n_means} in summary.json")
    # bounds (from the cells' costs) are labelled and never best, starred, ranked or on the
    # front, in every section; the smoke sweep has a privileged method besides pd and oracle
    bounds = method_bounds(cells)
    check(any(b == "privileged" and c["config"]["method"]["name"] != "oracle"
              for m, b in bounds.items() for c in cells if c["labels"]["method"] == m),
          f"the test results hold a privileged method other than oracle: {bounds}")
    check_bounds(page, summary, cells, "report")
    # every summary row links each of its cells' files, and the links resolve
    n_links = 0
    for t in tables:
        for row in t["rows"][1:]:
            for c in row["cells"]:
                for href in c.get("links", []):
                    if href.startswith("#"):
                        check(href[1:] in page.ids, f"summary link {href} has no target")
                    else:
                        n_links += 1
                        check(os.path.isfile(os.path.join(out, href)), f"summary link {href} missing")
    check(n_links >= len(cells), f"{n_links} cell links for {len(cells)} cells")

    # the headline: per robot, load and noise, the best learned method on the headline metric
    for t in [t for t in page.tables if "headline" in t["class"].split()]:
        for row in t["rows"][1:]:
            a = row["attrs"]
            robot = a["data-robot"]
            metric = "task_space_error" if any(
                g["robot"] == robot and isinstance(g["metrics"].get("task_space_error", {}).get("mean"), (int, float))
                for g in summary["groups"]) else "tracking_error"
            learned = [(g["metrics"][metric]["mean"], g["method"]) for g in summary["groups"]
                       if g["robot"] == robot and g["load"] == a["data-load"] and g["noise"] == a["data-noise"]
                       and bounds.get(g["method"]) is None
                       and isinstance(g["metrics"].get(metric, {}).get("mean"), (int, float))]
            if learned:
                check(a.get("data-best") == min(learned)[1], f"headline {a}: best {min(learned)}")
            for c in row["cells"]:
                for href in c.get("links", []):
                    check(href[1:] in page.ids, f"headline link {href} has no target")
    check(any("headline" in t["class"].split() for t in page.tables), "headline tables")

    # methods compared (the cells record their costs): per robot and load every method present,
    # the headline metric equal to summary.json's, the learned ranked by it
    compared = [t for t in page.tables if "compared" in t["class"].split()]
    check(compared, "a Methods compared table")
    for t in compared:
        rows = t["rows"][1:]
        robot, load = rows[0]["attrs"]["data-robot"], rows[0]["attrs"]["data-load"]
        methods = {g["method"] for g in summary["groups"] if g["robot"] == robot and g["load"] == load}
        check({r["attrs"]["data-method"] for r in rows} == methods,
              f"methods compared {robot} {load}: {[r['attrs']['data-method'] for r in rows]} vs {methods}")
        metric = "task_space_error" if any(
            g["robot"] == robot and isinstance(g["metrics"].get("task_space_error", {}).get("mean"), (int, float))
            for g in summary["groups"]) else "tracking_error"
        ranked = []
        for r in rows:
            a = r["attrs"]
            g = [g for g in summary["groups"] if (g["robot"], g["method"], g["load"], g["noise"]) ==
                 (robot, a["data-method"], load, a["data-noise"])]
            got = float(r["cells"][2]["attrs"]["data-mean"])
            check(g and close(got, g[0]["metrics"][metric]["mean"]), f"methods compared {a}: {got}")
            if "data-bound" not in a:
                # methods that lost seeds (diverged, failed) rank after those that finished all
                lost = g[0]["cells"].get("diverged", 0) + g[0]["cells"].get("failed", 0) if g else 0
                check(int(a.get("data-lost", 0)) == lost, f"methods compared {a}: lost {lost}")
                ranked.append((lost > 0, got))
        check(ranked == sorted(ranked), f"methods compared {robot} {load}: not ranked {ranked}")
        # CPU per step of the group (mean over its finished cells) and its own share: less the
        # feedback-only bound's under the same robot, load and noise
        def cpu(method, noise):
            xs = [c["costs"]["cpu"]["test_per_step_us"] for c in cells
                  if (c["labels"]["robot"], c["labels"]["method"], c["labels"]["load"], c["labels"]["noise"]) ==
                  (robot, method, load, noise) and c["status"] != "failed" and isinstance(c.get("costs"), dict)]
            return sum(xs) / len(xs) if xs else None
        sim = [m for m, b in bounds.items() if b == "feedback-only"]
        for r in rows:
            a = r["attrs"]
            if "data-not-applicable" in a:
                continue
            td = [c["attrs"] for c in r["cells"] if "data-us-per-step" in c["attrs"]]
            want = cpu(a["data-method"], a["data-noise"])
            if not check(td and want is not None and close(float(td[0]["data-us-per-step"]), want),
                         f"methods compared {a}: CPU per step {td}, cells {want}"):
                continue
            base = cpu(sim[0], a["data-noise"]) if sim else None
            if base is not None:
                check(abs(float(td[0]["data-own-us-per-step"]) - (want - base)) <= 1e-9 * max(1.0, want),
                      f"methods compared {a}: own CPU {td[0].get('data-own-us-per-step')}, {want} - {base}")
    # the same tables in methods_compared.md beside the page: a heading per table, a row per method
    if compared:
        md = open(os.path.join(out, "methods_compared.md"), encoding="utf-8").read()
        blocks = md.split("\n#### ")[1:]
        check(len(blocks) == len(compared), f"methods_compared.md: {len(blocks)} tables, page {len(compared)}")
        for t, b in zip(compared, blocks):
            rows = t["rows"][1:]
            head = f"{rows[0]['attrs']['data-robot']}, {rows[0]['attrs']['data-load']}"
            check(b.startswith(head), f"methods_compared.md: table '{b.splitlines()[0]}', page {head}")
            lines = b.splitlines()
            first = next((i for i, l in enumerate(lines) if l.startswith("| rank")), len(lines))
            md_rows = []
            for l in lines[first + 2:]:
                if not l.startswith("| "):
                    break
                md_rows.append(l)
            check([l.split(" | ")[1] for l in md_rows] == [r["attrs"]["data-method"] for r in rows],
                  f"methods_compared.md {head}: {md_rows}")

    # downloads: summary.csv has a row per group and metric, cells.csv one per cell
    with open(os.path.join(out, "summary.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    n_metrics = sum(len(g["metrics"]) for g in summary["groups"])
    for col in ("ci_method", "ci_of", "n_seeds", "n_distinct"):
        check(not rows or col in rows[0], f"summary.csv lacks the column {col}")
    check(len(rows) == n_metrics, f"summary.csv: {len(rows)} rows, {n_metrics} group metrics")
    for row in rows[:50]:
        g = [g for g in summary["groups"] if (g["robot"], g["method"], g["load"], g["noise"]) ==
             (row["robot"], row["method"], row["load"], row["noise"])]
        m = g[0]["metrics"][row["metric"]] if g else None
        if check(m is not None, f"summary.csv row {row} not in summary.json") and isinstance(m.get("mean"), (int, float)):
            check(close(float(row["mean"]), m["mean"]), f"summary.csv {row} vs {m}")
            check(row["ci_method"] == (m.get("ci_method") or "") and
                  row["n_distinct"] == str(m.get("n_distinct", "")), f"summary.csv {row} vs {m}")
    with open(os.path.join(out, "cells.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    check(sorted(r["id"] for r in rows) == sorted(c["id"] for c in cells), "cells.csv: one row per cell")

    # learning-curve data: each mean equals the mean over seeds of the joint-averaged value
    acc = {}
    for c in cells:
        if c["status"] == "failed":
            continue
        l = c["labels"]
        for it in c["metrics"].get("per_iteration", []):
            for k, v in it.items():
                x = joint_mean(v)
                if k in known and x is not None:
                    acc.setdefault((l["robot"], l["method"], l["load"], l["noise"], it["iteration"], k), []).append(x)
    checked = 0
    for spec in page.specs:
        title = spec["title"]
        if not title.endswith(" per iteration"):
            continue
        robot = title.split(":")[0]
        metric = [k for k in known if title == f"{robot}: " + {
            "nmse": "nMSE", "feedback_ratio": "feedback ratio", "tracking_error": "tracking error",
            "task_space_error": "task-space error"}.get(k, k) + " per iteration"]
        if not check(len(metric) == 1, f"learning chart title {title!r}"):
            continue
        for p in spec["data"]["values"]:
            v = acc.get((robot, p["method"], p["load"], p["noise"], p["iteration"], metric[0]))
            if check(v is not None, f"{title}: point {p} has no cells"):
                check(close(p["mean"], sum(v) / len(v)) and close(p["min"], min(v)) and close(p["max"], max(v)),
                      f"{title}: point {p} vs cells {v}")
                checked += 1
    check(checked == len(acc), f"{checked} learning-curve points, {len(acc)} in the cells")

    # heatmap data equals summary.json
    means = {(g["robot"], g["method"], g["load"], g["noise"], k): m["mean"]
             for g in summary["groups"] for k, m in g["metrics"].items()}
    for sec, i in page.charts:
        if sec != "heatmaps":
            continue
        spec = page.specs[i]
        robot = spec["title"].split(":")[0]
        for p in spec["data"]["values"]:
            if p.get("censored"):
                check("mean" not in p, f"heatmap {spec['title']}: a censored cell is coloured: {p}")
                continue
            hits = [v for (r_, m_, l_, n_, k), v in means.items()
                    if (r_, m_, l_, n_) == (robot, p["method"], p["load"], p["noise"]) and v == p["mean"]]
            check(hits, f"heatmap {spec['title']}: {p} not in summary.json")

    # failures section says all finished for a clean run; metadata names the commit
    commits = {c["meta"]["git"]["commit"] for c in cells}
    for commit in commits:
        check(commit is None or commit in page.text, f"metadata: commit {commit} missing")
    return page


def make_baseline_pair(results, work):
    """Two result dirs with one group over five seeds; the second 3x worse in tracking_error."""
    cells = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(results, "cells", "*.json")))]
    proto = next(c for c in cells if c["status"] == "ok" and c["metrics"]["summary"].get("tracking_error"))
    # the copies go to other directories: their series inline
    proto["series"] = load_series(os.path.join(results, "cells", proto["id"] + ".json"))
    proto.pop("series_file", None)
    summary = json.load(open(os.path.join(results, "summary.json")))
    group = next(g for g in summary["groups"] if (g["robot"], g["method"], g["load"], g["noise"]) ==
                 tuple(proto["labels"][k] for k in ("robot", "method", "load", "noise")))
    dirs = []
    for name, scale in (("better", 1.0), ("worse", 3.0)):
        d = os.path.join(work, name)
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(os.path.join(d, "cells"))
        values = []
        for seed in range(1, 6):
            c = copy.deepcopy(proto)
            c["seed"] = seed
            c["id"] = f"{seed:016x}"
            v = proto["metrics"]["summary"]["tracking_error"] * scale * (1 + 0.01 * seed)
            c["metrics"]["summary"]["tracking_error"] = v
            values.append(v)
            json.dump(c, open(os.path.join(d, "cells", c["id"] + ".json"), "w"))
        # a summary that states no group: the report computes every number from the cells (and
        # refuses a summary whose stated numbers disagree with them)
        s = {"schema_version": 3, "sweep": "synthetic", "groups": [],
             "counts": {"ok": 5, "diverged": 0, "failed": 0, "total": 5}}
        json.dump(s, open(os.path.join(d, "summary.json"), "w"))
        dirs.append(d)
    return dirs, proto


def baseline_rows(page, cls="baseline"):
    return [row for t in page.tables if cls in t["class"].split() for row in t["rows"][1:]]


def check_baseline(adaptbench, results, work):
    # a run against itself: every comparison identical, no regression, nothing listed as changed
    out = os.path.join(work, "self")
    r = run([adaptbench, "report", results, "--baseline", results, "--out", out])
    if check(r.returncode == 0, f"--baseline itself: exit {r.returncode} {r.stderr}"):
        page = parse_page(os.path.join(out, "index.html"))
        check("baseline" in page.sections, "baseline section present")
        check("Mann" in page.text and "Whitney" in page.text, "the page names the test")
        check("paired t test" in page.text, "the page names the paired test")
        rows = baseline_rows(page)
        check(rows and not any("regression" in row["attrs"].get("class", "") for row in rows),
              "a run compared with itself has comparisons and no regression")
        check(all(row["attrs"].get("data-verdict") == "identical" for row in rows),
              f"a run compared with itself is identical: {set(r['attrs'].get('data-verdict') for r in rows)}")
        check(not baseline_rows(page, "baseline-changes"), "no changed rows against itself")
        html = open(os.path.join(out, "index.html"), encoding="utf-8").read()
        check('class="baseline-verdict" data-verdict="identical"' in html,
              "the baseline section's verdict against itself is compare's 'identical'")
        check("this run (mean)" in page.text, "the baseline columns say they hold means")
    # five seeds each, 3x worse baseline on every seed (same configuration: pairs by seed): ours is
    # an improvement; reversed, a regression; the paired test's p is 0 (the same ratio every seed)
    (better, worse), proto = make_baseline_pair(results, work)
    for ours, base, want in ((worse, better, "regression"), (better, worse, "improvement")):
        out = os.path.join(work, "cmp_" + want)
        r = run([adaptbench, "report", ours, "--baseline", base, "--out", out])
        if not check(r.returncode == 0, f"baseline {want}: exit {r.returncode} {r.stderr}"):
            continue
        page = parse_page(os.path.join(out, "index.html"))
        rows = [row for row in baseline_rows(page) if row["attrs"].get("data-metric") == "tracking_error"]
        check(len(rows) == 1 and want in rows[0]["attrs"].get("class", ""),
              f"tracking_error 3x apart over 5 seeds is a {want}: {[r['attrs'] for r in rows]}")
        if rows:
            p = float(rows[0]["attrs"]["data-p"])
            check(p == 0.0, f"paired t p for the same ratio on every seed: {p}")
        html = open(os.path.join(out, "index.html"), encoding="utf-8").read()
        check(f'class="baseline-verdict" data-verdict="{want}"' in html,
              f"the baseline section's verdict is compare's '{want}'")
        changed = baseline_rows(page, "baseline-changes")
        check(len(changed) == 1 and changed[0]["attrs"].get("data-metric") == "tracking_error",
              f"only the changed row is listed first: {[r['attrs'] for r in changed]}")
    # the smoke results with every lwpr cell's tracking_error x3 (2 seeds): the lwpr rows are
    # regressions, listed first, and every other row is identical
    planted = os.path.join(work, "planted_x3")
    shutil.rmtree(planted, ignore_errors=True)
    shutil.copytree(results, planted, ignore=shutil.ignore_patterns("report*"))
    for f in glob.glob(os.path.join(planted, "cells", "*.json")):
        c = json.load(open(f))
        v = c["metrics"].get("summary", {}).get("tracking_error")
        if c["labels"]["method"] == "lwpr" and c["status"] == "ok" and isinstance(v, (int, float)):
            c["metrics"]["summary"]["tracking_error"] = 3 * v
            json.dump(c, open(f, "w"))
    # the groups' numbers come from the edited cells (a stale summary.json would be refused)
    s = json.load(open(os.path.join(planted, "summary.json")))
    s["groups"] = []
    json.dump(s, open(os.path.join(planted, "summary.json"), "w"))
    out = os.path.join(work, "cmp_planted")
    r = run([adaptbench, "report", planted, "--baseline", results, "--out", out])
    if check(r.returncode == 0, f"planted x3: exit {r.returncode} {r.stderr}"):
        page = parse_page(os.path.join(out, "index.html"))
        changed = baseline_rows(page, "baseline-changes")
        check(changed and all(row["attrs"].get("data-method") == "lwpr" and
                              row["attrs"].get("data-metric") == "tracking_error" and
                              row["attrs"].get("data-verdict") == "regressed" and
                              "regression" in row["attrs"].get("class", "") for row in changed),
              f"the planted x3 rows are the changed rows, marked: {[r['attrs'] for r in changed]}")
        rest = [row for row in baseline_rows(page) if row not in changed]
        check(all(row["attrs"].get("data-verdict") == "identical" for row in rest),
              "every other row is identical")


def check_bad_input(adaptbench, results, work):
    r = run([adaptbench, "report", os.path.join(work, "no_such_dir")])
    check(r.returncode == 2 and "no_such_dir" in r.stderr, f"missing dir: {r.returncode} {r.stderr}")

    bad = os.path.join(work, "bad")
    shutil.rmtree(bad, ignore_errors=True)
    shutil.copytree(results, bad, ignore=shutil.ignore_patterns("report*"))
    victim = sorted(glob.glob(os.path.join(bad, "cells", "*.json")))[0]
    cell = json.load(open(victim))
    cell["status"] = 3
    json.dump(cell, open(victim, "w"))
    r = run([adaptbench, "report", bad, "--out", os.path.join(work, "bad_report")])
    check(r.returncode == 2 and os.path.basename(victim) in r.stderr and "/status" in r.stderr,
          f"invalid cell: exit {r.returncode}, {r.stderr}")
    check(not os.path.exists(os.path.join(work, "bad_report", "index.html")), "no report on error")
    r = run([adaptbench, "report", bad, "--allow-invalid", "--out", os.path.join(work, "bad_report")])
    if check(r.returncode == 0, f"--allow-invalid: exit {r.returncode} {r.stderr}"):
        page = parse_page(os.path.join(work, "bad_report", "index.html"))
        listed = [row for t in page.tables if "unreadable" in t["class"].split() for row in t["rows"][1:]]
        check(len(listed) == 1 and any(os.path.basename(victim) in c["text"] for c in listed[0]["cells"]),
              "--allow-invalid lists the invalid cell")

    # another schema version among version-2 cells
    cell["status"] = "ok"
    cell["schema_version"] = 1
    json.dump(cell, open(victim, "w"))
    r = run([adaptbench, "report", bad, "--out", os.path.join(work, "bad_report2")])
    check(r.returncode == 2 and "schema_version" in r.stderr, f"mixed versions: {r.returncode} {r.stderr}")

    # malformed JSON
    open(victim, "w").write("{\"schema_version\": 2,")
    r = run([adaptbench, "report", bad, "--out", os.path.join(work, "bad_report3")])
    check(r.returncode == 2 and os.path.basename(victim) in r.stderr, f"malformed: {r.returncode} {r.stderr}")

    # a cell listed in sweep.json without a file
    os.remove(victim)
    r = run([adaptbench, "report", bad, "--out", os.path.join(work, "bad_report4")])
    check(r.returncode == 2 and "missing" in r.stderr, f"missing cell: {r.returncode} {r.stderr}")

    # the front end missing
    empty = os.path.join(work, "empty_reports")
    os.makedirs(empty, exist_ok=True)
    r = run([adaptbench, "report", results, "--out", os.path.join(work, "x")], {"ADB_REPORTS_DIR": empty})
    check(r.returncode == 2 and "ci/setup.sh" in r.stderr, f"no node_modules: {r.returncode} {r.stderr}")

    r = run([adaptbench, "report", results, "--bogus"])
    check(r.returncode == 2, f"unknown option: exit {r.returncode}")


def png(width, height, rgb):
    """A valid PNG of one colour (zlib + CRC by hand: no imaging library needed)."""
    import struct
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    raw = b"".join(b"\x00" + bytes(rgb) * width for _ in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def check_estimates_and_snapshots(adaptbench, results, work):
    """A copy of the results where one cell reports context and load estimates and snapshots."""
    d = os.path.join(work, "estimates")
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(results, d, ignore=shutil.ignore_patterns("report*"))
    files = sorted(glob.glob(os.path.join(d, "cells", "*.json")))
    # an arm3 lwpr cell (a learned method: the other methods of the smoke sweep are bounds)
    victim = next(f for f in files if json.load(open(f))["status"] == "ok"
                  and json.load(open(f))["labels"]["method"] == "lwpr"
                  and json.load(open(f))["labels"]["robot"] == "arm3")
    cell = json.load(open(victim))
    # the series inline (a cell may hold them so, instead of in its series file)
    cell["series"] = load_series(victim)
    cell.pop("series_file", None)
    t = cell["series"]["t"]
    n = len(t)
    cell["series"]["context"] = [0 if i < n // 2 else 1 for i in range(n)]
    cell["series"]["estimated_context"] = [0 if i < n // 2 + 3 else 1 for i in range(n)]
    cell["series"]["posterior"] = [[0.9, 0.1] if i < n // 2 else [0.2, 0.8] for i in range(n)]
    cell["series"]["estimates"] = {"mass": {"unit": "kg", "estimate": [1.0 + 0.001 * i for i in range(n)],
                                            "truth": [1.0] * n}}
    cell["metrics"]["context"] = {"accuracy": 0.75, "names": ["none", "point_1kg"], "samples": 200,
                                  "confusion": [[90, 10], [40, 60]],
                                  "viterbi": {"accuracy": 0.9, "confusion": [[95, 5], [15, 85]]}}
    cell["metrics"]["separation"] = {"accuracy": [0.5, 0.7, 0.85], "samples": 200}
    cell["metrics"]["method"] = {
        "link": "hand",
        "identifiability": {
            "analytic": {"classes": {"m": "identifiable", "mcz": "unidentifiable"}, "rank": 1,
                         "singular_values": [1.5, 0.0]},
            "estimated": {"classes": {"m": "identifiable"}, "rank": 1, "singular_values": [1.25]}},
        "references": [{"name": "ref_a", "nmse": 0.02}, {"name": "ref_b", "nmse": 0.04}]}
    cid = cell["id"]
    snaps = []
    os.makedirs(os.path.join(d, "snapshots", cid))
    for k, label in enumerate(("start", "end")):
        rel = f"snapshots/{cid}/{k:02d}_{label}.png"
        open(os.path.join(d, rel), "wb").write(png(32, 24, (40 + 100 * k, 90, 160)))
        snaps.append({"file": rel, "t": float(k), "label": label, "iteration": k})
    cell["snapshots"] = snaps
    cell["filmstrip"] = f"snapshots/{cid}/filmstrip.png"
    open(os.path.join(d, cell["filmstrip"]), "wb").write(png(64, 24, (200, 200, 200)))
    json.dump(cell, open(victim, "w"))
    out = os.path.join(d, "report")
    r = run([adaptbench, "report", d, "--out", out])
    if not check(r.returncode == 0, f"estimates: exit {r.returncode} {r.stderr}"):
        return
    page = parse_page(os.path.join(out, "index.html"))
    est = [page.specs[i] for sec, i in page.charts if sec == "estimates"]
    check(len(est) == 6, f"estimates: {len(est)} charts (context, posterior, mass and its error, confusion, "
          "separation), expected 6")
    err = [s for s in est if s["title"].startswith("mass: estimate - truth over 1 seeds")]
    if check(len(err) == 1, "one estimate-error chart"):
        vals = err[0]["data"]["values"]
        tt = {tv: i for i, tv in enumerate(t)}
        check(all(abs(v["mean"] - 0.001 * tt[v["t"]]) < 1e-12 and v["min"] == v["max"] == v["mean"] for v in vals)
              and len(vals) > 0, "the estimate error is estimate - truth at every point")
    conf = [s for s in est if ": confusion (1 seed)" in s["title"]]
    if check(len(conf) == 1, "one confusion chart"):
        got = {(v["estimate"], v["true"], v["estimated"]): (v["samples"], v["share"]) for v in conf[0]["data"]["values"]}
        want = {("online", "none", "none"): (90, 0.9), ("online", "none", "point_1kg"): (10, 0.1),
                ("online", "point_1kg", "none"): (40, 0.4), ("online", "point_1kg", "point_1kg"): (60, 0.6),
                ("Viterbi", "none", "none"): (95, 0.95), ("Viterbi", "point_1kg", "point_1kg"): (85, 0.85)}
        for key, (count, share) in want.items():
            check(key in got and got[key][0] == count and abs(got[key][1] - share) < 1e-12,
                  f"confusion {key}: {got.get(key)}, expected {(count, share)}")
        check(not any(k[0] == "smoothed" for k in got), "no smoothed panel when the cell has none")
    sep = [s for s in est if s["title"].endswith("separation accuracy per EM iteration")]
    if check(len(sep) == 1, "one separation chart"):
        pts = sorted((v["iteration"], v["mean"], v["seeds"]) for v in sep[0]["data"]["values"])
        check(pts == [(0, 0.5, 1), (1, 0.7, 1), (2, 0.85, 1)], f"separation points {pts}")
    ctx = [s for s in est if s["title"].endswith(": context")]
    if check(len(ctx) == 1, "one context chart"):
        values = ctx[0]["data"]["values"]
        est_values = [v["context"] for v in values if v["which"] == "estimated"]
        true_values = [v["context"] for v in values if v["which"] == "true"]
        check(est_values == cell["series"]["estimated_context"][: len(est_values)] and len(est_values) == n,
              "estimated context values as in the cell")
        check(true_values == cell["series"]["context"], "true context values as in the cell")
    # the identifiability table: one row per parameter, the analytic class and the method's
    ident = [t for t in page.tables if t["section"] == "estimates" and "identifiability" in t["class"]]
    if check(len(ident) == 1, f"one identifiability table, got {len(ident)}"):
        rows = {r["cells"][0]["text"]: [c["text"] for c in r["cells"][1:]] for r in ident[0]["rows"][1:]}
        check(rows.get("m") == ["identifiable", "identifiable (1/1)"], f"identifiability row m: {rows.get('m')}")
        check(rows.get("mcz") == ["unidentifiable", "not estimated"], f"identifiability row mcz: {rows.get('mcz')}")
    check("ref_a 0.02, ref_b 0.04" in page.text, "the reference models' nMSE listed")
    for s_ in snaps + [{"file": cell["filmstrip"]}]:
        check(s_["file"] in page.images, f"snapshot {s_['file']} shown")
        copied = os.path.join(out, s_["file"])
        check(os.path.isfile(copied) and open(copied, "rb").read() == open(os.path.join(d, s_["file"]), "rb").read(),
              f"snapshot {s_['file']} copied into the report")
    with open(os.path.join(out, "expected_charts"), "w") as f:
        f.write(f"{len(page.specs)}\n")


def check_hostile_labels(adaptbench, results, work):
    """A copy of the results whose first load is named with the line and paragraph separators
    (U+2028, U+2029) and markup: the page escapes the markup, writes the separators as spaces in
    its chart specs, so every chart still draws (report_labels_browser)."""
    d = os.path.join(work, "labels")
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(results, d, ignore=shutil.ignore_patterns("report*"))
    first = json.load(open(sorted(glob.glob(os.path.join(d, "cells", "*.json")))[0]))["labels"]["load"]
    hostile = first + " \u2028line\u2029para </script><b>bold</b>"

    def rename(v):
        if isinstance(v, dict):
            return {k: rename(x) for k, x in v.items()}
        if isinstance(v, list):
            return [rename(x) for x in v]
        return hostile if v == first else v

    for f in glob.glob(os.path.join(d, "cells", "*.json")) + [os.path.join(d, "summary.json"),
                                                              os.path.join(d, "sweep.json")]:
        if os.path.isfile(f):
            json.dump(rename(json.load(open(f))), open(f, "w"))
    out = os.path.join(d, "report")
    r = run([adaptbench, "report", d, "--out", out])
    if not check(r.returncode == 0, f"hostile labels: exit {r.returncode} {r.stderr}"):
        return
    html = open(os.path.join(out, "index.html"), encoding="utf-8").read()
    scripts = re.findall(r"<script[^>]*>(.*?)</script>", html, flags=re.S)
    check(not any("\u2028" in sc or "\u2029" in sc for sc in scripts),
          "no raw U+2028 / U+2029 inside a <script>")
    check(any("line para" in sc for sc in scripts),
          "the label's separators are spaces in the chart specs (vega's expressions reject them)")
    check("<b>bold</b>" not in html, "the label's markup is escaped in the page")
    page = parse_page(os.path.join(out, "index.html"))
    with open(os.path.join(out, "expected_charts"), "w") as f:
        f.write(f"{len(page.specs)}\n")


def check_privileged_variant(adaptbench, results, work):
    """A copy of the results whose lwpr cells say they are privileged (as a learned method's
    variant run with the true models would): lwpr becomes a bound in every section, labelled with
    what its cells say, although its name is a learned method's."""
    d = os.path.join(work, "privileged")
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(results, d, ignore=shutil.ignore_patterns("report*"))
    for f in glob.glob(os.path.join(d, "cells", "*.json")):
        c = json.load(open(f))
        if c["config"]["method"]["name"] == "lwpr" and isinstance(c.get("costs"), dict):
            c["costs"]["privileged"] = True
            c["costs"]["privileged_by"] = "true dynamics per context"
            json.dump(c, open(f, "w"))
    out = os.path.join(d, "report")
    r = run([adaptbench, "report", d, "--out", out])
    if not check(r.returncode == 0, f"privileged variant: exit {r.returncode} {r.stderr}"):
        return
    page = parse_page(os.path.join(out, "index.html"))
    summary = json.load(open(os.path.join(d, "summary.json")))
    cells = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(d, "cells", "*.json")))]
    check(method_bounds(cells).get("lwpr") == "privileged", "privileged variant: lwpr cells marked")
    check(check_bounds(page, summary, cells, "privileged variant") > 0, "privileged variant: bound rows seen")
    labelled = [row for t in page.tables if "summary" in t["class"].split() for row in t["rows"][1:]
                if row["attrs"].get("data-method") == "lwpr"]
    check(labelled and all(r_["attrs"].get("data-bound-label") == "privileged: true dynamics per context"
                           for r_ in labelled), f"privileged variant: lwpr's bound label {labelled[:1]}")
    with open(os.path.join(out, "summary.csv"), newline="") as f:
        rows = [r_ for r_ in csv.DictReader(f) if r_["method"] == "lwpr"]
    check(rows and all(r_["bound"] == "privileged" for r_ in rows), "privileged variant: summary.csv bound column")


def check_paper_figures(adaptbench, results, work):
    """A front end whose paper_figures.json holds figures for the smoke sweep: one row per
    figure with the summary's mean, the ratio, the paper's ordering checked (held for pd above
    lwpr, broken for an oracle the 'paper' puts above pd), and the same rows in paper_figures.md."""
    src = os.environ.get("ADB_REPORTS_DIR") or os.path.join(os.path.dirname(__file__), "..", "..", "reports")
    front = os.path.join(work, "front")
    shutil.rmtree(front, ignore_errors=True)
    os.makedirs(front)
    for name in os.listdir(src):
        if name != "paper_figures.json":
            os.symlink(os.path.abspath(os.path.join(src, name)), os.path.join(front, name))
    summary = json.load(open(os.path.join(results, "summary.json")))
    load = summary["groups"][0]["load"]
    fig = lambda q, v, m: {"quantity": q, "source": "test", "value": v, "metric": "tracking_error",
                           "method": {"name": m}, "loads": [load]}
    json.dump({"sweeps": {"smoke": {"title": "test figures", "figures": [
        fig("pd error", 0.01, "pd"), fig("lwpr error", 0.001, "lwpr"), fig("oracle error", 0.1, "oracle"),
        fig("lwpr in a figure", None, "lwpr")]}}}, open(os.path.join(front, "paper_figures.json"), "w"))
    out = os.path.join(work, "papers")
    r = run([adaptbench, "report", results, "--out", out], env=dict(os.environ, ADB_REPORTS_DIR=front))
    if not check(r.returncode == 0, f"paper figures: exit {r.returncode} {r.stderr}"):
        return
    page = parse_page(os.path.join(out, "index.html"))
    rows = [row for t in page.tables if "paper" in t["class"].split() for row in t["rows"][1:]]
    check(len(rows) == 4, f"paper figures: {len(rows)} rows for 4 figures")
    robot = summary["groups"][0]["robot"]
    mean = {g["method"]: g["metrics"]["tracking_error"]["mean"] for g in summary["groups"]
            if g["robot"] == robot and g["load"] == load and g["noise"] == summary["groups"][0]["noise"]}
    texts = [[c["text"] for c in row["cells"]] for row in rows]
    for row, (method, paper) in zip(rows, [("pd", 0.01), ("lwpr", 0.001), ("oracle", 0.1)]):
        got = [float(c["attrs"]["data-mean"]) for c in row["cells"] if "data-mean" in c["attrs"]]
        check(got and close(got[0], mean[method]), f"paper figure {method}: {got} vs {mean[method]}")
    order = [t[4] for t in texts]
    # pd > lwpr as in the 'paper'; oracle < pd and < lwpr against the paper's order
    check(order[0].startswith("broken (1 of 2)") and order[1].startswith("broken (1 of 2)") and
          order[2].startswith("broken (0 of 2)"), f"paper orderings {order}")
    check("in a figure only" in texts[3][1], f"a figure without a value: {texts[3]}")
    md = open(os.path.join(out, "paper_figures.md"), encoding="utf-8").read()
    check(md.count("\n| ") == 5 and "pd error" in md and "broken (0 of 2)" in md,
          f"paper_figures.md: {md}")


def config_id(config):
    """A cell's id: the 64-bit FNV-1a hash of its configuration's compact JSON (sorted keys), as
    ConfigId in src/harness/sweep_config.cc computes it."""
    h = 0xcbf29ce484222325
    for b in json.dumps(config, sort_keys=True, separators=(",", ":"), ensure_ascii=False).encode():
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def check_censored_adaptation(adaptbench, results, work):
    """A copy of the results with switch metrics: a censored adaptation time is shown as censored
    ("> T s", "k of n recovered") in the summary, heatmaps and Methods compared, never starred
    and never coloured, even where its mean over the recovered switches is the smallest."""
    d = os.path.join(work, "censored")
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(results, d, ignore=shutil.ignore_patterns("report*"))
    summary = json.load(open(os.path.join(d, "summary.json")))
    index = json.load(open(os.path.join(d, "sweep.json")))
    files = sorted(glob.glob(os.path.join(d, "cells", "*.json")))
    cells = {f: json.load(open(f)) for f in files}
    robot = next(iter(cells.values()))["labels"]["robot"]
    lwpr = sorted((c for c in cells.values() if c["labels"]["robot"] == robot
                   and c["labels"]["method"] == "lwpr"), key=lambda c: c["seed"])
    group = next(g for g in summary["groups"] if g["robot"] == robot and g["method"] == "lwpr")
    load, noise = group["load"], group["noise"]
    check(len(lwpr) == 2 and all(c["labels"]["load"] == load for c in lwpr),
          "the smoke sweep has two lwpr seeds per robot")

    # the cells are what the report reads: each gets one switch after its first segment, with
    # the adaptation the case needs (a summary.json that states no group makes no claim)
    def switched(c, t, censored):
        first = c["metrics"]["segments"][0]
        seg = copy.deepcopy(first)
        seg.update({"start": first["end"] / 2, "context": 1, "adaptation_time": t, "censored": censored,
                    "before": {"context": 0, "settled_error": first.get("settled_error")},
                    "switch_error_ratio": 1.5, "settling_time": t, "settling_censored": censored})
        first["end"] = seg["start"]
        c["metrics"]["segments"] = [first, seg]
        c["metrics"]["summary"].update({"adaptation_time": t, "adaptation_censored": int(censored),
                                        "adaptation_censored_at": t if censored else None,
                                        "adaptation_recovered": 0.0 if censored else 1.0,
                                        "switch_error_ratio": 1.5})
        return c

    added = []
    # two more learned methods (copies of lwpr's cells): both recovered on every switch
    for name, t in (("lwpr-b", 3.0), ("lwpr-c", 4.0)):
        for c in lwpr:
            c2 = switched(copy.deepcopy(c), t, False)
            if "series_file" in c2:  # a copy under another id: its series inline
                c2["series"] = load_series(os.path.join(d, "cells", c["id"] + ".json"))
                c2.pop("series_file")
            c2["labels"]["method"] = name
            c2["config"]["method"]["label"] = name
            c2["id"] = config_id(c2["config"])
            added.append(c2)
    # lwpr: the smallest mean over its recovered switches, but 1 of 2 never recovered
    switched(lwpr[0], 0.5, False)
    switched(lwpr[1], 20.0, True)
    # on the other robot lwpr never recovered: no mean at all, "> 48 s"
    other = [g for g in summary["groups"] if g["robot"] != robot and g["method"] == "lwpr"]
    for c in cells.values():
        if c["labels"]["robot"] != robot and c["labels"]["method"] == "lwpr":
            switched(c, 48.0, True)
    for f, c in cells.items():
        json.dump(c, open(f, "w"))
    for c in added:
        json.dump(c, open(os.path.join(d, "cells", c["id"] + ".json"), "w"))
        index["cells"].append(c["id"])
    json.dump(index, open(os.path.join(d, "sweep.json"), "w"))
    # the summary of these cells, as the tool computes it: merge them into a new directory
    os.remove(os.path.join(d, "summary.json"))
    merged = d + "-merged"
    shutil.rmtree(merged, ignore_errors=True)
    r = run([adaptbench, "merge", d, "--out", merged])
    if not check(r.returncode == 0, f"merge of the edited cells: exit {r.returncode}: {r.stderr}"):
        return
    d = merged
    summary = json.load(open(os.path.join(d, "summary.json")))
    other = [g for g in summary["groups"] if g["robot"] != robot and g["method"] == "lwpr"]
    out = os.path.join(d, "report")
    page = check_report(adaptbench, d, out)
    if page is None:
        return
    # the summary tables
    found = {}
    for t in [t for t in page.tables if "summary" in t["class"].split()]:
        for row in t["rows"][1:]:
            a = row["attrs"]
            for c in row["cells"]:
                if c["attrs"].get("data-metric") == "adaptation_time":
                    found[(a["data-robot"], a["data-method"], a["data-load"], a["data-noise"])] = c
    mine = found.get((robot, "lwpr", load, noise))
    if check(mine is not None, "the censored adaptation time has a summary cell"):
        check("best" not in mine["attrs"].get("class", ""), f"a censored adaptation time is starred: {mine}")
        check("censored" in mine["attrs"].get("class", "") and mine["attrs"].get("data-censored") == "1 of 2",
              f"censored cell marked: {mine['attrs']}")
        check("censored" in mine["text"] and "1 of 2 recovered" in mine["text"], f"censored text: {mine['text']!r}")
    b = found.get((robot, "lwpr-b", load, noise))
    check(b is not None and "best" in b["attrs"].get("class", ""),
          f"the best recovered adaptation time is starred instead: {b}")
    for g in other:
        c = found.get((g["robot"], "lwpr", g["load"], g["noise"]))
        if check(c is not None, f"a never-recovered group has its adaptation cell: {g['robot']}"):
            check("> 48 s (0 of 2 recovered)" in c["text"] and "best" not in c["attrs"].get("class", ""),
                  f"never recovered shown as censored: {c['text']!r}")
    # no starred cell anywhere is censored
    for t in page.tables:
        for row in t["rows"][1:]:
            for c in row["cells"]:
                cls = c["attrs"].get("class", "").split()
                check(not ("best" in cls and "censored" in cls), f"starred and censored: {row['attrs']}")
    # the heatmap draws censored cells grey, outside the colour scale
    heat = [page.specs[i] for sec, i in page.charts
            if sec == "heatmaps" and page.specs[i]["title"] == f"{robot}: adaptation time"]
    if check(len(heat) == 1, f"one adaptation-time heatmap for {robot}"):
        pts = {p["method"]: p for p in heat[0]["data"]["values"] if p["load"] == load and p["noise"] == noise}
        check(pts.get("lwpr", {}).get("censored") is True and "mean" not in pts.get("lwpr", {}),
              f"heatmap: lwpr censored and uncoloured: {pts.get('lwpr')}")
        check(pts.get("lwpr-b", {}).get("mean") == 3.0, f"heatmap: lwpr-b coloured: {pts.get('lwpr-b')}")
        coloured = [u for u in layers(heat[0]) if "color" in u.get("encoding", {})
                    and u["encoding"]["color"].get("field") == "mean"]
        check(coloured and all(u.get("transform") == [{"filter": "!datum.censored"}] for u in coloured),
              "heatmap: the colour layer leaves censored cells out")
    # Methods compared: the adaptation column follows, with the recovered count
    rows = [r for t in page.tables if "compared" in t["class"].split() for r in t["rows"][1:]
            if r["attrs"].get("data-robot") == robot and r["attrs"].get("data-load") == load]
    adapt = {r["attrs"]["data-method"]: c for r in rows for c in r["cells"]
             if c["attrs"].get("data-metric") == "adaptation_time"}
    if check("lwpr" in adapt, "methods compared: lwpr's adaptation time"):
        check("censored" in adapt["lwpr"]["attrs"].get("class", "") and "1 of 2 recovered" in adapt["lwpr"]["text"],
              f"methods compared: censored adaptation {adapt['lwpr']}")
    if check("lwpr-b" in adapt, "methods compared: lwpr-b's adaptation time"):
        check("2 of 2 recovered" in adapt["lwpr-b"]["text"], f"methods compared: recovered count {adapt['lwpr-b']}")
    md = open(os.path.join(out, "methods_compared.md"), encoding="utf-8").read()
    check("1 of 2 recovered" in md, "methods_compared.md: the recovered count")
    with open(os.path.join(out, "expected_charts"), "w") as f:
        f.write(f"{len(page.specs)}\n")


def main():
    adaptbench, results, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    out = os.path.join(work, "report")
    page = check_report(adaptbench, results, out)
    if page is not None:
        with open(os.path.join(out, "expected_charts"), "w") as f:
            f.write(f"{len(page.specs)}\n")
    check_baseline(adaptbench, results, work)
    check_estimates_and_snapshots(adaptbench, results, work)
    check_censored_adaptation(adaptbench, results, work)
    check_hostile_labels(adaptbench, results, work)
    check_privileged_variant(adaptbench, results, work)
    check_paper_figures(adaptbench, results, work)
    check_bad_input(adaptbench, results, work)
    print(f"report_test: {len(FAILURES)} failures")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
