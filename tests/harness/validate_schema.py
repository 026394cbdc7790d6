#!/usr/bin/env python3
"""Validates adaptbench result directories against assets/schema/*.schema.json.

usage: validate_schema.py [--schemas DIR] [--per-dir] RESULT_DIR...

Checks DIR/cells/*.json (cell.schema.json), DIR/summary.json (summary.schema.json) and
DIR/sweep.json (sweep_index.schema.json), and that every file's schema_version is the one its
schema declares. With --per-dir, prints "valid DIR" or "invalid DIR" on stdout for each
directory (one process for many checks). Exits 0 when everything is valid, 1 otherwise (one line per problem), 2 on bad
usage.
"""

import argparse
import json
import pathlib
import sys

import jsonschema

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_SCHEMAS = HERE.parent.parent / "assets" / "schema"


def load_validator(path):
    schema = json.loads(path.read_text())
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema, format_checker=jsonschema.FormatChecker()), schema


def check(validator, schema, path, problems):
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        problems.append(f"{path}: cannot read: {e}")
        return
    for err in sorted(validator.iter_errors(doc), key=lambda e: list(e.path)):
        where = "/".join(str(p) for p in err.path) or "(root)"
        problems.append(f"{path}: {where}: {err.message}")
    expected = schema["properties"]["schema_version"]["const"]
    if isinstance(doc, dict) and doc.get("schema_version") != expected:
        problems.append(f"{path}: schema_version {doc.get('schema_version')!r}, expected {expected}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--schemas", type=pathlib.Path, default=DEFAULT_SCHEMAS)
    parser.add_argument("--per-dir", action="store_true")
    parser.add_argument("dirs", nargs="+", type=pathlib.Path)
    args = parser.parse_args()
    cell = load_validator(args.schemas / "cell.schema.json")
    summary = load_validator(args.schemas / "summary.schema.json")
    index = load_validator(args.schemas / "sweep_index.schema.json")
    problems = []
    checked = 0
    for d in args.dirs:
        before = len(problems)
        cells = sorted(p for p in (d / "cells").glob("*.json") if not p.name.startswith("."))
        if not cells:
            problems.append(f"{d}: no cell files in {d / 'cells'}")
        for p in cells:
            check(*cell, p, problems)
        for validator, name in ((summary, "summary.json"), (index, "sweep.json")):
            check(*validator, d / name, problems)
        checked += len(cells) + 2
        if args.per_dir:
            print(("valid " if len(problems) == before else "invalid ") + str(d))
    for p in problems:
        print(p, file=sys.stderr)
    print(f"validate_schema: {checked} files, {len(problems)} problems", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
