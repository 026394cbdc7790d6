#!/usr/bin/env python3
"""Reads a cell's series file (cells/<id>.series, src/results/series_file.h) in Python.

usage: read_series.py CELL.json       prints the cell's series as JSON (compact)

As a module: load_series(cell_json_path) returns the series (dict), decoded from the series file
the cell names (checked: size, checksum, header) or inline in older cells.
"""
import json
import struct
import sys
import zlib
from pathlib import Path

MAGIC = b"ADBSERIE"
HEADER = 40


def _varint(buf, at):
    v, shift = 0, 0
    while True:
        b = buf[at]
        at += 1
        v |= (b & 0x7F) << shift
        if not b & 0x80:
            return v, at
        shift += 7


def _unzigzag(v):
    return (v >> 1) ^ -(v & 1)


def decode(data, name="series file"):
    if len(data) < HEADER or data[:8] != MAGIC:
        raise ValueError(f"{name}: not a series file")
    version, layout, payload, raw_size, crc, hcrc = struct.unpack_from("<IIQQII", data, 8)
    if zlib.crc32(data[:36]) != hcrc or version != 1 or layout != 1:
        raise ValueError(f"{name}: bad header")
    if payload != len(data) - HEADER or zlib.crc32(data[HEADER:]) != crc:
        raise ValueError(f"{name}: truncated or corrupt")
    raw = zlib.decompress(data[HEADER:])
    assert len(raw) == raw_size
    n, at = _varint(raw, 0)
    tree, at = raw[at:at + n], at + n
    n, at = _varint(raw, at)
    ints, at = raw[at:at + n], at + n
    nd, at = _varint(raw, at)
    planes = [raw[at + b * nd: at + (b + 1) * nd] for b in range(8)]
    doubles = [sum(planes[b][i] << (8 * b) for b in range(8)) for i in range(nd)]
    st = {"t": 0, "i": 0, "d": 0}
    mask = (1 << 64) - 1

    def tv():
        v, st["t"] = _varint(tree, st["t"])
        return v

    def iv():
        v, st["i"] = _varint(ints, st["i"])
        return v

    def dv():
        v = doubles[st["d"]]
        st["d"] += 1
        return v

    def f64(u):
        return struct.unpack("<d", struct.pack("<Q", u))[0]

    def text():
        n = tv()
        s = tree[st["t"]: st["t"] + n].decode()
        st["t"] += n
        return s

    def node():
        tag = chr(tree[st["t"]])
        st["t"] += 1
        if tag == "O":
            return {text(): node() for _ in range(tv())}
        if tag == "A":
            return [node() for _ in range(tv())]
        if tag == "D":
            out, prev = [], 0
            for _ in range(tv()):
                prev = (prev + dv()) & mask
                out.append(f64(prev))
            return out
        if tag in "IU":
            out, prev = [], 0
            for _ in range(tv()):
                prev = (prev + _unzigzag(iv())) & mask
                out.append(prev - (1 << 64) if tag == "I" and prev >> 63 else prev)
            return out
        if tag == "d":
            return f64(dv())
        if tag == "i":
            return _unzigzag(iv())
        if tag == "u":
            return iv()
        if tag == "S":
            return text()
        return {"N": None, "T": True, "F": False}[tag]

    return node()


def load_series(cell_path):
    cell_path = Path(cell_path)
    cell = json.loads(cell_path.read_text())
    ref = cell.get("series_file")
    if ref is None:
        return cell["series"]
    data = (cell_path.parent / ref["name"]).read_bytes()
    if len(data) != ref["bytes"] or f"{zlib.crc32(data):08x}" != ref["crc32"]:
        raise ValueError(f"{ref['name']}: not the file the cell records")
    return decode(data, ref["name"])


if __name__ == "__main__":
    print(json.dumps(load_series(sys.argv[1])))
