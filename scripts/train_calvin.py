"""Trains the calvin-ur5e bundle in PyTorch from `hint2 collect` play data and exports it.

Run by hand (never by the test suite); the venv has PyTorch 2.15 (CPU) and diffusers 0.43:

    bash scripts/setup-export-venv.sh
    target/release/hint2 collect --env calvin-ur5e --episodes 560 --behaviours 8 --seed 100000 --out target/calvin/play
    PY=third_party/export-venv/bin/python
    $PY scripts/train_calvin.py data  --play target/calvin/play --work target/calvin/work
    $PY scripts/train_calvin.py lo     --work target/calvin/work        # these three are independent:
    $PY scripts/train_calvin.py hi     --work target/calvin/work        # run them side by side, one
    $PY scripts/train_calvin.py policy --work target/calvin/work --lr 1e-3 --steps 12000  # thread each (--threads)
    $PY scripts/train_calvin.py export --work target/calvin/work --out target/calvin/export
    target/release/hint2 bundle new --env specs/calvin/env.json --policy target/calvin/export/policy.onnx \\
        --hi target/calvin/export/hi.onnx --lo target/calvin/export/lo.onnx \\
        --stats target/calvin/export/stats.json --out models/calvin-ur5e
    cp target/calvin/export/reference-io.npz tests/data/calvin-ur5e-io.npz
    $PY scripts/train_calvin.py scheduler-ref --out tests/data/diffusers-schedulers.npz
    $PY scripts/train_calvin.py sizes --out target/calvin/sizes   # untrained policies to time

Variants of f_hi beside a bundle's policy and f_lo (docs/calvin.md, docs/ur5e-pour.md):

    $PY scripts/train_calvin.py hi --work W --segments 1 --tau 30   # targets discounted by exp(-Δt/30)
    $PY scripts/train_calvin.py export --work W --out E --hi-only models/calvin-ur5e
    target/release/hint2 bundle new --env specs/calvin/env.json --policy models/calvin-ur5e/policy.onnx \
        --hi E/hi.onnx --lo models/calvin-ur5e/lo.onnx --stats E/stats.json --out B

The models (written for this project from the published descriptions; the building blocks are
scripts/export_fixtures.py's):

- policy: diffusion_policy's ConditionalUnet1D for low-dimensional observations, global
  conditioning on the flattened last T_o = 2 states, prediction horizon H = 16 (the runtime
  executes 8), down_dims (32, 64, 128), kernel 3, step embedding 64, GroupNorm(8). ε-prediction
  with diffusers' DDPMScheduler (100 steps, squaredcos_cap_v2, clip_sample), AdamW
  (lr 1e-3 (--lr; 3e-4 learned three times slower per step here), betas (0.95, 0.999),
  weight decay 1e-6), cosine decay after 500 warm-up steps,
  batch 256, EMA of the weights after diffusion_policy's EMAModel (power 0.75, max 0.9999);
  the EMA weights are exported.
- hi (Appendix E): MLP encoders (2 x 128, Mish) for the state, the current label vector and the
  flattened first C = 8 actions of the chunk, concatenated, a head (2 x 256) -> logits of the next
  N distinct label sets [B, N, L]; BCE on the sets that exist before the episode ends. Trained
  for N = 1 and N = 2; the export keeps the one with the better held-out accuracy on the first
  next label (both are reported).
- lo (Appendix E): one-step MLP concat(state, action) -> 4 x 512 Mish, dropout 0.02 -> the
  normalized state delta, MSE. The state already holds the TCP rotation as its continuous 6D
  representation (first two columns of the rotation matrix), so deltas are taken component-wise.

Normalization (the bundle contract): min-max to [-1, 1] over the training split, for states,
actions and one-step state deltas. Held-out split: every 20th episode.
Everything is float32; seeds are fixed (torch.manual_seed(0) per model).
"""

import argparse
import copy
import glob
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

sys.path.insert(0, str(Path(__file__).resolve().parent))
from export_fixtures import ConditionalUnet1D, HiWorldModel, LoWorldModel  # noqa: E402

# The state size and the label count are the env's: calvin-ur5e's by default, set from the
# play data by `data` (and from WORK/data.json by every later command: set_dims).
S, A, L = 23, 7, 7
ENV = "calvin-ur5e"
# The episode formats `hint2 collect` writes, by env.
FORMATS = {"hint2-calvin-episode": "calvin-ur5e", "hint2-pour-episode": "ur5e-pour"}
T_O, H, C, EXEC = 2, 16, 8, 8
HELD_OUT_EVERY = 20
UNET = dict(down_dims=(32, 64, 128), kernel=3, dsed=64)
HI_WIDTHS = dict(enc=128, head=256)


# ---------------------------------------------------------------- data


def load_play(play):
    files = sorted(glob.glob(os.path.join(play, "episode_*.json")))
    if not files:
        sys.exit(f"error: no episode_*.json in {play}")
    eps = []
    for f in files:
        with open(f) as fh:
            d = json.load(fh)
        env = FORMATS.get(d.get("format"))
        if env is None:
            sys.exit(f"error: {f} is not a hint2 collect episode (format {d.get('format')!r})")
        if not eps:
            set_env(env, d.get("state_dim"), len(d.get("labels", [])))
        if env != ENV or d.get("state_dim") != S or len(d.get("labels", [])) != L:
            sys.exit(f"error: {f} is not a {ENV} episode of state_dim {S} with {L} labels")
        eps.append(dict(
            states=np.asarray(d["states"], np.float32),
            actions=np.asarray(d["actions"], np.float32),
            labels=np.asarray(d["label_sets"], np.int64),
            episode=d["episode"],
        ))
    return eps, files


def set_env(env, state_dim, labels):
    global ENV, S, L
    ENV, S, L = env, int(state_dim), int(labels)


def set_dims(work):
    """The env, state size and label count of the data in WORK (calvin-ur5e's if unrecorded)."""
    d = json.loads((Path(work) / "data.json").read_text())
    set_env(d.get("env", "calvin-ur5e"), d.get("state_dim", 23), d.get("label_count", 7))


def minmax(x):
    lo, hi = x.min(0), x.max(0)
    return lo, hi


def normalize(x, lo, hi):
    span = hi - lo
    safe = np.where(span > 0, span, 1.0)
    y = 2.0 * (x - lo) / safe - 1.0
    return np.where(span > 0, y, 0.0).astype(np.float32)


def label_vec(bits):
    return ((bits[:, None] >> np.arange(L)[None, :]) & 1).astype(np.float32)


def next_sets(labels, n):
    """For each index t: the next n distinct label sets after the one at t (-1 when none),
    and the steps from t to where each begins (0 when none)."""
    change = np.flatnonzero(np.diff(labels) != 0) + 1
    starts = np.concatenate([[0], change])
    sets = labels[starts]
    seg = np.searchsorted(starts, np.arange(len(labels)), side="right") - 1
    out = np.full((len(labels), n), -1, np.int64)
    dt = np.zeros((len(labels), n), np.int64)
    for j in range(n):
        k = seg + 1 + j
        ok = k < len(sets)
        out[ok, j] = sets[k[ok]]
        dt[ok, j] = starts[k[ok]] - np.arange(len(labels))[ok]
    return out, dt


def cmd_data(args):
    t0 = time.time()
    eps, files = load_play(args.play)
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    held = [i for i in range(len(eps)) if i % HELD_OUT_EVERY == 0]
    train = [i for i in range(len(eps)) if i % HELD_OUT_EVERY != 0]
    st = np.concatenate([eps[i]["states"] for i in train])
    ac = np.concatenate([eps[i]["actions"] for i in train])
    de = np.concatenate([np.diff(eps[i]["states"], axis=0) for i in train])
    norm = {}
    for k, x in (("state", st), ("action", ac), ("delta", de)):
        lo, hi = minmax(x)
        norm[k] = {"min": [float(v) for v in lo], "max": [float(v) for v in hi]}
    # Arrays per split: per-step rows plus an episode id and the index within it.
    for name, idx in (("train", train), ("held", held)):
        arrays = {k: [] for k in ("state", "action", "next_state", "label", "ep", "t", "ep_len")}
        for i in idx:
            e = eps[i]
            T = len(e["actions"])
            arrays["state"].append(e["states"][:-1])
            arrays["next_state"].append(e["states"][1:])
            arrays["action"].append(e["actions"])
            arrays["label"].append(e["labels"])
            arrays["ep"].append(np.full(T, i))
            arrays["t"].append(np.arange(T))
            arrays["ep_len"].append(np.full(T, T))
        np.savez(work / f"{name}.npz", **{k: np.concatenate(v) for k, v in arrays.items()})
    steps = int(sum(len(e["actions"]) for e in eps))
    meta = {"env": ENV, "state_dim": S, "label_count": L, "episodes": len(eps), "train_episodes": len(train), "held_out_episodes": len(held),
            "control_steps": steps, "train_steps": int(len(ac)), "play": str(args.play), "collect": args.collect,
            "first_file": os.path.basename(files[0]), "last_file": os.path.basename(files[-1]),
            "normalization": norm}
    (work / "data.json").write_text(json.dumps(meta, indent=1) + "\n")
    print(f"data: {len(eps)} episodes, {steps} control steps ({len(ac)} train) in {time.time() - t0:.0f} s")


class Split:
    """One split of the dataset, normalized, with per-episode windows."""

    def __init__(self, work, name, norm):
        z = np.load(Path(work) / f"{name}.npz")
        self.raw_state = z["state"]
        self.raw_next = z["next_state"]
        self.state = normalize(z["state"], *map(np.asarray, (norm["state"]["min"], norm["state"]["max"])))
        self.action = normalize(z["action"], *map(np.asarray, (norm["action"]["min"], norm["action"]["max"])))
        self.delta = normalize(z["next_state"] - z["state"],
                               *map(np.asarray, (norm["delta"]["min"], norm["delta"]["max"])))
        self.ep, self.t, self.ep_len = z["ep"], z["t"], z["ep_len"]
        # label at state t (the label arrays have T+1 entries per episode: rebuild per row).
        labels = z["label"]
        offs, pos = [], 0
        self.label_bits = np.zeros(len(self.t), np.int64)
        self.ep_start = self.t * 0
        starts = np.flatnonzero(self.t == 0)
        self.starts = starts
        for k, s in enumerate(starts):
            T = int(self.ep_len[s])
            lab = labels[pos: pos + T + 1]
            self.label_bits[s: s + T] = lab[:T]
            self.ep_start[s: s + T] = s
            offs.append((s, T, lab))
            pos += T + 1
        self.episodes = offs

    def __len__(self):
        return len(self.t)

    def window(self, rows, horizon):
        """Row indices of the next `horizon` actions from each row (the last one repeated)."""
        k = np.arange(horizon)[None, :]
        last = self.ep_start[rows] + self.ep_len[rows] - 1
        return np.minimum(rows[:, None] + k, last[:, None])

    def obs(self, rows):
        prev = np.where(self.t[rows] > 0, rows - 1, rows)
        return np.stack([self.state[prev], self.state[rows]], axis=1)

    def hi_targets(self, n):
        """The next n label sets of every row, and the steps until each begins."""
        out = np.full((len(self.t), n), -1, np.int64)
        dt = np.zeros((len(self.t), n), np.int64)
        for s, T, lab in self.episodes:
            sets, steps = next_sets(lab, n)
            out[s: s + T], dt[s: s + T] = sets[:T], steps[:T]
        return out, dt


def load_norm(work):
    return json.loads((Path(work) / "data.json").read_text())["normalization"]


def cosine_lr(opt, base, step, total, warmup):
    if step < warmup:
        f = (step + 1) / warmup
    else:
        f = 0.5 * (1 + math.cos(math.pi * min(1.0, (step - warmup) / max(1, total - warmup))))
    for g in opt.param_groups:
        g["lr"] = base * f


def log(work, name, rec):
    with open(Path(work) / f"{name}.log.jsonl", "a") as f:
        f.write(json.dumps(rec) + "\n")
    print(json.dumps(rec), flush=True)


# ---------------------------------------------------------------- models


def HiModel(n, enc, head):
    """Appendix E's f_hi (scripts/export_fixtures.py's HiWorldModel) at CALVIN's sizes."""
    return HiWorldModel(S, A, L, C, n, enc=enc, head=head)


def LoModel(width=512, depth=4, dropout=0.02):
    """Appendix E's f_lo (scripts/export_fixtures.py's LoWorldModel) at CALVIN's sizes."""
    return LoWorldModel(S, A, width=width, depth=depth, dropout=dropout)


def make_policy():
    return ConditionalUnet1D(S, A, T_O, UNET["down_dims"], UNET["kernel"], UNET["dsed"])


def ddpm():
    from diffusers import DDPMScheduler
    return DDPMScheduler(num_train_timesteps=100, beta_schedule="squaredcos_cap_v2",
                         clip_sample=True, prediction_type="epsilon", variance_type="fixed_small")


# ---------------------------------------------------------------- lo


def cmd_lo(args):
    torch.manual_seed(0)
    torch.set_num_threads(args.threads)
    norm = load_norm(args.work)
    tr, ho = Split(args.work, "train", norm), Split(args.work, "held", norm)
    model = LoModel()
    opt = torch.optim.AdamW(model.parameters(), lr=1e-3, weight_decay=1e-6)
    bs = 1024
    steps_per_epoch = len(tr) // bs
    total = args.epochs * steps_per_epoch
    xs, xa, xd = map(torch.from_numpy, (tr.state, tr.action, tr.delta))
    t0, step = time.time(), 0
    rng = np.random.default_rng(0)
    for epoch in range(args.epochs):
        model.train()
        perm = torch.from_numpy(rng.permutation(len(tr)))
        run = 0.0
        for b in range(steps_per_epoch):
            i = perm[b * bs:(b + 1) * bs]
            cosine_lr(opt, 1e-3, step, total, 200)
            loss = F.mse_loss(model(xs[i], xa[i]), xd[i])
            opt.zero_grad()
            loss.backward()
            opt.step()
            run += loss.item()
            step += 1
        metrics = lo_metrics(model, ho, norm)
        log(args.work, "lo", {"epoch": epoch + 1, "train_mse": run / steps_per_epoch,
                              "seconds": round(time.time() - t0, 1), **metrics})
    torch.save(model.state_dict(), Path(args.work) / "lo.pt")


@torch.no_grad()
def lo_metrics(model, ho, norm):
    model.eval()
    s, a, d = map(torch.from_numpy, (ho.state, ho.action, ho.delta))
    mse = F.mse_loss(model(s, a), d).item()
    smin, smax = np.asarray(norm["state"]["min"]), np.asarray(norm["state"]["max"])
    dmin, dmax = np.asarray(norm["delta"]["min"]), np.asarray(norm["delta"]["max"])

    def denorm_delta(y):
        return (y + 1) / 2 * (dmax - dmin) + dmin

    def renorm(x):
        return normalize(x, smin, smax)

    # 8-step open-loop rollouts from every 4th held-out row with 8 recorded actions ahead.
    rows = np.flatnonzero((ho.t % 4 == 0) & (ho.t + 8 <= ho.ep_len))
    x = ho.raw_state[rows].astype(np.float64)
    one = None
    for k in range(8):
        y = model(torch.from_numpy(renorm(x).astype(np.float32)),
                  torch.from_numpy(ho.action[rows + k])).numpy()
        x = x + denorm_delta(y)
        if k == 0:
            one = x.copy()
    truth1 = ho.raw_next[rows]
    truth8 = ho.raw_next[rows + 7]

    def err(xp, xt):
        return {
            "tcp_pos_mm": float(1000 * np.mean(np.linalg.norm(xp[:, 0:3] - xt[:, 0:3], axis=1))),
            "tcp_tilt_deg": float(np.mean(np.abs(xp[:, 9] - xt[:, 9]))),
            "gripper_mm": float(1000 * np.mean(np.abs(xp[:, 10] - xt[:, 10]))),
        }
    base = ho.raw_state[rows]
    return {"held_mse": mse, "one_step": err(one, truth1), "eight_step": err(x, truth8),
            "eight_step_if_still": err(base, truth8)}


# ---------------------------------------------------------------- hi


def hi_batch(split, rows, targets, tau=None):
    """Inputs and BCE targets of f_hi. With `tau`, a label's target is discounted by
    exp(-Δt / tau), Δt the steps until its set begins: the model then scores how soon
    the next set comes as well as which (the time-aware variant)."""
    sets, dt = targets
    w = split.window(rows, C)
    state = torch.from_numpy(split.state[rows])
    label = torch.from_numpy(label_vec(split.label_bits[rows]))
    actions = torch.from_numpy(split.action[w])
    tg = sets[rows]
    mask = torch.from_numpy((tg >= 0).astype(np.float32))
    y = label_vec(np.maximum(tg, 0).reshape(-1)).reshape(len(rows), -1, L)
    if tau:
        y = y * np.exp(-dt[rows] / tau).astype(np.float32)[:, :, None]
    return state, label, actions, torch.from_numpy(y), mask, tg


def cmd_hi(args):
    torch.set_num_threads(args.threads)
    norm = load_norm(args.work)
    tr, ho = Split(args.work, "train", norm), Split(args.work, "held", norm)
    results = {}
    choices = (args.segments,) if args.segments else (1, 2)
    for n in choices:
        torch.manual_seed(0)
        model = HiModel(n, **HI_WIDTHS)
        opt = torch.optim.AdamW(model.parameters(), lr=1e-3, weight_decay=1e-6)
        tg_tr, tg_ho = tr.hi_targets(n), ho.hi_targets(n)
        rows_tr = np.flatnonzero(tg_tr[0][:, 0] >= 0)
        bs = 512
        spe = len(rows_tr) // bs
        total = args.epochs * spe
        rng = np.random.default_rng(0)
        t0, step = time.time(), 0
        for epoch in range(args.epochs):
            model.train()
            perm = rng.permutation(rows_tr)
            run = 0.0
            for b in range(spe):
                st, lb, ac, y, m, _ = hi_batch(tr, perm[b * bs:(b + 1) * bs], tg_tr, args.tau)
                cosine_lr(opt, 1e-3, step, total, 200)
                bce = F.binary_cross_entropy_with_logits(model(st, lb, ac), y, reduction="none")
                loss = (bce.mean(-1) * m).sum() / m.sum()
                opt.zero_grad()
                loss.backward()
                opt.step()
                run += loss.item()
                step += 1
            met = hi_metrics(model, ho, tg_ho, args.tau)
            log(args.work, f"hi{n}", {"n": n, "epoch": epoch + 1, "train_bce": run / spe,
                                      "seconds": round(time.time() - t0, 1), **met})
        torch.save(model.state_dict(), Path(args.work) / f"hi{n}.pt")
        results[n] = met
    best = max(choices, key=lambda n: (results[n]["next_label_accuracy"], -n))
    (Path(args.work) / "hi.json").write_text(json.dumps(
        {"chosen_n": best, "tau": args.tau, "forced": bool(args.segments),
         "held_out": {str(k): v for k, v in results.items()}}, indent=1) + "\n")
    print("hi: " + ", ".join(f"N = {n} accuracy {results[n]['next_label_accuracy']:.4f}"
                             for n in choices) + f"; keeping N = {best}")


@torch.no_grad()
def hi_metrics(model, ho, tg, tau=None):
    model.eval()
    rows = np.flatnonzero(tg[0][:, 0] >= 0)
    st, lb, ac, y, m, t = hi_batch(ho, rows, tg, tau)
    logits = model(st, lb, ac)
    bce = F.binary_cross_entropy_with_logits(logits, y, reduction="none").mean(-1)
    first_true = np.log2(np.maximum(t[:, 0], 1)).astype(np.int64)
    first_pred = logits[:, 0].argmax(-1).numpy()
    out = {"held_bce": float((bce * m).sum() / m.sum()),
           "next_label_accuracy": float(np.mean(first_pred == first_true)),
           "held_rows": int(len(rows))}
    # At segment starts (the first 8 steps after a label change), where the chunk decides.
    lab = ho.label_bits[rows]
    prev = ho.label_bits[np.maximum(rows - 8, 0)]
    fresh = (lab != prev) | (ho.t[rows] < 8)
    out["next_label_accuracy_first_8_steps"] = float(np.mean((first_pred == first_true)[fresh]))
    if model.N >= 2:
        ok = t[:, 1] >= 0
        second_true = np.log2(np.maximum(t[ok, 1], 1)).astype(np.int64)
        out["second_label_accuracy"] = float(np.mean(logits[ok, 1].argmax(-1).numpy() == second_true))
    return out


# ---------------------------------------------------------------- policy


class Ema:
    """diffusion_policy's EMAModel: decay = 1 - (1 + step)^-0.75, capped at 0.9999."""

    def __init__(self, model, power=0.75, max_decay=0.9999):
        self.model = copy.deepcopy(model).eval()
        self.power, self.max_decay, self.step = power, max_decay, 0

    @torch.no_grad()
    def update(self, model):
        decay = min(self.max_decay, max(0.0, 1 - (1 + self.step) ** -self.power))
        for e, p in zip(self.model.parameters(), model.parameters()):
            e.mul_(decay).add_(p.detach(), alpha=1 - decay)
        for e, b in zip(self.model.buffers(), model.buffers()):
            e.copy_(b)
        self.step += 1


def policy_batch(split, rows, sched, gen):
    obs = torch.from_numpy(split.obs(rows))
    x0 = torch.from_numpy(split.action[split.window(rows, H)])
    noise = torch.randn(x0.shape, generator=gen)
    t = torch.randint(0, sched.config.num_train_timesteps, (len(rows),), generator=gen)
    return obs, sched.add_noise(x0, noise, t), t, noise


def cmd_policy(args):
    torch.manual_seed(0)
    torch.set_num_threads(args.threads)
    norm = load_norm(args.work)
    tr, ho = Split(args.work, "train", norm), Split(args.work, "held", norm)
    sched = ddpm()
    model = make_policy()
    start = 0
    if args.resume:
        # Continue from policy.pt: the model and its EMA from the checkpoint (the raw weights
        # where saved, else the EMA's), a fresh optimizer, a new cosine schedule of --steps.
        ck = torch.load(Path(args.work) / "policy.pt")
        model.load_state_dict(ck.get("model", ck["ema"]))
        start = ck["step"]
    ema = Ema(model)
    if args.resume:
        ema.model.load_state_dict(ck["ema"])
        ema.step = ck.get("ema_step", start)
    lr = args.lr
    opt = torch.optim.AdamW(model.parameters(), lr=lr, betas=(0.95, 0.999), weight_decay=1e-6)
    if args.resume and "opt" in ck:
        opt.load_state_dict(ck["opt"])
    bs = 256
    gen = torch.Generator().manual_seed(0)
    rng = np.random.default_rng(0)
    total = args.steps
    held_rows = np.random.default_rng(1).choice(len(ho), size=min(4096, len(ho)), replace=False)
    held_gen = torch.Generator().manual_seed(1)
    held = policy_batch(ho, held_rows, sched, held_gen)
    t0, step, run, n = time.time(), 0, 0.0, 0
    deadline = t0 + args.max_minutes * 60
    perm, pos = rng.permutation(len(tr)), 0
    while step < total and time.time() < deadline:
        if pos + bs > len(perm):
            perm, pos = rng.permutation(len(tr)), 0
        rows = perm[pos:pos + bs]
        pos += bs
        model.train()
        obs, xt, t, noise = policy_batch(tr, rows, sched, gen)
        cosine_lr(opt, lr, step, total, 500)
        loss = F.mse_loss(model(obs, xt, t.float()), noise)
        opt.zero_grad()
        loss.backward()
        opt.step()
        ema.update(model)
        run += loss.item()
        n += 1
        step += 1
        if step % args.log_every == 0 or step == total:
            with torch.no_grad():
                obs_h, xt_h, t_h, noise_h = held
                held_loss = F.mse_loss(ema.model(obs_h, xt_h, t_h.float()), noise_h).item()
            log(args.work, "policy", {"step": start + step,
                                      "epoch": round((start + step) * bs / len(tr), 3),
                                      "lr": opt.param_groups[0]["lr"],
                                      "train_mse": run / n, "held_mse_ema": held_loss,
                                      "seconds": round(time.time() - t0, 1)})
            run, n = 0.0, 0
            save_policy(args.work, model, ema, opt, start + step)
    save_policy(args.work, model, ema, opt, start + step)


def save_policy(work, model, ema, opt, step):
    tmp = Path(work) / "policy.pt.tmp"
    torch.save({"ema": ema.model.state_dict(), "model": model.state_dict(), "opt": opt.state_dict(),
                "step": step, "ema_step": ema.step}, tmp)
    os.replace(tmp, Path(work) / "policy.pt")


# ---------------------------------------------------------------- export


def export(model, args, names, outputs, path):
    batch = torch.export.Dim("batch")
    torch.onnx.export(model.eval(), args, str(path), input_names=names, output_names=outputs,
                      dynamic_shapes={n: {0: batch} for n in names}, opset_version=18,
                      dynamo=True, external_data=True, verbose=False)


def cmd_export(args):
    import onnxruntime as ort
    torch.set_num_threads(args.threads)
    work, out = Path(args.work), Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    data = json.loads((work / "data.json").read_text())
    hi_info = json.loads((work / "hi.json").read_text())
    n = hi_info["chosen_n"]
    base = json.loads((Path(args.hi_only) / "manifest.json").read_text()) if args.hi_only else None
    if base is None:
        policy = make_policy()
        ck = torch.load(work / "policy.pt")
        policy.load_state_dict(ck["ema"])
        lo = LoModel()
        lo.load_state_dict(torch.load(work / "lo.pt"))
    hi = HiModel(n, **HI_WIDTHS)
    hi.load_state_dict(torch.load(work / f"hi{n}.pt"))
    g = torch.Generator().manual_seed(7)
    B = 3
    feeds = {
        "policy": {"obs": torch.rand(B, T_O, S, generator=g) * 2 - 1,
                   "sample": torch.randn(B, H, A, generator=g),
                   "timestep": torch.tensor([0.0, 37.0, 99.0])},
        "hi": {"state": torch.rand(B, S, generator=g) * 2 - 1,
               "label": torch.eye(L)[[0, L // 2, L - 1]],
               "actions": torch.rand(B, C, A, generator=g) * 2 - 1},
        "lo": {"state": torch.rand(B, S, generator=g) * 2 - 1,
               "action": torch.rand(B, A, generator=g) * 2 - 1},
    }
    outs = {"policy": "noise", "hi": "logits", "lo": "delta"}
    ref = {}
    models = (("hi", hi),) if base else (("policy", policy), ("hi", hi), ("lo", lo))
    for name, model in models:
        path = out / f"{name}.onnx"
        names = list(feeds[name])
        export(model, tuple(feeds[name][k] for k in names), names, [outs[name]], path)
        so = ort.SessionOptions()
        so.intra_op_num_threads = 1
        sess = ort.InferenceSession(str(path), so, providers=["CPUExecutionProvider"])
        np_feeds = {k: v.numpy() for k, v in feeds[name].items()}
        y = sess.run(None, np_feeds)[0]
        with torch.no_grad():
            yt = model.eval()(*feeds[name].values()).numpy()
        diff = float(np.max(np.abs(y - yt)))
        print(f"export {name}: ORT vs PyTorch max abs diff {diff:.2e}")
        assert diff < 1e-4, name
        for k, v in np_feeds.items():
            ref[f"{name}.input.{k}"] = v
        ref[f"{name}.output.{outs[name]}"] = y
    np.savez(out / "reference-io.npz", **ref)
    hi_training = {"widths": HI_WIDTHS, "segments": n, "params": sum(p.numel() for p in hi.parameters()),
                   "chosen_by": "train_calvin.py hi --segments" if hi_info.get("forced")
                   else "held-out accuracy of the first next label",
                   **({"target": f"the next label sets, each label discounted by exp(-steps until "
                                 f"its set begins / {hi_info['tau']:g})"} if hi_info.get("tau") else {}),
                   "held_out": hi_info["held_out"]}
    if base:
        # A new f_hi beside a bundle's policy and f_lo: the bundle's normalization
        # must be the data's (the same play data), and its provenance is kept.
        close = all(abs(x - y) <= 1e-6 for k in data["normalization"] for kk in data["normalization"][k]
                    for x, y in zip(data["normalization"][k][kk], base["normalization"][k][kk]))
        assert close, "the play data differ from the bundle's (their normalization does)"
        training = dict(base["training"])
        training["hi"] = {**hi_training, "last_log": json.loads(
            (work / f"hi{n}.log.jsonl").read_text().splitlines()[-1])}
        stats = {"normalization": base["normalization"], "exec_horizon": base["exec_horizon"],
                 "description": base["description"] + "; f_hi retrained", "training": training}
        (out / "stats.json").write_text(json.dumps(stats, indent=1) + "\n")
        print(f"wrote {out}/hi.onnx, stats.json, reference-io.npz (policy and lo: {args.hi_only})")
        return

    def last(name):
        p = work / f"{name}.log.jsonl"
        return [json.loads(x) for x in p.read_text().splitlines()][-1] if p.exists() else None

    policy_log = [json.loads(x) for x in (work / "policy.log.jsonl").read_text().splitlines()]
    peak_lr = max((r.get("lr", 0.0) for r in policy_log), default=0.0)

    def count(model):
        return sum(p.numel() for p in model.parameters())

    training = {
        "script": "scripts/train_calvin.py",
        "torch": torch.__version__,
        "diffusers": __import__("diffusers").__version__,
        "data": {k: data[k] for k in ("episodes", "train_episodes", "held_out_episodes",
                                      "control_steps", "train_steps")},
        "collect": data.get("collect") or "hint2 collect --env calvin-ur5e --episodes 560 --behaviours 8 --seed 100000",
        "policy": {"architecture": "ConditionalUnet1D", **{k: list(v) if isinstance(v, tuple) else v
                                                           for k, v in UNET.items()},
                   "params": count(policy), "obs_horizon": T_O, "pred_horizon": H,
                   "optimizer": f"AdamW lr {peak_lr:g} betas (0.95, 0.999) wd 1e-6, cosine, 500 warm-up",
                   "batch": 256, "ema": "power 0.75, max 0.9999", "steps": ck["step"],
                   "last_log": last("policy")},
        "hi": {**hi_training, "last_log": last(f"hi{n}")},
        "lo": {"widths": f"{S}+{A} -> 512 x 4 -> {S}, Mish, dropout 0.02", "params": count(lo),
               "last_log": last("lo")},
    }
    stats = {"normalization": data["normalization"], "exec_horizon": EXEC,
             "description": f"{ENV}: ConditionalUnet1D policy, hi and lo world models trained "
                            "on hint2 collect play data (scripts/train_calvin.py)",
             "training": training}
    (out / "stats.json").write_text(json.dumps(stats, indent=1) + "\n")
    print(f"wrote {out}/policy.onnx, hi.onnx, lo.onnx, stats.json, reference-io.npz")


# ---------------------------------------------------------------- policy sizes

SIZES = [
    ((256, 512, 1024), 5, 256),  # diffusion_policy's low-dim default
    ((64, 128, 256), 5, 64),
    ((64, 128, 256), 3, 64),
    ((48, 96, 192), 5, 64),
    ((32, 64, 128), 5, 64),
    ((32, 64, 128), 3, 64),  # the one trained
]


def cmd_sizes(args):
    """Exports untrained ConditionalUnet1D policies of the candidate sizes (for timing)."""
    torch.set_num_threads(1)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for dims, k, dsed in SIZES:
        torch.manual_seed(0)
        m = ConditionalUnet1D(S, A, T_O, dims, k, dsed).eval()
        name = f"unet-{'-'.join(map(str, dims))}-k{k}"
        path = out / f"{name}.onnx"
        ex = (torch.zeros(2, T_O, S), torch.zeros(2, H, A), torch.zeros(2))
        export(m, ex, ["obs", "sample", "timestep"], ["noise"], path)
        n = sum(p.numel() for p in m.parameters())
        print(f"{name}: {n} params -> {path}", flush=True)


# ---------------------------------------------------------------- scheduler reference


def cmd_scheduler_ref(args):
    from diffusers import DDIMScheduler
    ddpm_s = ddpm()
    ddim_s = DDIMScheduler(num_train_timesteps=100, beta_schedule="squaredcos_cap_v2",
                           clip_sample=True, prediction_type="epsilon", set_alpha_to_one=True,
                           steps_offset=0)
    ddim_s.set_timesteps(10)
    g = torch.Generator().manual_seed(3)
    shape = (4, H, A)
    out = {"alphas_cumprod": ddpm_s.alphas_cumprod.numpy().astype(np.float64),
           "ddim_timesteps": ddim_s.timesteps.numpy().astype(np.int64)}
    # DDPM: steps from a few timesteps, with the variance noise diffusers draws.
    ddpm_s.set_timesteps(100)
    ts = [99, 60, 17, 1, 0]
    xs, eps, zs, prevs = [], [], [], []
    for t in ts:
        x = torch.randn(shape, generator=g) * 1.5
        e = torch.randn(shape, generator=g)
        seed = 100 + t
        z = torch.randn(shape, generator=torch.Generator().manual_seed(seed))
        prev = ddpm_s.step(e, t, x, generator=torch.Generator().manual_seed(seed)).prev_sample
        xs.append(x), eps.append(e), zs.append(z), prevs.append(prev)
    out.update({"ddpm_t": np.array(ts), "ddpm_x": torch.stack(xs).numpy(),
                "ddpm_eps": torch.stack(eps).numpy(), "ddpm_z": torch.stack(zs).numpy(),
                "ddpm_prev": torch.stack(prevs).numpy()})
    xs, eps, prevs, x0s = [], [], [], []
    for t in ddim_s.timesteps.tolist():
        x = torch.randn(shape, generator=g) * 1.5
        e = torch.randn(shape, generator=g)
        r = ddim_s.step(e, t, x, eta=0.0)
        xs.append(x), eps.append(e), prevs.append(r.prev_sample), x0s.append(r.pred_original_sample)
    out.update({"ddim_x": torch.stack(xs).numpy(), "ddim_eps": torch.stack(eps).numpy(),
                "ddim_prev": torch.stack(prevs).numpy(), "ddim_x0": torch.stack(x0s).numpy()})
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    np.savez(args.out, **out)
    print(f"wrote {args.out} (diffusers {__import__('diffusers').__version__})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("data")
    p.add_argument("--play", required=True)
    p.add_argument("--collect", default=None, help="the hint2 collect command (provenance)")
    p.add_argument("--work", required=True)
    for name, default_epochs in (("lo", 6), ("hi", 4)):
        p = sub.add_parser(name)
        p.add_argument("--work", required=True)
        p.add_argument("--epochs", type=int, default=default_epochs)
        p.add_argument("--threads", type=int, default=1)
        if name == "hi":
            p.add_argument("--tau", type=float, default=None,
                           help="discount each target by exp(-steps until the set begins / TAU)")
            p.add_argument("--segments", type=int, choices=(1, 2), default=None,
                           help="train only this N (default: N = 1 and 2, keep the more accurate)")
    p = sub.add_parser("policy")
    p.add_argument("--work", required=True)
    p.add_argument("--steps", type=int, default=12000, help="steps of this run")
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--resume", action="store_true", help="continue from WORK/policy.pt")
    p.add_argument("--max-minutes", type=float, default=45)
    p.add_argument("--log-every", type=int, default=500)
    p.add_argument("--threads", type=int, default=1)
    p = sub.add_parser("export")
    p.add_argument("--work", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--hi-only", metavar="BUNDLE", default=None,
                   help="export only f_hi, with the policy and f_lo of this bundle (stats.json from its manifest)")
    p = sub.add_parser("sizes")
    p.add_argument("--out", required=True)
    p = sub.add_parser("scheduler-ref")
    p.add_argument("--out", required=True)
    args = ap.parse_args()
    if getattr(args, "work", None) and args.cmd != "data":
        set_dims(args.work)
    {"data": cmd_data, "lo": cmd_lo, "hi": cmd_hi, "policy": cmd_policy, "export": cmd_export,
     "scheduler-ref": cmd_scheduler_ref, "sizes": cmd_sizes}[args.cmd](args)


if __name__ == "__main__":
    main()
