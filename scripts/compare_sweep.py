#!/usr/bin/env python3
"""Compares two `logpsm sweep` output folders value by value, timings aside.

    scripts/compare_sweep.py BEFORE AFTER [--max-report N]

Compared:
  - the format of every CSV and JSON file (its schema name and version; the version of the
    logpsm that wrote it may differ);
  - runs.csv: every column except those ending in `_s` (stage timings), rows matched by
    (scene, view, light, algorithm, texels);
  - histograms.csv: rows matched by key and metric;
  - cdf.csv, curve.csv: line by line;
  - every report.json under the folders (matched by relative path): all values, except the
    `timings_s` objects;
  - every PNG: the decoded pixels (the encoder's compression may differ, the image may not);
    every SVG: its text. Except the Pareto plots (plots/pareto_*), whose axis is seconds;
  - every EXR: byte for byte (the writer's settings are fixed, so equal channels give equal
    files).
Prints each difference (up to --max-report per file) and exits 1 if there is any, 0 if none.
Standard library only.
"""

import argparse
import csv
import json
import struct
import sys
import zlib
from pathlib import Path

KEY = ("scene", "view", "light", "algorithm", "texels")


class Report:
    def __init__(self, limit):
        self.limit = limit
        self.count = 0
        self.per_file = {}

    def diff(self, where, text):
        self.count += 1
        n = self.per_file.get(where, 0) + 1
        self.per_file[where] = n
        if n <= self.limit:
            print(f"{where}: {text}")
        elif n == self.limit + 1:
            print(f"{where}: ... (further differences not shown)")


def split_format(lines):
    """(the "# schema=NAME version=V" of a CSV's format line without its tool, the other lines)."""
    if lines and lines[0].startswith("# schema="):
        return lines[0].split(" tool=")[0], lines[1:]
    return None, lines


def read_rows(path):
    with open(path, newline="") as f:
        fmt, lines = split_format(f.read().splitlines())
    return fmt, list(csv.DictReader(lines))


def compare_format(rep, name, a, b):
    if a != b:
        rep.diff(name, f"format {a or '(none)'} != {b or '(none)'}")


def compare_keyed_csv(rep, name, a_dir, b_dir, key, skip=lambda column: False):
    a_path, b_path = a_dir / name, b_dir / name
    if not a_path.exists() or not b_path.exists():
        if a_path.exists() != b_path.exists():
            rep.diff(name, "present in only one folder")
        return
    (a_format, a_rows), (b_format, b_rows) = read_rows(a_path), read_rows(b_path)
    compare_format(rep, name, a_format, b_format)

    def index(rows):
        out = {}
        for r in rows:
            k = tuple(r.get(c, "") for c in key)
            out[k] = r  # the last row of a key wins, as the sweep's readers take it
        return out

    a, b = index(a_rows), index(b_rows)
    for k in sorted(set(a) | set(b)):
        if k not in a or k not in b:
            rep.diff(name, f"row {'|'.join(k)} only in {'after' if k in b else 'before'}")
            continue
        ra, rb = a[k], b[k]
        for column in sorted(set(ra) | set(rb)):
            if skip(column):
                continue
            va, vb = ra.get(column), rb.get(column)
            if va != vb:
                rep.diff(name, f"row {'|'.join(k)} column {column}: {va!r} != {vb!r}")


def compare_lines(rep, name, a_dir, b_dir):
    a_path, b_path = a_dir / name, b_dir / name
    if not a_path.exists() or not b_path.exists():
        if a_path.exists() != b_path.exists():
            rep.diff(name, "present in only one folder")
        return
    a_format, a = split_format(a_path.read_text().splitlines())
    b_format, b = split_format(b_path.read_text().splitlines())
    compare_format(rep, name, a_format, b_format)
    if len(a) != len(b):
        rep.diff(name, f"{len(a)} lines != {len(b)} lines")
    for n, (la, lb) in enumerate(zip(a, b), start=1):
        if la != lb:
            rep.diff(name, f"line {n}: {la!r} != {lb!r}")


def compare_json(rep, where, a, b, path="$"):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b), key=str):
            if k == "timings_s" or (path.endswith(".format") and k == "tool"):
                continue
            if k not in a or k not in b:
                rep.diff(where, f"{path}.{k} only in {'after' if k in b else 'before'}")
                continue
            compare_json(rep, where, a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            rep.diff(where, f"{path}: {len(a)} entries != {len(b)} entries")
        for n, (x, y) in enumerate(zip(a, b)):
            compare_json(rep, where, x, y, f"{path}[{n}]")
    elif type(a) is not type(b) or a != b:
        rep.diff(where, f"{path}: {a!r} != {b!r}")


def png_pixels(path):
    """(width, height, colour type, bit depth, raw unfiltered scanlines) of a non-interlaced PNG."""
    data = path.read_bytes()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, header = 8, [], None
    while pos + 8 <= len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if header is None:
        raise ValueError("no IHDR chunk")
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or interlace != 0 or colour not in (0, 2, 4, 6):
        raise ValueError(f"unsupported PNG (bit depth {depth}, colour type {colour})")
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[colour]
    raw = zlib.decompress(b"".join(idat))
    stride, bpp = width * channels, channels
    out = bytearray(stride * height)
    prev = bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        kind = raw[start]
        line = bytearray(raw[start + 1 : start + 1 + stride])
        if kind == 1:
            for x in range(bpp, stride):
                line[x] = (line[x] + line[x - bpp]) & 255
        elif kind == 2:
            for x in range(stride):
                line[x] = (line[x] + prev[x]) & 255
        elif kind == 3:
            for x in range(stride):
                left = line[x - bpp] if x >= bpp else 0
                line[x] = (line[x] + ((left + prev[x]) >> 1)) & 255
        elif kind == 4:
            for x in range(stride):
                a = line[x - bpp] if x >= bpp else 0
                b = prev[x]
                c = prev[x - bpp] if x >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        elif kind != 0:
            raise ValueError(f"unknown filter type {kind} in row {y}")
        out[y * stride : (y + 1) * stride] = line
        prev = line
    return width, height, colour, depth, bytes(out)


def timed_plot(rel):
    return rel.parts[:1] == ("plots",) and rel.name.startswith("pareto_")


def compare_files(rep, a_dir, b_dir, pattern, compare):
    a_files = {p.relative_to(a_dir) for p in a_dir.rglob(pattern)}
    b_files = {p.relative_to(b_dir) for p in b_dir.rglob(pattern)}
    a_files = {p for p in a_files if not timed_plot(p)}
    b_files = {p for p in b_files if not timed_plot(p)}
    for rel in sorted(a_files | b_files):
        if rel not in a_files or rel not in b_files:
            rep.diff(str(rel), f"only in {'after' if rel in b_files else 'before'}")
            continue
        compare(str(rel), a_dir / rel, b_dir / rel)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--max-report", type=int, default=20, help="differences shown per file")
    parser.add_argument("--no-images", action="store_true", help="skip PNG, SVG and EXR files")
    args = parser.parse_args()
    for d in (args.before, args.after):
        if not (d / "runs.csv").is_file():
            print(f"{d}: no runs.csv (not a sweep folder)", file=sys.stderr)
            return 2
    rep = Report(args.max_report)
    compare_keyed_csv(rep, "runs.csv", args.before, args.after, KEY, lambda c: c.endswith("_s"))
    compare_keyed_csv(rep, "histograms.csv", args.before, args.after, KEY + ("metric",))
    compare_lines(rep, "cdf.csv", args.before, args.after)
    compare_lines(rep, "curve.csv", args.before, args.after)

    def report_json(where, a, b):
        compare_json(rep, where, json.loads(a.read_text()), json.loads(b.read_text()))

    def png(where, a, b):
        try:
            pa, pb = png_pixels(a), png_pixels(b)
        except (ValueError, zlib.error) as e:
            rep.diff(where, f"cannot decode: {e}")
            return
        if pa[:4] != pb[:4]:
            rep.diff(where, f"size/format {pa[:4]} != {pb[:4]}")
        elif pa[4] != pb[4]:
            n = sum(1 for x, y in zip(pa[4], pb[4]) if x != y)
            rep.diff(where, f"{n} bytes of pixel data differ")

    def same_bytes(where, a, b):
        if a.read_bytes() != b.read_bytes():
            rep.diff(where, "files differ")

    def png_or_same(where, a, b):
        if a.read_bytes() != b.read_bytes():  # decoding in Python is slow: only when they differ
            png(where, a, b)

    compare_files(rep, args.before, args.after, "report.json", report_json)
    if not args.no_images:
        compare_files(rep, args.before, args.after, "*.png", png_or_same)
        compare_files(rep, args.before, args.after, "*.svg", same_bytes)
        compare_files(rep, args.before, args.after, "*.exr", same_bytes)
    if rep.count:
        print(f"{rep.count} difference(s)")
        return 1
    print("no differences (timings aside)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
