#!/usr/bin/env python3
"""Whole-process compile times of two hint2c binaries side by side, in one run
(the before/after table of docs/results.md, "Compile time against the number
of propositions").

Usage: scripts/bench_compare.py OLD_HINT2C NEW_HINT2C [--reps 3] [--timeout 30] [--bench]

Times `compile SPEC --env specs/calvin/env.json` for every CALVIN spec, the
calvin-chain family with the env, and `inspect -f F --hoa` for the chain, GF
and F conjunction families (the formulas of `hint2c bench --family`), and
prints a Markdown table: before, after, speed-up.

With --bench, instead: `inspect -f F --hoa` for every bench formula
(tests/data/bench/results.csv), old then new per formula; prints the median
over formulas of each binary beside Spot's `wall_ms`, the formulas whose HOA
differ between the two, and the slowest formulas relative to Spot.
"""
import csv
import statistics
import argparse
import glob
import os
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CALVIN = ["drawer_open", "switch_on", "drawer_close", "switch_off", "button_pressed", "door_left", "door_right"]
ENV = "specs/calvin/env.json"


def family(name, n):
    names = [CALVIN[i % 7] for i in range(n)] if name == "calvin-chain" else [f"a{i}" for i in range(n)]
    if name == "gf-and":
        return " & ".join(f"G F {a}" for a in names)
    if name == "f-and":
        return " & ".join(f"F {a}" for a in names)
    s = names[-1]
    for a in reversed(names[:-1]):
        s = f"{a} & X F({s})"
    return f"F({s})"


def timed(exe, args, reps, timeout):
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        try:
            r = subprocess.run([exe] + args, cwd=ROOT, capture_output=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return None
        # 0: compiled; 1: refused (the P and T formulas of the bench), also timed.
        if r.returncode not in (0, 1):
            raise SystemExit(f"{exe} {args}: exit {r.returncode}: {r.stderr.decode()}")
        ts.append((time.perf_counter() - t0) * 1e3)
    ts.sort()
    return ts[len(ts) // 2]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--bench", action="store_true", help="the bench formulas instead of the families")
    a = ap.parse_args()
    if a.bench:
        return bench(a)
    rows = [(os.path.relpath(s, ROOT), ["compile", os.path.relpath(s, ROOT), "--env", ENV])
            for s in sorted(glob.glob(os.path.join(ROOT, "specs/calvin/*.spec")))]
    for name, sizes in [("calvin-chain", [8, 12, 16]), ("chain", [8, 10, 12, 16]), ("gf-and", [8, 10, 12]), ("f-and", [7, 8, 9])]:
        for n in sizes:
            f = family(name, n)
            args = ["compile", "-f", f, "--env", ENV] if name == "calvin-chain" else ["inspect", "-f", f, "--hoa"]
            rows.append((f"{name} n={n}", args))
    show = lambda x: f"> {a.timeout:.0f} s" if x is None else f"{x:.1f}"
    print("| input | before ms | after ms | speed-up |\n|---|---:|---:|---:|")
    for label, args in rows:
        reps = 1 if label.endswith(("n=9", "n=10", "n=12", "n=16")) and not label.startswith("calvin") else a.reps
        old, new = timed(a.old, args, reps, a.timeout), timed(a.new, args, reps, a.timeout)
        ratio = f"{old / new:.1f}×" if old and new else ""
        print(f"| {label} | {show(old)} | {show(new)} | {ratio} |")


def bench(a):
    with open(os.path.join(ROOT, "tests/data/bench/results.csv")) as f:
        rows = list(csv.DictReader(f))
    out = []
    for r in rows:
        args = ["inspect", "-f", r["formula"], "--hoa"]
        hoa = [subprocess.run([exe] + args, cwd=ROOT, capture_output=True, timeout=a.timeout).stdout
               for exe in (a.old, a.new)]
        old, new = timed(a.old, args, a.reps, a.timeout), timed(a.new, args, a.reps, a.timeout)
        out.append((r["index"], old, new, float(r["wall_ms"]), hoa[0] == hoa[1]))
    med = lambda k: statistics.median(x[k] for x in out)
    print(f"{len(out)} formulas, whole process, median of {a.reps} per formula, then over formulas:")
    print(f"old {med(1):.2f} ms, new {med(2):.2f} ms, Spot (wall_ms) {med(3):.2f} ms")
    print("HOA differs on:", [x[0] for x in out if not x[4]] or "none")
    print("| # | old ms | new ms | Spot ms | new / Spot |\n|---:|---:|---:|---:|---:|")
    for x in sorted(out, key=lambda x: -x[2] / x[3])[:8]:
        print(f"| {x[0]} | {x[1]:.1f} | {x[2]:.1f} | {x[3]:.1f} | {x[2] / x[3]:.2f} |")


if __name__ == "__main__":
    main()
