"""Steering a PyTorch diffusion policy's denoising loop with hint2, in the
style of diffusion_policy's `conditional_sample`: at every DDIM step the
predicted clean chunk x̂₀ moves up ∇ log J (J: hint2's expected cumulative
automaton potential, through *your* high-level world model f_hi) and up the
hinged safety robustness (through *your* dynamics model f_lo); the step then
continues from the steered x̂₀. The K candidates are ranked by J at the end.

Run it (PyTorch installed):  python python/examples/guided_ddim.py
The models here are small untrained stand-ins, so the numbers it prints show
the mechanics (J of the guided chunks against the unguided ones from the same
noise), not a trained policy's behaviour. docs/python.md walks through it.
"""

import pathlib

import torch

import hint2
import hint2.torch

ROOT = pathlib.Path(__file__).resolve().parents[2]


class DDIM:
    """The DDIM update (eta = 0) on a squared-cosine schedule, as diffusers'
    DDIMScheduler computes it for `prediction_type="epsilon"`."""

    def __init__(self, train_steps=100, inference_steps=10):
        t = torch.arange(train_steps + 1, dtype=torch.float64) / train_steps
        f = torch.cos((t + 0.008) / 1.008 * torch.pi / 2) ** 2
        betas = (1 - f[1:] / f[:-1]).clamp(max=0.999)
        self.alphas_cumprod = torch.cumprod(1 - betas, 0).float()
        step = train_steps // inference_steps
        self.timesteps = list(range(train_steps - step, -1, -step))

    def x0(self, x, eps, t):
        a = self.alphas_cumprod[t]
        return (x - (1 - a).sqrt() * eps) / a.sqrt()

    def eps(self, x, x0, t):
        a = self.alphas_cumprod[t]
        return (x - a.sqrt() * x0) / (1 - a).sqrt()

    def step(self, x0, eps, t, t_prev):
        a_prev = self.alphas_cumprod[t_prev] if t_prev >= 0 else torch.tensor(1.0)
        return a_prev.sqrt() * x0 + (1 - a_prev).sqrt() * eps


def guided_sample(policy, f_hi, f_lo, art, q, obs, state, labels, *, k=32, horizon=16,
                  action_dim=2, hi_chunk=8, scale=1.0, safety_scale=1.0, epsilon=0.05, step=0.2,
                  scheduler=None, generator=None):
    """K action chunks [K, horizon, action_dim] denoised with hint2's
    guidance, and their J (best first). `scale` weighs log J and
    `safety_scale` the hinged robustness min(ρ − ε, 0) in the objective;
    each denoising step moves x̂₀ by at most `step` per action component
    along the objective's gradient (0 for either scale: that part off)."""
    scheduler = scheduler or DDIM()
    trajectory = torch.randn(k, horizon, action_dim, generator=generator)
    ts = scheduler.timesteps
    for i, t in enumerate(ts):
        with torch.no_grad():
            eps = policy(trajectory, torch.full((k,), t), obs.expand(k, -1))
        x0 = scheduler.x0(trajectory, eps, t).clamp(-1, 1).detach().requires_grad_()
        objective = torch.zeros(())
        if scale > 0:
            ell = torch.sigmoid(f_hi(state.expand(k, -1), labels.expand(k, -1), x0[:, :hi_chunk]))
            objective = objective + scale * hint2.torch.score(art, q, ell).log().sum()
        if safety_scale > 0 and art.atoms:
            states = f_lo(state.expand(k, -1), x0)  # [K, horizon, S]: the predicted states
            rho = hint2.torch.safety(art, q, states, temperature=0.02)
            objective = objective + safety_scale * torch.clamp(rho - epsilon, max=0).sum()
        if objective.requires_grad:
            (grad,) = torch.autograd.grad(objective, x0)
            # A step of at most `step` per action component, per candidate.
            norm = grad.abs().amax(dim=(1, 2), keepdim=True).clamp(min=1e-12)
            x0 = x0 + step * grad / norm
        x0 = x0.detach()
        eps = scheduler.eps(trajectory, x0, t)
        t_prev = ts[i + 1] if i + 1 < len(ts) else -1
        trajectory = scheduler.step(x0, eps, t, t_prev)
    with torch.no_grad():
        ell = torch.sigmoid(f_hi(state.expand(k, -1), labels.expand(k, -1), trajectory[:, :hi_chunk]))
        j = hint2.torch.score(art, q, ell)
    order = torch.argsort(j, descending=True)
    return trajectory[order], j[order]


# Stand-ins for the user's own models (shapes as diffusion_policy's low-dim policies).
class Policy(torch.nn.Module):
    """ε(x_t, t, obs): a small MLP over the flattened chunk."""

    def __init__(self, horizon, action_dim, obs_dim):
        super().__init__()
        self.shape = (horizon, action_dim)
        self.net = torch.nn.Sequential(
            torch.nn.Linear(horizon * action_dim + 1 + obs_dim, 128), torch.nn.Mish(),
            torch.nn.Linear(128, horizon * action_dim))

    def forward(self, x, t, obs):
        h = torch.cat([x.flatten(1), t[:, None].float() / 100, obs], 1)
        return self.net(h).reshape(-1, *self.shape)


class SquaresLabels(torch.nn.Module):
    """f_hi(state, labels, actions) → label logits of the next N segments
    [K, N, L]; here written by hand for Toy Squares (a label holds inside its
    square: the logit grows with the depth into it at the end of each
    segment of the chunk), where yours would be a trained network."""

    centres = torch.tensor([[-0.6, 0.6], [0.6, 0.6], [-0.6, -0.6], [0.6, -0.6]])  # green, red, yellow, blue

    def __init__(self, segments, half=0.15, sharpness=20.0):
        super().__init__()
        self.segments, self.half, self.sharpness = segments, half, sharpness

    def forward(self, state, labels, actions):
        path = state[:, None, :] + 0.05 * torch.cumsum(actions, 1)  # [K, H, 2]
        ends = path[:, actions.shape[1] // self.segments - 1 :: actions.shape[1] // self.segments]
        depth = self.half - (ends[:, :, None, :] - self.centres).abs().amax(-1)  # [K, N, L]
        return self.sharpness * depth


class Dynamics(torch.nn.Module):
    """f_lo(state, actions) → the states after each action [K, H, S] (here: integrate)."""

    def forward(self, state, actions):
        return state[:, None, :] + 0.05 * torch.cumsum(actions, 1)


def main():
    torch.manual_seed(0)
    # Red, then blue; never into the disc of radius 0.3 around the centre.
    spec = "let centre = norm(pos) - 0.3 < 0;\nF (at_red & F at_blue) & G !centre"
    art = hint2.compile(spec, env=ROOT / "specs" / "toy-squares" / "env.json")
    horizon, action_dim, hi_chunk, segments = 16, 2, 16, 2
    state = torch.tensor([[0.3, 0.5]])
    obs = state.repeat(1, 2)
    labels = torch.zeros(1, len(art.labels))
    policy = Policy(horizon, action_dim, obs.shape[1])
    f_hi = SquaresLabels(segments)
    f_lo = Dynamics()
    for scale in (0.0, 1.0):
        chunks, j = guided_sample(policy, f_hi, f_lo, art, art.initial, obs, state, labels,
                                  hi_chunk=hi_chunk, scale=scale, safety_scale=scale,
                                  generator=torch.Generator().manual_seed(1))
        rho = hint2.torch.safety(art, art.initial, f_lo(state.expand(len(chunks), -1), chunks))
        print(f"scale {scale}: J best {j[0]:.3f}, mean {j.mean():.3f}; "
              f"chunks entering the disc {(rho < 0).sum().item()} of {len(chunks)}")


if __name__ == "__main__":
    main()
