"""The Python call overhead of `Artifact.score` at K = 32: the Python call,
the same work looped in Rust (no Python in the loop), and a plain numpy
implementation of Proposition 1, side by side in one run.

Build the package in release mode first (a debug build measures the debug
build):
    VIRTUAL_ENV=third_party/venv third_party/venv/bin/maturin develop --release -m python/Cargo.toml
    third_party/venv/bin/python python/bench/bench_score.py [--json OUT]
"""

import argparse
import json
import pathlib
import platform
import time
import warnings

import numpy as np

import hint2
from hint2 import _native

ROOT = pathlib.Path(__file__).resolve().parents[2]

# (spec, env, N): the bundles' own segment counts (toy-squares 2, calvin-ur5e 1) and a longer horizon.
CASES = [
    ("specs/toy-squares/rich.spec", "specs/toy-squares/env.json", 2),
    ("specs/toy-squares/rich.spec", "specs/toy-squares/env.json", 8),
    ("specs/calvin/cyclic.spec", "specs/calvin/env.json", 1),
    ("specs/calvin/branched.spec", "specs/calvin/env.json", 4),
]
K = 32


class NumpyScore:
    """J = Σ_k vᵀ α_k, vectorized over candidates, from the artifact's JSON."""

    def __init__(self, art):
        doc = json.loads(art.to_json())
        delta = np.array(doc["automaton"]["delta_hi"])  # [Q, S]
        q_n, s_n = delta.shape
        self.member = np.zeros((s_n, len(doc["labels"])), dtype=bool)
        for h, s in enumerate(doc["sigma_m"]):
            self.member[h, s] = True
        self.t = np.zeros((s_n, q_n, q_n))
        for q in range(q_n):
            for h in range(s_n):
                self.t[h, q, delta[q, h]] = 1.0
        self.v = np.array(doc["potentials"])

    def __call__(self, q, probs):
        u = np.where(self.member, probs[:, :, None, :], 1.0 - probs[:, :, None, :]).prod(-1)
        p = u / u.sum(-1, keepdims=True)
        m = np.einsum("kns,sqr->knqr", p, self.t)
        alpha = np.zeros((probs.shape[0], self.v.size))
        alpha[:, q] = 1.0
        j = np.zeros(probs.shape[0])
        for n in range(probs.shape[1]):
            alpha = np.einsum("kq,kqr->kr", alpha, m[:, n])
            j += alpha @ self.v
        return j


def per_call(f, budget=0.5):
    """Median seconds per call over batches filling about `budget` seconds."""
    f()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < 0.05:
        f()
        n += 1
    batch = max(1, n)
    times = []
    t_end = time.perf_counter() + budget
    while time.perf_counter() < t_end or len(times) < 5:
        t = time.perf_counter()
        for _ in range(batch):
            f()
        times.append((time.perf_counter() - t) / batch)
    return float(np.median(times))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="write the rows here too")
    args = ap.parse_args()
    rows = []
    for spec, env, n in CASES:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", hint2.SpecWarning)
            art = hint2.compile(ROOT / spec, env=ROOT / env)
        probs = np.random.default_rng(0).uniform(0.02, 0.98, size=(K, n, len(art.labels)))
        ref = NumpyScore(art)
        q = art.initial
        np.testing.assert_allclose(ref(q, probs), art.score(q, probs), rtol=1e-10)
        reps = 2000
        rust = _native.bench_score_rust(art, q, probs, reps)
        py = per_call(lambda: art.score(q, probs))
        py_grad = per_call(lambda: art.score_grad(q, probs))
        py32 = per_call(lambda p=probs.astype(np.float32): art.score(q, p))
        npy = per_call(lambda: ref(q, probs))
        rows.append({
            "spec": spec, "states": art.states, "labels": len(art.labels),
            "sigma_m": len(art.sigma_m), "K": K, "N": n,
            "rust_us": rust * 1e6, "python_us": py * 1e6, "python_f32_us": py32 * 1e6,
            "python_grad_us": py_grad * 1e6, "numpy_us": npy * 1e6,
        })
    print(f"# score at K = {K}; µs per call (median); {platform.python_implementation()} {platform.python_version()}, numpy {np.__version__}")
    print("| spec | Q | L | Σ_M | N | in Rust | Python call | overhead | Python, float32 | score_grad | numpy | numpy / Python |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['spec']} | {r['states']} | {r['labels']} | {r['sigma_m']} | {r['N']} | {r['rust_us']:.1f} | "
              f"{r['python_us']:.1f} | {r['python_us'] - r['rust_us']:+.1f} | {r['python_f32_us']:.1f} | "
              f"{r['python_grad_us']:.1f} | {r['numpy_us']:.1f} | {r['numpy_us'] / r['python_us']:.1f}× |")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
