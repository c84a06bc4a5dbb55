"""Writes the ONNX fixture zoo of tests/data/exports/ with PyTorch's own exporters.

Run by hand, never by the test suite:

    bash scripts/setup-export-venv.sh
    third_party/export-venv/bin/python scripts/export_fixtures.py [--out tests/data/exports] [--bench-out DIR [--bench-shapes calvin|toy]]

Versions (pinned with hashes in scripts/export-requirements.txt): PyTorch 2.15.0 (CPU),
onnx 1.23.2, onnxscript 0.7.2 (the dynamo exporter's backend), onnxruntime 1.32.0, numpy 2.4.6.

Every model is exported twice, and the files are exactly what the exporter wrote (no shape
inference, no simplification, no re-saving):

- ``<name>.ts.onnx``: the TorchScript exporter, ``torch.onnx.export(..., dynamo=False,
  opset_version=17, dynamic_axes={every input and output: {0: "batch"}})``, weights inline;
- ``<name>.dynamo.onnx`` + ``<name>.dynamo.onnx.data``: the default (torch.export) exporter,
  ``torch.onnx.export(..., dynamo=True, opset_version=18, dynamic_shapes={every input:
  {0: Dim("batch")}})`` with its default ``external_data=True`` (weights in the side file,
  referenced by a relative path).

The dynamo exporter records each node's Python stack trace (this script's absolute path and
line numbers) in the node's ``metadata_props``, so editing this file or running it from another
checkout changes the bytes of the ``.dynamo.onnx`` files (not the graph or the weights); the
other files are byte for byte reproducible.

Each file is run by onnxruntime (CPUExecutionProvider, one thread) on a fixed batch of 3 and
checked against the PyTorch module (max abs diff <= 1e-4; batches of 1 and 5 are checked too,
not stored); inputs and outputs go to ``<name>.<exporter>.io.npz`` (``np.savez``, keys
``input.<name>`` / ``output.<name>``, float32). ``zoo.json`` lists every file with its role,
declared interface (dim 0 is ``"batch"``), parameter count, torch version and opset.

The models (written for this project from the published descriptions of diffusion_policy's
architectures and of the paper's Appendix E; untrained, deterministic seeds), all float32 with
batch B free, at the Toy Squares shapes S = 2 (state), A = 2 (action), L = 4 (labels),
T_o = 1 (observation steps), H = 16 (prediction horizon), C = 8 (hi action chunk),
N = 2 (hi label segments):

- ``unet`` (policy): diffusion_policy's ConditionalUnet1D for low-dim observations, down_dims
  (32, 64), kernel 3, timestep embedding 32, GroupNorm(8), FiLM scale and bias, global
  conditioning = flatten(obs); keeps ``timesteps.expand(sample.shape[0])``.
- ``transformer`` (policy): diffusion_policy's TransformerForDiffusion, 2 decoder layers,
  d = 64, 4 heads, GELU, pre-norm, time token + observation tokens as memory through a
  Linear-Mish-Linear encoder, explicit causal and memory masks, ``tgt_is_causal=False``.
- ``mlp_policy`` (policy): concat(flatten(obs), flatten(sample), sinusoidal(t, 32)) ->
  3 x 256 Mish -> H*A, reshaped with ``x.reshape(x.shape[0], H, A)``.
- ``hi`` (hi): the high-level label world model: MLP encoders (32 wide, 2 layers) for the
  state, the current label vector and the flattened action chunk, concatenated, then a
  64-wide MLP head -> N*L logits of the next N distinct label sets, reshaped to [B, N, L].
- ``lo`` (lo): the low-level one-step dynamics model: concat(state, action) -> 4 hidden
  layers of 64 (Mish, dropout 0.02, exported in eval mode) -> state delta.

Interfaces (the hint2 bundle contract): policies ``obs`` [B, T_o, S], ``sample`` [B, H, A],
``timestep`` [B] (float holding an integer step 0-99) -> ``noise`` [B, H, A]; hi ``state``
[B, S], ``label`` [B, L], ``actions`` [B, C, A] -> ``logits`` [B, N, L]; lo ``state`` [B, S],
``action`` [B, A] -> ``delta`` [B, S].

Initialisation: PyTorch's default initialisers, except that every module is re-initialised
in turn (so that the deep-copied layers of nn.TransformerDecoder differ), the affine
parameters of GroupNorm / LayerNorm are drawn around (1, 0) with std 0.1 and every other
parameter left constant (zero biases of the attention layers, the learned positional
embeddings) gets noise of std 0.02, so that no parameter is a trivial constant.

``--bench-out DIR`` (for benchmarks only; use a git-ignored folder such as
target/bench-models) also writes bigger models at CALVIN-like shapes (S = 23, A = 7, L = 7,
T_o = 2, H = 16, C = 8, N = 2) with the dynamo exporter (and the TorchScript one for lo):
``unet-default`` (down_dims (256, 512, 1024), kernel 5, embedding 256: diffusion_policy's
low-dim default), ``unet-small`` ((64, 128, 256), kernel 5, 64), ``transformer`` (4 layers,
d = 128, 4 heads), ``lo-paper`` (23 + 7 -> 512 x 4 -> 23) and ``hi-paper`` (encoders 128 x 2,
head 256 x 2: the paper gives no widths for the high-level model, these are ours), and prints
each model's parameter count and its onnxruntime forward time at B = 32 on one thread.
"""

import argparse
import json
import math
import re
import sys
import time
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import torch
import torch.nn as nn

ROOT = Path(__file__).resolve().parent.parent
TOL = 1e-4
TS_OPSET = 17
DYNAMO_OPSET = 18
REF_BATCH = 3
EXTRA_BATCHES = (1, 5)

TOY = dict(S=2, A=2, L=4, T_o=1, H=16, C=8, N=2)
CALVIN = dict(S=23, A=7, L=7, T_o=2, H=16, C=8, N=2)


# ---------------------------------------------------------------- building blocks


class SinusoidalEmbedding(nn.Module):
    """[B] float steps -> [B, dim]: sin of the first half of the frequencies, then cos."""

    def __init__(self, dim):
        super().__init__()
        assert dim % 2 == 0 and dim >= 4
        self.dim = dim

    def forward(self, t):
        half = self.dim // 2
        step = math.log(10000.0) / (half - 1)
        freqs = torch.exp(torch.arange(half, device=t.device, dtype=t.dtype) * -step)
        angles = t[:, None] * freqs[None, :]
        return torch.cat([torch.sin(angles), torch.cos(angles)], dim=-1)


class ConvNormMish(nn.Module):
    """diffusion_policy's Conv1dBlock: Conv1d (same padding) -> GroupNorm -> Mish."""

    def __init__(self, cin, cout, kernel, groups=8):
        super().__init__()
        self.conv = nn.Conv1d(cin, cout, kernel, padding=kernel // 2)
        self.norm = nn.GroupNorm(groups, cout)
        self.act = nn.Mish()

    def forward(self, x):
        return self.act(self.norm(self.conv(x)))


class FiLMResBlock(nn.Module):
    """diffusion_policy's ConditionalResidualBlock1D with per-channel FiLM scale and bias."""

    def __init__(self, cin, cout, cond_dim, kernel, groups=8):
        super().__init__()
        self.cout = cout
        self.block1 = ConvNormMish(cin, cout, kernel, groups)
        self.block2 = ConvNormMish(cout, cout, kernel, groups)
        self.film = nn.Sequential(nn.Mish(), nn.Linear(cond_dim, 2 * cout))
        self.skip = nn.Conv1d(cin, cout, 1) if cin != cout else nn.Identity()

    def forward(self, x, cond):
        h = self.block1(x)
        film = self.film(cond).reshape(cond.shape[0], 2, self.cout, 1)
        h = film[:, 0] * h + film[:, 1]
        h = self.block2(h)
        return h + self.skip(x)


class ConditionalUnet1D(nn.Module):
    """diffusion_policy's ConditionalUnet1D (global conditioning = flattened observations)."""

    def __init__(self, S, A, T_o, down_dims, kernel, dsed, groups=8):
        super().__init__()
        cond_dim = dsed + T_o * S
        self.time_mlp = nn.Sequential(
            SinusoidalEmbedding(dsed),
            nn.Linear(dsed, 4 * dsed),
            nn.Mish(),
            nn.Linear(4 * dsed, dsed),
        )
        dims = [A] + list(down_dims)
        pairs = list(zip(dims[:-1], dims[1:]))
        self.down = nn.ModuleList()
        for i, (cin, cout) in enumerate(pairs):
            last = i == len(pairs) - 1
            self.down.append(nn.ModuleList([
                FiLMResBlock(cin, cout, cond_dim, kernel, groups),
                FiLMResBlock(cout, cout, cond_dim, kernel, groups),
                nn.Identity() if last else nn.Conv1d(cout, cout, 3, stride=2, padding=1),
            ]))
        mid = dims[-1]
        self.mid = nn.ModuleList([
            FiLMResBlock(mid, mid, cond_dim, kernel, groups),
            FiLMResBlock(mid, mid, cond_dim, kernel, groups),
        ])
        # One up level per down level but the deepest; each undoes one Downsample1d.
        self.up = nn.ModuleList()
        for cin, cout in reversed(pairs[1:]):
            self.up.append(nn.ModuleList([
                FiLMResBlock(2 * cout, cin, cond_dim, kernel, groups),
                FiLMResBlock(cin, cin, cond_dim, kernel, groups),
                nn.ConvTranspose1d(cin, cin, 4, stride=2, padding=1),
            ]))
        self.final = nn.Sequential(
            ConvNormMish(down_dims[0], down_dims[0], kernel, groups),
            nn.Conv1d(down_dims[0], A, 1),
        )

    def forward(self, obs, sample, timestep):
        # Positive axes: with moveaxis(-1, -2) the TorchScript exporter (torch 2.15) writes a
        # Transpose with perm [0, -1, 1], which onnxruntime rejects, and a garbage output shape.
        x = sample.moveaxis(2, 1)  # [B, A, H]
        timesteps = timestep
        if timesteps.dim() == 0:
            timesteps = timesteps[None]
        timesteps = timesteps.expand(sample.shape[0])
        cond = torch.cat([self.time_mlp(timesteps), torch.flatten(obs, 1)], dim=-1)
        skips = []
        for res1, res2, down in self.down:
            x = res2(res1(x, cond), cond)
            skips.append(x)
            x = down(x)
        for res in self.mid:
            x = res(x, cond)
        for res1, res2, up in self.up:
            x = torch.cat([x, skips.pop()], dim=1)
            x = res2(res1(x, cond), cond)
            x = up(x)
        x = self.final(x)
        return x.moveaxis(1, 2)  # [B, H, A]


class TransformerForDiffusion(nn.Module):
    """diffusion_policy's TransformerForDiffusion (observations as conditioning tokens)."""

    def __init__(self, S, A, T_o, H, d, layers, heads):
        super().__init__()
        self.action_emb = nn.Linear(A, d)
        self.pos = nn.Parameter(torch.zeros(1, H, d))
        self.time_emb = SinusoidalEmbedding(d)
        self.obs_emb = nn.Linear(S, d)
        self.cond_pos = nn.Parameter(torch.zeros(1, 1 + T_o, d))
        self.cond_encoder = nn.Sequential(nn.Linear(d, 4 * d), nn.Mish(), nn.Linear(4 * d, d))
        layer = nn.TransformerDecoderLayer(
            d_model=d, nhead=heads, dim_feedforward=4 * d, dropout=0.0,
            activation="gelu", batch_first=True, norm_first=True)
        self.decoder = nn.TransformerDecoder(layer, num_layers=layers)
        self.ln_f = nn.LayerNorm(d)
        self.head = nn.Linear(d, A)
        # Additive float masks (0 where attending is allowed, -inf elsewhere).
        allowed = torch.tril(torch.ones(H, H, dtype=torch.bool))
        self.register_buffer("causal_mask", torch.zeros(H, H).masked_fill(~allowed, float("-inf")))
        t = torch.arange(H)[:, None]
        s = torch.arange(1 + T_o)[None, :]
        allowed = t >= (s - 1)
        self.register_buffer("memory_mask", torch.zeros(H, 1 + T_o).masked_fill(~allowed, float("-inf")))

    def forward(self, obs, sample, timestep):
        timesteps = timestep
        if timesteps.dim() == 0:
            timesteps = timesteps[None]
        timesteps = timesteps.expand(sample.shape[0])
        cond = torch.cat([self.time_emb(timesteps).unsqueeze(1), self.obs_emb(obs)], dim=1)
        memory = self.cond_encoder(cond + self.cond_pos[:, : cond.shape[1], :])
        x = self.action_emb(sample)
        x = x + self.pos[:, : x.shape[1], :]
        x = self.decoder(x, memory, tgt_mask=self.causal_mask, memory_mask=self.memory_mask,
                         tgt_is_causal=False, memory_is_causal=False)
        return self.head(self.ln_f(x))


def mish_mlp(sizes, dropout=0.0, last_act=False):
    layers = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
        layers.append(nn.Linear(a, b))
        if i < len(sizes) - 2 or last_act:
            layers.append(nn.Mish())
            if dropout > 0:
                layers.append(nn.Dropout(dropout))
    return nn.Sequential(*layers)


class MlpPolicy(nn.Module):
    def __init__(self, S, A, T_o, H, width=256, depth=3, temb=32):
        super().__init__()
        self.H, self.A = H, A
        self.temb = SinusoidalEmbedding(temb)
        self.net = mish_mlp([T_o * S + H * A + temb] + [width] * depth + [H * A])

    def forward(self, obs, sample, timestep):
        x = torch.cat([torch.flatten(obs, 1), torch.flatten(sample, 1), self.temb(timestep)], dim=-1)
        x = self.net(x)
        return x.reshape(x.shape[0], self.H, self.A)


class HiWorldModel(nn.Module):
    """Paper Appendix E: MLP encoders for state, label vector and action chunk, an MLP head."""

    def __init__(self, S, A, L, C, N, enc=32, head=64):
        super().__init__()
        self.N, self.L = N, L
        self.state_enc = mish_mlp([S, enc, enc], last_act=True)
        self.label_enc = mish_mlp([L, enc, enc], last_act=True)
        self.action_enc = mish_mlp([C * A, enc, enc], last_act=True)
        self.head = mish_mlp([3 * enc, head, head, N * L])

    def forward(self, state, label, actions):
        z = torch.cat([self.state_enc(state), self.label_enc(label),
                       self.action_enc(torch.flatten(actions, 1))], dim=-1)
        return self.head(z).reshape(-1, self.N, self.L)


class LoWorldModel(nn.Module):
    """Paper Appendix E: one-step dynamics MLP, depth 4, dropout 0.02 -> state delta."""

    def __init__(self, S, A, width=64, depth=4, dropout=0.02):
        super().__init__()
        self.net = mish_mlp([S + A] + [width] * depth + [S], dropout=dropout)

    def forward(self, state, action):
        return self.net(torch.cat([state, action], dim=-1))


# ---------------------------------------------------------------- the zoo

POLICY_IO = (["obs", "sample", "timestep"], ["noise"])
HI_IO = (["state", "label", "actions"], ["logits"])
LO_IO = (["state", "action"], ["delta"])


def input_shapes(role, d):
    if role == "policy":
        return {"obs": [d["T_o"], d["S"]], "sample": [d["H"], d["A"]], "timestep": []}
    if role == "hi":
        return {"state": [d["S"]], "label": [d["L"]], "actions": [d["C"], d["A"]]}
    return {"state": [d["S"]], "action": [d["A"]]}


def output_shapes(role, d):
    if role == "policy":
        return {"noise": [d["H"], d["A"]]}
    if role == "hi":
        return {"logits": [d["N"], d["L"]]}
    return {"delta": [d["S"]]}


def io_names(role):
    return {"policy": POLICY_IO, "hi": HI_IO, "lo": LO_IO}[role]


def fixture_specs(d):
    return [
        ("unet", "policy", lambda: ConditionalUnet1D(d["S"], d["A"], d["T_o"], (32, 64), 3, 32)),
        ("transformer", "policy",
         lambda: TransformerForDiffusion(d["S"], d["A"], d["T_o"], d["H"], 64, 2, 4)),
        ("mlp_policy", "policy", lambda: MlpPolicy(d["S"], d["A"], d["T_o"], d["H"])),
        ("hi", "hi", lambda: HiWorldModel(d["S"], d["A"], d["L"], d["C"], d["N"])),
        ("lo", "lo", lambda: LoWorldModel(d["S"], d["A"])),
    ]


def bench_specs(d):
    # (name, role, factory, exporters)
    return [
        ("unet-default", "policy",
         lambda: ConditionalUnet1D(d["S"], d["A"], d["T_o"], (256, 512, 1024), 5, 256), ("dynamo",)),
        ("unet-small", "policy",
         lambda: ConditionalUnet1D(d["S"], d["A"], d["T_o"], (64, 128, 256), 5, 64), ("dynamo",)),
        ("transformer", "policy",
         lambda: TransformerForDiffusion(d["S"], d["A"], d["T_o"], d["H"], 128, 4, 4), ("dynamo",)),
        ("lo-paper", "lo", lambda: LoWorldModel(d["S"], d["A"], width=512), ("dynamo", "torchscript")),
        ("hi-paper", "hi",
         lambda: HiWorldModel(d["S"], d["A"], d["L"], d["C"], d["N"], enc=128, head=256), ("dynamo",)),
    ]


def seed_of(name):
    return sum((i + 1) * ord(c) for i, c in enumerate(name))


def build(name, factory):
    torch.manual_seed(seed_of(name))
    model = factory()
    # Re-initialise module by module so that deep-copied layers get their own weights.
    for m in model.modules():
        if m is not model and hasattr(m, "reset_parameters"):
            m.reset_parameters()
        if isinstance(m, nn.MultiheadAttention):
            m._reset_parameters()
    with torch.no_grad():
        for m in model.modules():
            if isinstance(m, (nn.GroupNorm, nn.LayerNorm)) and m.weight is not None:
                m.weight.copy_(1.0 + 0.1 * torch.randn_like(m.weight))
                m.bias.copy_(0.1 * torch.randn_like(m.bias))
        # Zero-initialised biases and positional embeddings: small noise instead.
        for p in model.parameters():
            if p.numel() > 1 and bool((p == p.flatten()[0]).all()):
                p.add_(0.02 * torch.randn_like(p))
    return model.eval()


def make_inputs(role, d, batch, seed):
    rng = np.random.default_rng(seed)
    out = {}
    for k, shape in input_shapes(role, d).items():
        full = [batch] + shape
        if k == "timestep":
            v = rng.integers(0, 100, size=full).astype(np.float32)
        elif k == "label":
            v = rng.integers(0, 2, size=full).astype(np.float32)
        else:
            v = rng.standard_normal(full).astype(np.float32)
        out[k] = v
    return out


def torch_forward(model, role, feeds):
    names = io_names(role)[0]
    with torch.no_grad():
        y = model(*[torch.from_numpy(feeds[n]) for n in names])
    return y.numpy()


def export_ts(model, role, example, path):
    ins, outs = io_names(role)
    torch.onnx.export(
        model, tuple(torch.from_numpy(example[n]) for n in ins), str(path),
        dynamo=False, opset_version=TS_OPSET, input_names=ins, output_names=outs,
        dynamic_axes={n: {0: "batch"} for n in ins + outs})


def export_dynamo(model, role, example, path):
    ins, outs = io_names(role)
    batch = torch.export.Dim("batch")
    torch.onnx.export(
        model, tuple(torch.from_numpy(example[n]) for n in ins), str(path),
        dynamo=True, opset_version=DYNAMO_OPSET, input_names=ins, output_names=outs,
        dynamic_shapes={n: {0: batch} for n in ins}, external_data=True, verbose=False)


def session(path):
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    so.inter_op_num_threads = 1
    return ort.InferenceSession(str(path), so, providers=["CPUExecutionProvider"])


def ort_forward(sess, role, feeds):
    outs = sess.run(None, {n: feeds[n] for n in io_names(role)[0]})
    assert len(outs) == 1
    return outs[0]


def dims_of(value_info):
    t = value_info.type.tensor_type
    if not t.HasField("shape"):
        return None
    return [dd.dim_param if dd.HasField("dim_param") else (dd.dim_value if dd.HasField("dim_value") else "?")
            for dd in t.shape.dim]


def describe(path):
    """Op types, external data and declared interface of the file as written."""
    m = onnx.load(str(path), load_external_data=False)
    ops = {}
    for n in m.graph.node:
        ops[n.op_type] = ops.get(n.op_type, 0) + 1
    for f in m.functions:
        for n in f.node:
            ops[f"{f.name}/{n.op_type}"] = ops.get(f"{f.name}/{n.op_type}", 0) + 1
    ext = [t.name for t in m.graph.initializer if t.data_location == onnx.TensorProto.EXTERNAL]
    ext_files = sorted({e.value for t in m.graph.initializer for e in t.external_data if e.key == "location"})
    return {
        "ops": dict(sorted(ops.items())),
        "nodes": len(m.graph.node),
        "initializers": len(m.graph.initializer),
        "external": len(ext),
        "external_files": ext_files,
        "inputs": [(i.name, dims_of(i)) for i in m.graph.input],
        "outputs": [(o.name, dims_of(o)) for o in m.graph.output],
        "opset": {o.domain or "ai.onnx": o.version for o in m.opset_import},
    }


def print_description(path, desc):
    print(f"  {path.name}: {desc['nodes']} nodes, {desc['initializers']} initializers "
          f"({desc['external']} external in {desc['external_files']}), opsets {desc['opset']}")
    print(f"    ops: {', '.join(f'{k}x{v}' for k, v in desc['ops'].items())}")
    print(f"    declared inputs:  {desc['inputs']}")
    print(f"    declared outputs: {desc['outputs']}")


def check(sess, model, role, d, batch, seed):
    feeds = make_inputs(role, d, batch, seed)
    want = torch_forward(model, role, feeds)
    got = ort_forward(sess, role, feeds)
    assert got.shape == want.shape, (got.shape, want.shape)
    assert got.dtype == np.float32, got.dtype
    return feeds, want, got, float(np.max(np.abs(got - want)))


def param_count(model):
    return sum(p.numel() for p in model.parameters())


def interface(role, d):
    ins, outs = io_names(role)
    ishapes, oshapes = input_shapes(role, d), output_shapes(role, d)
    return ([{"name": n, "shape": ["batch"] + ishapes[n]} for n in ins],
            [{"name": n, "shape": ["batch"] + oshapes[n]} for n in outs])


README = """# ONNX fixtures written by PyTorch's own exporters

Untrained models in the architectures PyTorch users export for hint2 bundles, each written by
both of PyTorch {torch}'s ONNX exporters, byte for byte as the exporter wrote them (no shape
inference, no simplification):

| name | role | model |
|---|---|---|
| `unet` | policy | diffusion_policy's ConditionalUnet1D (low-dim, down_dims (32, 64), kernel 3, step embedding 32) |
| `transformer` | policy | diffusion_policy's TransformerForDiffusion (2 decoder layers, d = 64, 4 heads, explicit masks) |
| `mlp_policy` | policy | MLP noise predictor, 3 x 256 Mish, output `x.reshape(x.shape[0], H, A)` |
| `hi` | hi | high-level label world model (paper Appendix E: state / label / action-chunk encoders, MLP head) |
| `lo` | lo | low-level one-step dynamics MLP (paper Appendix E: depth 4, dropout 0.02 in eval mode, width 64) |

Files per model:

- `<name>.ts.onnx`: TorchScript exporter (`dynamo=False`, opset {ts_opset}, `dynamic_axes` batch on dim 0);
- `<name>.dynamo.onnx` + `<name>.dynamo.onnx.data`: default exporter (`dynamo=True`, opset {dy_opset},
  `dynamic_shapes` with `torch.export.Dim("batch")` on dim 0), weights as ONNX external data;
- `<name>.<ts|dynamo>.io.npz`: a batch of 3 inputs (`input.<name>`) and onnxruntime {ort} outputs
  (`output.<name>`), float32, each within {tol:g} of the PyTorch module's output.

`zoo.json` lists every file with its role, declared interface, parameter count and opset.
Shapes are Toy Squares' (S = 2, A = 2, L = 4, T_o = 1, H = 16, C = 8, N = 2), interfaces the
bundle contract: policies `obs` [B, T_o, S], `sample` [B, H, A], `timestep` [B] -> `noise`
[B, H, A]; hi `state` [B, S], `label` [B, L], `actions` [B, C, A] -> `logits` [B, N, L]; lo
`state` [B, S], `action` [B, A] -> `delta` [B, S].

Made by `scripts/export_fixtures.py` (torch {torch}, onnx {onnx}, onnxscript {onnxscript},
onnxruntime {ort}), deterministic (the `.dynamo.onnx` files also carry the script's path and
line numbers in their node metadata, so only their metadata changes when the script moves or
is edited); to remake:

    bash scripts/setup-export-venv.sh
    third_party/export-venv/bin/python scripts/export_fixtures.py
"""


def export_all(out, specs, d, exporters_of, write_io, bench_timing, zoo_entries):
    for spec in specs:
        name, role, factory = spec[:3]
        exporters = exporters_of(spec)
        t0 = time.time()
        model = build(name, factory)
        params = param_count(model)
        example = make_inputs(role, d, REF_BATCH, seed_of(name) + 1)
        print(f"{name}: {params} parameters")
        for exporter in exporters:
            tag = "ts" if exporter == "torchscript" else "dynamo"
            path = out / f"{name}.{tag}.onnx"
            data = out / f"{name}.{tag}.onnx.data"
            for p in (path, data):
                if p.exists():
                    p.unlink()
            t1 = time.time()
            if exporter == "torchscript":
                export_ts(model, role, example, path)
            else:
                export_dynamo(model, role, example, path)
            export_s = time.time() - t1
            desc = describe(path)
            if exporter == "dynamo":
                if not data.exists() or desc["external"] == 0:
                    raise SystemExit(f"{path.name}: the dynamo exporter wrote no external data")
                if desc["external_files"] != [data.name]:
                    raise SystemExit(f"{path.name}: unexpected external data files {desc['external_files']}")
            elif data.exists() or desc["external"]:
                raise SystemExit(f"{path.name}: the TorchScript exporter wrote external data")
            print_description(path, desc)
            sess = session(path)
            feeds, want, got, diff = check(sess, model, role, d, REF_BATCH, seed_of(name) + 2)
            if diff > TOL:
                raise SystemExit(f"{path.name}: onnxruntime differs from torch by {diff:.3g} (> {TOL:g})")
            extra = []
            for b in EXTRA_BATCHES:
                _, _, _, dd = check(sess, model, role, d, b, seed_of(name) + 3 + b)
                if dd > TOL:
                    raise SystemExit(f"{path.name}: at B = {b} onnxruntime differs from torch by {dd:.3g}")
                extra.append(f"B={b}: {dd:.2e}")
            print(f"    export {export_s:.1f} s; ORT vs torch max abs diff B=3: {diff:.2e} ({', '.join(extra)})")
            if write_io:
                io = out / f"{name}.{tag}.io.npz"
                arrays = {f"input.{k}": v for k, v in feeds.items()}
                arrays[f"output.{io_names(role)[1][0]}"] = got.astype(np.float32)
                np.savez(io, **arrays)
                ins, outs = interface(role, d)
                zoo_entries.append({
                    "name": name,
                    "exporter": exporter,
                    "role": role,
                    "file": path.name,
                    "data_file": data.name if exporter == "dynamo" else None,
                    "io": io.name,
                    "inputs": ins,
                    "outputs": outs,
                    "params": params,
                    "torch": torch.__version__,
                    "opset": TS_OPSET if exporter == "torchscript" else DYNAMO_OPSET,
                })
            if bench_timing:
                feeds32 = make_inputs(role, d, 32, 7)
                ort_forward(sess, role, feeds32)
                reps = []
                deadline = time.time() + 20.0
                while len(reps) < 3 or (len(reps) < 50 and time.time() < deadline):
                    t2 = time.perf_counter()
                    ort_forward(sess, role, feeds32)
                    reps.append(time.perf_counter() - t2)
                size = path.stat().st_size + (data.stat().st_size if data.exists() else 0)
                print(f"    BENCH {path.name}: {params} params, {size / 1e6:.1f} MB, ORT B=32 1 thread: "
                      f"median {1e3 * float(np.median(reps)):.2f} ms over {len(reps)} runs")
        print(f"  ({time.time() - t0:.1f} s)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(ROOT / "tests" / "data" / "exports"),
                    help="fixture folder (default: tests/data/exports)")
    ap.add_argument("--bench-out", default=None,
                    help="also write the bigger benchmark models (CALVIN-like shapes) here")
    ap.add_argument("--bench-shapes", choices=("calvin", "toy"), default="calvin",
                    help="shapes of the benchmark models: CALVIN-like, or Toy Squares' (so that "
                         "`hint2 bundle new` + `hint2 bench-guide` time a decision on Toy Squares)")
    args = ap.parse_args()

    versions = {"torch": torch.__version__, "onnx": onnx.__version__,
                "onnxruntime": ort.__version__, "numpy": np.__version__}
    import onnxscript
    versions["onnxscript"] = onnxscript.__version__
    print("versions:", versions)
    if not torch.__version__.startswith("2.15.0"):
        print(f"warning: torch {torch.__version__}, the fixtures were made with 2.15.0", file=sys.stderr)
    torch.set_num_threads(1)

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    zoo = []
    export_all(out, fixture_specs(TOY), TOY, lambda s: ("torchscript", "dynamo"), True, False, zoo)
    text = json.dumps(zoo, indent=2)
    # Shapes on one line each.
    text = re.sub(r"\[\s+([^\[\]{}]*?)\s+\]",
                  lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]", text)
    with open(out / "zoo.json", "w") as f:
        f.write(text + "\n")
    with open(out / "README.md", "w") as f:
        f.write(README.format(torch=torch.__version__, onnx=onnx.__version__,
                              onnxscript=onnxscript.__version__, ort=ort.__version__,
                              ts_opset=TS_OPSET, dy_opset=DYNAMO_OPSET, tol=TOL))
    known = {"zoo.json", "README.md"} | {e["file"] for e in zoo} | {e["io"] for e in zoo} \
        | {e["data_file"] for e in zoo if e["data_file"]}
    stray = sorted(p.name for p in out.iterdir() if p.name not in known)
    if stray:
        print(f"warning: files in {out} that this run did not write: {stray}", file=sys.stderr)
    total = sum(p.stat().st_size for p in out.iterdir() if p.is_file())
    print(f"wrote {len(zoo)} fixtures to {out} ({total / 1e6:.2f} MB)")

    if args.bench_out:
        bench = Path(args.bench_out)
        bench.mkdir(parents=True, exist_ok=True)
        shapes = CALVIN if args.bench_shapes == "calvin" else TOY
        export_all(bench, bench_specs(shapes), shapes, lambda s: s[3], False, True, [])


if __name__ == "__main__":
    main()
