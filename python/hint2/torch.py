"""hint2's guidance signals as PyTorch autograd functions, so that gradients
flow from J (or from the safety robustness ρ) through your own world model
into your actions:

    import hint2, hint2.torch
    ell = f_hi(state, labels, actions).sigmoid()      # [K, N, L], requires grad
    J = hint2.torch.score(art, q, ell)                # [K]
    J.log().sum().backward()                          # d log J / d actions

The values and gradients are hint2's own (`Artifact.score_grad`,
`Artifact.safety`), computed on the CPU in the tensor's dtype (float32 or
float64; others are computed in float64) and returned on the tensor's
device. First derivatives only (no double backward).
"""

import numpy as _np
import torch as _torch

__all__ = ["score", "safety"]


def _numpy(t):
    x = t.detach().cpu().numpy()
    if x.dtype not in (_np.float32, _np.float64):
        x = x.astype(_np.float64)
    return x


def _tensor(a, like):
    return _torch.from_numpy(_np.ascontiguousarray(a)).to(device=like.device, dtype=like.dtype)


class _Score(_torch.autograd.Function):
    @staticmethod
    def forward(ctx, label_probs, artifact, q):
        x = _numpy(label_probs)
        if ctx.needs_input_grad[0]:
            j, g = artifact.score_grad(q, x)
            ctx.save_for_backward(_tensor(g, label_probs))
        else:
            j = artifact.score(q, x)
        return _tensor(j, label_probs)

    @staticmethod
    @_torch.autograd.function.once_differentiable
    def backward(ctx, grad_j):
        (g,) = ctx.saved_tensors
        return grad_j[:, None, None] * g, None, None


class _Safety(_torch.autograd.Function):
    @staticmethod
    def forward(ctx, states, artifact, q, labels, temperature):
        rho, g = artifact.safety(q, _numpy(states), labels, temperature)
        ctx.save_for_backward(_tensor(g, states))
        return _tensor(rho, states)

    @staticmethod
    @_torch.autograd.function.once_differentiable
    def backward(ctx, grad_rho):
        (g,) = ctx.saved_tensors
        return grad_rho[:, None, None] * g, None, None, None, None


def score(artifact, q, label_probs):
    """J of Proposition 1 for each candidate: `label_probs` is `[K, N, L]`
    (probabilities in [0, 1]), the result `[K]`, differentiable in
    `label_probs`."""
    return _Score.apply(label_probs, artifact, int(q))


def safety(artifact, q, states, labels=None, temperature=None):
    """The safety robustness ρ of each predicted trajectory, `states` being
    `[K, H, S]` (the states after 1..H steps), with the label set `labels`
    held; `temperature` > 0 for the smooth robustness. Differentiable in
    `states`."""
    return _Safety.apply(states, artifact, int(q), labels, temperature)
