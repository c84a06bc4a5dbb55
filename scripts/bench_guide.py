#!/usr/bin/env python3
"""Time of one guided decision, and hint2's forward passes beside onnxruntime's.

Usage: scripts/bench_guide.py [--bundle models/toy-squares] [--spec specs/toy-squares/rich.spec]
                              [--decisions 200] [--out docs/results/bench-guide.json]

Builds the release binaries, compiles the spec, runs `hint2 bench-guide` (median
time per decision at K = 32, split into policy sampling, high-level scoring and
low-level steps; median forward passes), then times the same ONNX files with
onnxruntime (CPU, one thread, from third_party/venv: the benchmark only) at the
same batch sizes, and prints the ratios.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def ort_median(path, batch, reps=300):
    import numpy as np
    import onnxruntime as ort
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    so.inter_op_num_threads = 1
    s = ort.InferenceSession(path, so, providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(7)
    feeds = {}
    for i in s.get_inputs():
        shape = [batch if not isinstance(d, int) else d for d in i.shape]
        feeds[i.name] = rng.uniform(-1, 1, size=shape).astype(np.float32)
    for _ in range(20):
        s.run(None, feeds)
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        s.run(None, feeds)
        ts.append((time.perf_counter() - t) * 1000.0)
    ts.sort()
    return ts[len(ts) // 2]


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
                        "--decisions", str(args.decisions), "--json", out], cwd=ROOT, check=True)
        with open(out) as f:
            r = json.load(f)
    k = r["candidates"]
    fw = r["forward_median_ms"]
    files = {m: os.path.join(ROOT, p) if not os.path.isabs(p) else p for m, p in r["files"].items()}
    rows = [("policy", k, fw["policy_b32_ms"]), ("hi", k, fw["hi_b32_ms"]), ("lo", 1, fw["lo_b1_ms"]), ("lo", k, fw["lo_b32_ms"])]
    comp = []
    print("\nforward pass, median ms (one thread)   hint2     onnxruntime   ratio")
    for m, b, ours in rows:
        theirs = ort_median(files[m], b)
        comp.append({"model": m, "batch": b, "hint2_ms": ours, "onnxruntime_ms": theirs, "ratio": ours / theirs})
        print(f"  {m:<6} B={b:<3}                       {ours:8.4f}   {theirs:10.4f}   {ours / theirs:6.2f}")
    # A wider MLP (as PyTorch exports nn.Linear + ReLU), beyond the bundle's sizes.
    with tempfile.TemporaryDirectory() as tmp:
        wide = os.path.join(tmp, "wide_mlp.onnx")
        write_wide_mlp(wide, [95, 512, 512, 512, 512, 32])
        out = subprocess.run([os.path.join(exe, "hint2"), "bench-onnx", wide, "--batch", str(k)],
                             cwd=ROOT, check=True, capture_output=True, text=True).stdout
        ours = float(out.split("median ")[1].split(" ms")[0])
        theirs = ort_median(wide, k)
    comp.append({"model": "wide-mlp 95-512x4-32 relu", "batch": k, "hint2_ms": ours, "onnxruntime_ms": theirs,
                 "ratio": ours / theirs})
    print(f"  {'wide':<6} B={k:<3}                       {ours:8.4f}   {theirs:10.4f}   {ours / theirs:6.2f}"
          "   (95-512x4-32 ReLU MLP, not in the bundle)")
    r["forward_vs_onnxruntime"] = comp
    if args.out:
        tmp = args.out + ".tmp"
        with open(tmp, "w") as f:
            json.dump(r, f, indent=1)
            f.write("\n")
        os.replace(tmp, args.out)


if __name__ == "__main__":
    sys.exit(main())
