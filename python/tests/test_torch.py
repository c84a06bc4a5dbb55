"""hint2.torch: the autograd wrappers' gradients against
torch.autograd.gradcheck, through a user's own model. Skipped where PyTorch
is not installed (the test command does not install it; see docs/python.md)."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import hint2  # noqa: E402
import hint2.torch  # noqa: E402
from conftest import ROOT, TOY_ENV  # noqa: E402


def rich():
    return hint2.compile(ROOT / "specs" / "toy-squares" / "rich.spec", env=TOY_ENV)


def test_score_gradcheck():
    art = rich()
    torch.manual_seed(0)
    ell = torch.rand(4, 3, len(art.labels), dtype=torch.float64).mul(0.8).add(0.1).requires_grad_()
    for q in range(art.states):
        assert torch.autograd.gradcheck(lambda x: hint2.torch.score(art, q, x), (ell,))


def test_safety_gradcheck_smooth():
    art = rich()
    torch.manual_seed(1)
    states = (torch.rand(3, 5, 2, dtype=torch.float64) * 0.6 - 0.3 + torch.tensor([0.0, 0.5], dtype=torch.float64))
    states.requires_grad_()
    for labels in (None, {"at_red"}):
        f = lambda s: hint2.torch.safety(art, art.initial, s, labels, temperature=0.05)  # noqa: E731
        assert torch.autograd.gradcheck(f, (states,))


def test_gradients_reach_the_actions_through_the_users_model():
    art = rich()
    torch.manual_seed(2)
    k, n, chunk, a = 6, 3, 4, 2
    f_hi = torch.nn.Sequential(
        torch.nn.Flatten(), torch.nn.Linear(chunk * a, 16), torch.nn.Tanh(), torch.nn.Linear(16, n * len(art.labels))
    ).double()
    actions = torch.randn(k, chunk, a, dtype=torch.float64, requires_grad=True)

    def objective(x):
        ell = torch.sigmoid(f_hi(x)).reshape(k, n, len(art.labels))
        return hint2.torch.score(art, art.initial, ell).log()

    assert torch.autograd.gradcheck(objective, (actions,))
    objective(actions).sum().backward()
    assert actions.grad is not None and actions.grad.abs().sum() > 0


def test_float32_tensors_stay_float32_and_match_numpy():
    art = rich()
    ell = torch.rand(8, 2, len(art.labels)) * 0.9 + 0.05
    j = hint2.torch.score(art, art.initial, ell)
    assert j.dtype == torch.float32 and j.shape == (8,)
    np.testing.assert_allclose(j.numpy(), art.score(art.initial, ell.numpy()), rtol=1e-6)
    # No gradient wanted: the plain score, nothing saved.
    assert not j.requires_grad


def test_the_documented_denoising_loop_steers_toward_the_spec():
    import importlib.util

    path = ROOT / "python" / "examples" / "guided_ddim.py"
    spec = importlib.util.spec_from_file_location("guided_ddim", path)
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    torch.manual_seed(0)
    art = hint2.compile("let centre = norm(pos) - 0.3 < 0;\nF (at_red & F at_blue) & G !centre", env=TOY_ENV)
    state = torch.tensor([[0.3, 0.5]])
    obs, labels = state.repeat(1, 2), torch.zeros(1, len(art.labels))
    policy, f_hi, f_lo = ex.Policy(16, 2, 4), ex.SquaresLabels(2), ex.Dynamics()
    out = {}
    for scale in (0.0, 1.0):
        chunks, j = ex.guided_sample(policy, f_hi, f_lo, art, art.initial, obs, state, labels, hi_chunk=16,
                                     scale=scale, safety_scale=scale, generator=torch.Generator().manual_seed(1))
        assert chunks.shape == (32, 16, 2) and bool((j[:-1] >= j[1:]).all())
        rho = hint2.torch.safety(art, art.initial, f_lo(state.expand(32, -1), chunks))
        out[scale] = (j.mean().item(), int((rho < 0).sum()))
    # From the same noise: guided chunks score higher and enter the disc less often.
    assert out[1.0][0] > out[0.0][0]
    assert out[1.0][1] < out[0.0][1]
