#!/usr/bin/env python3
"""Whole-process time of `hint2c inspect -f FORMULA --hoa` over the bench formulas.

Usage: scripts/bench_inspect.py [--reps N] [--mode hoa|json] [--out FILE.json]

Builds the release binary, runs every formula of tests/data/bench/formulas.ltl
N times (default 5), and reports the median over formulas of each formula's
median time, beside the median of Spot's `wall_ms` (ltl2tgba -D -B, measured on
the same kind of machine; see tests/data/bench/README.md).
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--out")
    ap.add_argument("--mode", choices=["hoa", "json"], default="hoa")
    args = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "--locked", "-q", "--bin", "hint2c"], cwd=ROOT, check=True)
    exe = os.path.join(ROOT, "target", "release", "hint2c")
    with open(os.path.join(ROOT, "tests", "data", "bench", "results.csv")) as f:
        rows = list(csv.DictReader(f))
    per_formula = []
    for row in rows:
        times = []
        for _ in range(args.reps):
            t0 = time.perf_counter()
            r = subprocess.run([exe, "inspect", "-f", row["formula"], "--" + args.mode], capture_output=True)
            times.append((time.perf_counter() - t0) * 1000.0)
            # Exit 1 is a refused (P/T) formula: still a complete run.
            if r.returncode not in (0, 1) or (r.returncode == 1 and row["sem_class"] not in "PT"):
                sys.exit(f"formula {row['index']} failed: {r.stderr.decode()}")
        per_formula.append({"index": int(row["index"]), "ms": statistics.median(times),
                            "spot_wall_ms": float(row["wall_ms"])})
    ours = statistics.median(p["ms"] for p in per_formula)
    spot = statistics.median(p["spot_wall_ms"] for p in per_formula)
    summary = {"mode": args.mode, "formulas": len(per_formula), "reps": args.reps,
               "median_ms": round(ours, 3), "max_ms": round(max(p["ms"] for p in per_formula), 3),
               "spot_wall_median_ms": spot}
    print(json.dumps(summary, indent=2))
    if args.out:
        tmp = args.out + ".tmp"
        with open(tmp, "w") as f:
            json.dump({"summary": summary, "per_formula": per_formula}, f, indent=1)
        os.replace(tmp, args.out)


if __name__ == "__main__":
    main()
