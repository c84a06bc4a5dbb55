"""Artifact.score / score_grad / safety against a plain numpy implementation
of the same formulas (read from the artifact's JSON) and against central
finite differences; and their refusals of bad arrays."""

import json

import numpy as np
import pytest

import hint2
from conftest import CALVIN_ENV, ROOT, TOY_ENV

# patrol and cyclic are recurrence specs, not stutter-invariant at their accepting state (W0301).
pytestmark = pytest.mark.filterwarnings("ignore::hint2.SpecWarning")

SCORED = [
    ("toy-squares/chain-3.spec", TOY_ENV),
    ("toy-squares/patrol.spec", TOY_ENV),
    ("toy-squares/rich.spec", TOY_ENV),
    ("calvin/cyclic.spec", CALVIN_ENV),
    ("calvin/branched.spec", CALVIN_ENV),
    ("calvin/conditional.spec", CALVIN_ENV),
]


def compiled(name, env):
    return hint2.compile(ROOT / "specs" / name, env=env)


def numpy_score(art, q, probs):
    """J = Σ_k vᵀ α_k of Proposition 1, written from docs/artifact.md."""
    doc = json.loads(art.to_json())
    delta_hi = np.array(doc["automaton"]["delta_hi"])  # [Q, |Σ_M|]
    v = np.array(doc["potentials"])
    member = np.zeros((len(doc["sigma_m"]), len(doc["labels"])), dtype=bool)
    for h, s in enumerate(doc["sigma_m"]):
        member[h, s] = True
    k, n, _ = probs.shape
    # u[c, k, h] = Π_i (ℓ or 1 − ℓ), normalized over Σ_M.
    u = np.where(member[None, None], probs[:, :, None, :], 1.0 - probs[:, :, None, :]).prod(-1)
    z = u.sum(-1, keepdims=True)
    p = np.where(z > 0, u / np.where(z > 0, z, 1.0), 1.0 / member.shape[0])
    alpha = np.zeros((k, len(v)))
    alpha[:, q] = 1.0
    j = np.zeros(k)
    for step in range(n):
        nxt = np.zeros_like(alpha)
        for h in range(member.shape[0]):
            np.add.at(nxt.T, delta_hi[:, h], (alpha * p[:, step, h][:, None]).T)
        alpha = nxt
        j += alpha @ v
    return j


def random_probs(art, k=32, n=4, seed=0, lo=0.02, hi=0.98):
    rng = np.random.default_rng(seed)
    return rng.uniform(lo, hi, size=(k, n, len(art.labels)))


@pytest.mark.parametrize("name,env", SCORED)
def test_score_equals_the_numpy_formula_from_every_state(name, env):
    art = compiled(name, env)
    probs = random_probs(art)
    for q in range(art.states):
        np.testing.assert_allclose(art.score(q, probs), numpy_score(art, q, probs), rtol=1e-12, atol=1e-12)
        j, _ = art.score_grad(q, probs)
        np.testing.assert_allclose(j, art.score(q, probs), rtol=0, atol=1e-12)


@pytest.mark.parametrize("name,env", SCORED)
def test_score_grad_equals_central_differences(name, env):
    art = compiled(name, env)
    probs = random_probs(art, k=3, n=3, seed=1, lo=0.1, hi=0.9)
    eps = 1e-6
    for q in range(art.states):
        _, g = art.score_grad(q, probs)
        fd = np.zeros_like(probs)
        for idx in np.ndindex(probs.shape):
            up, down = probs.copy(), probs.copy()
            up[idx] += eps
            down[idx] -= eps
            fd[idx] = (art.score(q, up)[idx[0]] - art.score(q, down)[idx[0]]) / (2 * eps)
        np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-7)


def test_float32_in_float32_out_and_any_layout():
    art = compiled("toy-squares/rich.spec", TOY_ENV)
    probs = random_probs(art)
    j64, g64 = art.score_grad(art.initial, probs)
    j32, g32 = art.score_grad(art.initial, probs.astype(np.float32))
    assert j32.dtype == np.float32 and g32.dtype == np.float32
    np.testing.assert_allclose(j32, j64, rtol=1e-5)
    np.testing.assert_allclose(g32, g64, rtol=1e-3, atol=1e-5)
    # A non-contiguous view (the candidates reversed, labels through a transpose).
    view = np.ascontiguousarray(probs.transpose(2, 1, 0)).transpose(2, 1, 0)[::-1]
    assert not view.flags["C_CONTIGUOUS"]
    np.testing.assert_allclose(art.score(art.initial, view), art.score(art.initial, probs[::-1].copy()))
    # Unchanged inputs (the gradient is written into a fresh array).
    before = probs.copy()
    art.score_grad(art.initial, probs)
    assert np.array_equal(before, probs)


def test_selection_prefers_progress():
    # Candidates that predict red then blue score higher than ones that predict neither.
    art = hint2.compile("F (at_red & X F at_blue)", env=TOY_ENV)
    red, blue = art.labels.index("at_red"), art.labels.index("at_blue")
    good = np.full((1, 2, 4), 0.01)
    good[0, 0, red] = good[0, 1, blue] = 0.99
    idle = np.full((1, 2, 4), 0.01)
    assert art.score(art.initial, good)[0] > art.score(art.initial, idle)[0]


@pytest.mark.parametrize(
    "probs,match",
    [
        (np.zeros((4, 4)), r"label_probs: expected shape \[K, N, L\] = \[\*, \*, 4\], got \[4, 4\]"),
        (np.zeros((2, 3, 5)), r"= \[\*, \*, 4\], got \[2, 3, 5\]"),
        (np.zeros((2, 3, 4), dtype=np.int64), "dtype float32 or float64, got int64"),
        ([[[0.5] * 4]], "expected a numpy array of shape .*, got list"),
        (np.full((2, 3, 4), np.nan), r"label_probs\[0, 0, 0\] = NaN is not finite"),
        (np.pad(np.full((1, 1, 4), 0.5), ((1, 0), (0, 0), (0, 0)), constant_values=1.5),
         r"label_probs\[0, 0, 0\] = 1.5 is outside \[0, 1\]"),
    ],
)
def test_bad_arrays_are_value_errors_naming_the_problem(probs, match):
    art = hint2.compile("F (at_red & X F at_blue)", env=TOY_ENV)
    for f in (art.score, art.score_grad):
        with pytest.raises(ValueError, match=match):
            f(art.initial, probs)


def test_bad_states_are_value_errors():
    art = hint2.compile("F (at_red & X F at_blue)", env=TOY_ENV)
    probs = random_probs(art)
    for q in (-1, art.states):
        with pytest.raises(ValueError, match=f"q = {q} is not a state"):
            art.score(q, probs)


# The safety robustness: `G !near` with near := ‖pos‖ − 0.3 < 0, so ρ of a
# trajectory is min over its states of ‖pos‖ − 0.3 (docs/artifact.md).
SAFE = "let near = norm(pos) - 0.3 < 0;\nF at_red & G !near"


def test_safety_is_the_least_margin_along_the_trajectory():
    art = hint2.compile(SAFE, env=TOY_ENV)
    rng = np.random.default_rng(2)
    states = rng.uniform(-1, 1, size=(16, 8, 2))
    rho, grad = art.safety(art.initial, states)
    dist = np.linalg.norm(states, axis=-1) - 0.3
    np.testing.assert_allclose(rho, dist.min(axis=1), rtol=1e-12)
    # The exact gradient is the unit vector of the closest state, nothing else.
    for c in range(16):
        t = int(np.argmin(dist[c]))
        want = np.zeros((8, 2))
        want[t] = states[c, t] / np.linalg.norm(states[c, t])
        np.testing.assert_allclose(grad[c], want, atol=1e-12)


def test_smooth_safety_gradient_equals_central_differences():
    art = compiled("toy-squares/rich.spec", TOY_ENV)
    rng = np.random.default_rng(3)
    states = rng.uniform(-0.3, 0.3, size=(3, 5, 2)) + np.array([0.0, 0.5])
    eps = 1e-6
    for labels in ([], ["at_red"]):
        rho, g = art.safety(art.initial, states, labels, temperature=0.05)
        fd = np.zeros_like(states)
        for idx in np.ndindex(states.shape):
            up, down = states.copy(), states.copy()
            up[idx] += eps
            down[idx] -= eps
            r_up = art.safety(art.initial, up, labels, temperature=0.05)[0][idx[0]]
            r_down = art.safety(art.initial, down, labels, temperature=0.05)[0][idx[0]]
            fd[idx] = (r_up - r_down) / (2 * eps)
        np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-7)


def test_safety_refuses_bad_input():
    art = hint2.compile(SAFE, env=TOY_ENV)
    ok = np.zeros((2, 3, 2)) + 0.5
    with pytest.raises(ValueError, match="read state index 1 but the states have 1"):
        art.safety(art.initial, np.zeros((2, 3, 1)))
    with pytest.raises(ValueError, match=r"states: expected shape \[K, H, S\]"):
        art.safety(art.initial, np.zeros((3, 2)))
    with pytest.raises(ValueError, match="not feasible"):
        art.safety(art.initial, ok, ["at_red", "at_blue"])
    with pytest.raises(ValueError, match="`at_rd` is not a label.*did you mean `at_red`"):
        art.safety(art.initial, ok, {"at_rd"})
    with pytest.raises(ValueError, match="temperature = -1"):
        art.safety(art.initial, ok, temperature=-1.0)
    with pytest.raises(ValueError, match=r"states\[1, 2, 0\] = inf is not finite"):
        bad = ok.copy()
        bad[1, 2, 0] = np.inf
        art.safety(art.initial, bad)
