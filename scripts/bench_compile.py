#!/usr/bin/env python3
"""Whole-process time of `hint2c compile SPEC --env ENV -o OUT` for every spec in specs/.

Usage: scripts/bench_compile.py [--reps N] [--out FILE.json]

Builds the release binary, compiles each spec N times (default 21), and prints a
Markdown table: automaton states over Σ_M, artifact bytes, the env-relative and
classic stutter verdicts, and the median and maximum wall time per spec.
"""
import argparse
import glob
import json
import os
import statistics
import subprocess
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=21)
    ap.add_argument("--out")
    args = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "--locked", "-q", "--bin", "hint2c"], cwd=ROOT, check=True)
    exe = os.path.join(ROOT, "target", "release", "hint2c")
    specs = sorted(glob.glob(os.path.join(ROOT, "specs", "**", "*.spec"), recursive=True))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "a.json")
        for spec in specs:
            rel = os.path.relpath(spec, ROOT)
            env = os.path.join(ROOT, "specs", rel.split(os.sep)[1], "env.json")
            times = []
            for _ in range(args.reps):
                t = time.perf_counter()
                r = subprocess.run([exe, "compile", spec, "--env", env, "-o", out], capture_output=True)
                times.append((time.perf_counter() - t) * 1000.0)
                if r.returncode != 0:
                    raise SystemExit(f"{rel}: exit {r.returncode}\n{r.stderr.decode()}")
            with open(out) as f:
                a = json.load(f)
            rows.append({
                "spec": rel,
                "states": a["automaton"]["states"],
                "bytes": os.path.getsize(out),
                "stutter_invariant_env": a["stutter"]["invariant_env"],
                "stutter_invariant_classic": a["stutter"]["invariant_classic"],
                "median_ms": round(statistics.median(times), 2),
                "max_ms": round(max(times), 2),
            })
    yn = lambda b: "–" if b is None else ("yes" if b else "no")
    print("| spec | states | bytes | stutter (env) | stutter (classic) | median ms | max ms |")
    print("|---|---:|---:|---|---|---:|---:|")
    for r in rows:
        print(f"| {r['spec']} | {r['states']} | {r['bytes']} | {yn(r['stutter_invariant_env'])} | "
              f"{yn(r['stutter_invariant_classic'])} | {r['median_ms']} | {r['max_ms']} |")
    med = statistics.median(r["median_ms"] for r in rows)
    print(f"\nmedian over specs: {med:.2f} ms; slowest: {max(r['median_ms'] for r in rows):.2f} ms")
    if args.out:
        tmp = args.out + ".tmp"
        with open(tmp, "w") as f:
            json.dump({"reps": args.reps, "specs": rows}, f, indent=1)
            f.write("\n")
        os.replace(tmp, args.out)


if __name__ == "__main__":
    main()
