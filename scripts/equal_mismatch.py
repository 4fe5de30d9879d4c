#!/usr/bin/env python3
"""Costs of each algorithm at the texel budget that gives a target mismatch.

Reads a sweep's runs.csv (docs/sweeps.md) over several texel budgets, averages each
(algorithm, budget) over its lights, and for each target mismatch fraction finds per algorithm
the budget that reaches it by interpolating log(mismatch) against log(texels) between the two
swept budgets that bracket it (mismatch falls roughly as a power of the budget). The cost columns
(depth and lookup DRAM bytes, cycles) are interpolated the same way, log against log. A target
outside an algorithm's swept range is reported as such, never extrapolated.

Usage: scripts/equal_mismatch.py RUNS.csv [--target F]... [--markdown]
Without --target the targets are the mismatch of each algorithm at the largest swept budget.
"""
import argparse
import csv
import math
import sys
from collections import defaultdict

COSTS = ["depth_dram_bytes", "lookup_dram_bytes", "cycles"]


def load(path):
    groups = defaultdict(lambda: defaultdict(list))
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            key = (row["algorithm"], int(row["texels"]))
            for col in ["mismatch_fraction"] + COSTS:
                groups[key][col].append(float(row[col]))
    curves = defaultdict(list)  # algorithm -> [(texels, means)] by texels
    for (algo, texels), cols in groups.items():
        curves[algo].append((texels, {c: sum(v) / len(v) for c, v in cols.items()}))
    for algo in curves:
        curves[algo].sort()
    return curves


def at_target(curve, target):
    """(texels, costs) where the mismatch curve crosses target, or None outside the swept range."""
    for (t0, m0), (t1, m1) in zip(curve, curve[1:]):
        lo, hi = sorted((m0["mismatch_fraction"], m1["mismatch_fraction"]))
        if not (lo <= target <= hi) or lo <= 0:
            continue
        y0, y1 = math.log(m0["mismatch_fraction"]), math.log(m1["mismatch_fraction"])
        w = 0.0 if y1 == y0 else (math.log(target) - y0) / (y1 - y0)
        texels = math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0)))
        costs = {}
        for c in COSTS:
            a, b = max(m0[c], 1.0), max(m1[c], 1.0)
            costs[c] = math.exp(math.log(a) + w * (math.log(b) - math.log(a)))
        return texels, costs
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs")
    ap.add_argument("--target", type=float, action="append", default=[])
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args()
    try:
        curves = load(args.runs)
    except (OSError, KeyError, ValueError) as e:
        print(f"equal_mismatch: {args.runs}: {e}", file=sys.stderr)
        return 2
    targets = args.target or sorted({c[-1][1]["mismatch_fraction"] for c in curves.values()},
                                    reverse=True)
    header = ["target mismatch", "algorithm", "texels", "side", "depth DRAM KiB",
              "lookup DRAM KiB", "cycles (k)"]
    rows = []
    for target in targets:
        for algo in curves:
            hit = at_target(curves[algo], target)
            if hit is None:
                lo = min(m["mismatch_fraction"] for _, m in curves[algo])
                hi = max(m["mismatch_fraction"] for _, m in curves[algo])
                rows.append([f"{target:.5f}", algo, f"outside the swept {lo:.5f}..{hi:.5f}",
                             "", "", "", ""])
                continue
            texels, costs = hit
            rows.append([f"{target:.5f}", algo, f"{texels:.0f}", f"{math.sqrt(texels):.0f}^2",
                         f"{costs['depth_dram_bytes'] / 1024:.0f}",
                         f"{costs['lookup_dram_bytes'] / 1024:.0f}",
                         f"{costs['cycles'] / 1000:.1f}"])
    if args.markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for r in rows:
            print("| " + " | ".join(r) + " |")
    else:
        w = csv.writer(sys.stdout)
        w.writerow(header)
        w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
