"""hint2.Guide and hint2.World: a Toy Squares episode driven from Python
is the episode `hint2 run` runs for the same seed; bad bundles and inputs
are refused."""

import json

import numpy as np
import pytest

import hint2
from conftest import CALVIN_ENV, ROOT, TOY_BUNDLE, TOY_ENV, run_cli

MAX_STEPS = 160


def python_episode(art, guide, seed):
    """The control loop of `hint2 run` (runtime/episode.rs), in Python."""
    env = hint2.World("toy-squares").reset(seed)
    guide.reset(seed)
    tracker = art.tracker()
    steps, events, last = 0, [], None
    while True:
        labels = env.labels
        if labels != last and labels:
            events.append(" & ".join(sorted(labels, key=art.labels.index)))
        last = labels
        tracker.step(labels, env.state)
        if tracker.violated:
            return "violated", steps, events
        if tracker.satisfied:
            return "satisfied", steps, events
        if steps == MAX_STEPS:
            return "undecided", steps, events
        env.step(guide.act(env.state, labels))
        steps += 1


@pytest.mark.parametrize(
    "spec,guide",
    [("chain-2.spec", "hint2"), ("rich.spec", "hint2"), ("chain-2.spec", "none"), ("chain-3.spec", "stl-gpc")],
)
def test_an_episode_from_python_is_hint2_runs(cli, tmp_path, spec, guide):
    art = hint2.compile(ROOT / "specs" / "toy-squares" / spec, env=TOY_ENV)
    path = tmp_path / "a.json"
    art.save(path)
    seeds = [0, 1, 2]
    out = tmp_path / "run.json"
    r = run_cli([cli["hint2"], "run", "--artifact", path, "--bundle", TOY_BUNDLE, "--guide", guide,
                 "--seed", seeds[0], "--episodes", len(seeds), "--max-steps", MAX_STEPS,
                 "--out", out, "--quiet"])
    assert r.returncode == 0, r.stderr
    want = json.loads(out.read_text())["per_episode"]
    g = hint2.Guide(art, TOY_BUNDLE, guide=guide)
    got = [python_episode(art, g, s) for s in seeds]
    assert [(o, n, e) for o, n, e in got] == [(w["outcome"], w["steps"], w["events"]) for w in want]


def test_decide_returns_a_chunk_and_act_replans_every_exec_horizon():
    art = hint2.compile(ROOT / "specs" / "toy-squares" / "chain-2.spec", env=TOY_ENV)
    g = hint2.Guide(art, TOY_BUNDLE, candidates=8, seed=5)
    env = hint2.World("toy-squares").reset(5)
    chunk = g.decide(env.state, env.labels)
    assert chunk.shape == (g.exec_horizon, g.action_dim) and np.isfinite(chunk).all()
    # The same seed, the same first chunk, action by action through act.
    g.reset(5)
    acts = [g.act(env.state, env.labels) for _ in range(g.exec_horizon)]
    assert g.decisions == 2
    np.testing.assert_array_equal(np.stack(acts), chunk)
    g.act(env.state, env.labels)
    assert g.decisions == 3 and g.decision_seconds > 0


def test_bad_bundles_and_inputs_are_refused(tmp_path):
    art = hint2.compile(ROOT / "specs" / "toy-squares" / "chain-2.spec", env=TOY_ENV)
    with pytest.raises(hint2.BundleError, match="bundle `.*nowhere`"):
        hint2.Guide(art, tmp_path / "nowhere")
    calvin = hint2.compile(ROOT / "specs" / "calvin" / "region.spec", env=CALVIN_ENV)
    with pytest.raises(hint2.BundleError, match="calvin-ur5e"):
        hint2.Guide(calvin, TOY_BUNDLE)
    with pytest.raises(ValueError, match="steers toward a goal"):
        hint2.Guide(art, TOY_BUNDLE, guide="itps")
    with pytest.raises(ValueError, match="expected \"hint2\", \"none\" or \"stl-gpc\""):
        hint2.Guide(art, TOY_BUNDLE, guide="best")
    with pytest.raises(ValueError, match="candidates = 0"):
        hint2.Guide(art, TOY_BUNDLE, candidates=0)
    g = hint2.Guide(art, TOY_BUNDLE, candidates=4)
    with pytest.raises(ValueError, match=r"state: expected shape \[S\] = \[2\], got \[3\]"):
        g.act(np.zeros(3), set())
    with pytest.raises(ValueError, match="not in the artifact's Σ_M"):
        g.act(np.zeros(2), {"at_red", "at_blue"})
    with pytest.raises(ValueError, match="calvin-ur5e needs MuJoCo"):
        hint2.World("calvin-ur5e")
    env = hint2.World("toy-squares").reset(0)
    with pytest.raises(ValueError, match="2 components"):
        env.step(np.zeros(1))


def test_a_corrupt_bundle_file_is_a_bundle_error(tmp_path):
    import shutil

    art = hint2.compile(ROOT / "specs" / "toy-squares" / "chain-2.spec", env=TOY_ENV)
    broken = tmp_path / "bundle"
    shutil.copytree(TOY_BUNDLE, broken)
    (broken / "hi.onnx").write_bytes(b"\x08\x07garbage")
    with pytest.raises(hint2.BundleError, match="hi.onnx"):
        hint2.Guide(art, broken)
    (broken / "manifest.json").write_text("{")
    with pytest.raises(hint2.BundleError, match="manifest.json"):
        hint2.Guide(art, broken)
