#!/usr/bin/env python3
"""Time of one guided decision, and the bundle's forward passes on both engines.

Usage: scripts/bench_guide.py [--bundle models/toy-squares] [--spec specs/toy-squares/rich.spec]
                              [--decisions 200] [--threads 1] [--out docs/results/bench-guide.json]

Builds the release binaries, compiles the spec, runs `hint2 bench-guide` (median
time per decision at K = 32, split into policy sampling, high-level scoring and
low-level steps; median forward passes on ONNX Runtime), then `hint2 bench-onnx`
on the bundle's three files and on a wider PyTorch-style MLP (ONNX Runtime beside
hint2's gradient engine, forward and forward + input gradient, B = 1 and 32).
Needs the `onnx` package of third_party/venv only to write the wide MLP.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def write_wide_mlp(path, sizes):
    import numpy as np
    import onnx
    from onnx import TensorProto, helper, numpy_helper
    rng = np.random.default_rng(3)
    nodes, inits, x = [], [], "x"
    for i, (a, b) in enumerate(zip(sizes, sizes[1:])):
        inits += [numpy_helper.from_array((rng.standard_normal((b, a)) / np.sqrt(a)).astype(np.float32), f"W{i}"),
                  numpy_helper.from_array(np.zeros(b, np.float32), f"b{i}")]
        nodes.append(helper.make_node("Gemm", [x, f"W{i}", f"b{i}"], [f"h{i}"], transB=1))
        x = f"h{i}"
        if i + 2 < len(sizes):
            nodes.append(helper.make_node("Relu", [x], [f"r{i}"]))
            x = f"r{i}"
    nodes.append(helper.make_node("Identity", [x], ["y"]))
    g = helper.make_graph(nodes, "wide_mlp", [helper.make_tensor_value_info("x", TensorProto.FLOAT, ["batch", sizes[0]])],
                          [helper.make_tensor_value_info("y", TensorProto.FLOAT, ["batch", sizes[-1]])], inits)
    m = helper.make_model(g, opset_imports=[helper.make_opsetid("", 17)])
    m.ir_version = 8
    onnx.save(m, path)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bundle", default="models/toy-squares")
    ap.add_argument("--spec", default="specs/toy-squares/rich.spec")
    ap.add_argument("--decisions", type=int, default=200)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out")
    args = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "--locked", "-q", "--bin", "hint2", "--bin", "hint2c"], cwd=ROOT, check=True)
    exe = os.path.join(ROOT, "target", "release")
    with tempfile.TemporaryDirectory() as tmp:
        art = os.path.join(tmp, "a.json")
        subprocess.run([os.path.join(exe, "hint2c"), "compile", args.spec, "--env",
                        os.path.join(os.path.dirname(args.spec), "env.json"), "-o", art], cwd=ROOT, check=True)
        out = os.path.join(tmp, "bench.json")
        subprocess.run([os.path.join(exe, "hint2"), "bench-guide", "--artifact", art, "--bundle", args.bundle,
                        "--decisions", str(args.decisions), "--threads", str(args.threads), "--json", out], cwd=ROOT, check=True)
        with open(out) as f:
            r = json.load(f)
    k = r["candidates"]
    files = [os.path.join(ROOT, p) if not os.path.isabs(p) else p for p in r["files"].values()]
    with tempfile.TemporaryDirectory() as tmp:
        # A wider MLP (as PyTorch exports nn.Linear + ReLU), beyond the bundle's sizes.
        wide = os.path.join(tmp, "wide_mlp_95-512x4-32.onnx")
        write_wide_mlp(wide, [95, 512, 512, 512, 512, 32])
        out = os.path.join(tmp, "onnx.json")
        subprocess.run([os.path.join(exe, "hint2"), "bench-onnx", *files, wide, "--batch", f"1,{k}",
                        "--threads", str(args.threads), "--json", out], cwd=ROOT, check=True)
        with open(out) as f:
            r["engines"] = json.load(f)
    if args.out:
        tmp = args.out + ".tmp"
        with open(tmp, "w") as f:
            json.dump(r, f, indent=1)
            f.write("\n")
        os.replace(tmp, args.out)


if __name__ == "__main__":
    sys.exit(main())
