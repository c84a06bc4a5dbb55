"""Tracker: the automaton run on real labels (names or bools), the
low-level atoms read from the state, and hint2 run's satisfaction rule."""

import numpy as np
import pytest

import hint2
from conftest import TOY_ENV


def chain():
    return hint2.compile("F (at_red & X F at_blue)", env=TOY_ENV)


def test_the_tracker_accepts_red_then_blue_only():
    art = chain()
    t = art.tracker()
    assert t.state == art.initial and not t.accepted and not t.violated
    for labels in [set(), {"at_blue"}, set(), {"at_red"}, {"at_red"}, set()]:
        t.step(labels)
        assert not t.accepted
    t.step({"at_blue"})
    assert t.accepted and t.satisfied and t.visits == 1 and t.steps == 7
    assert t.potential == max(art.potentials)
    t.reset()
    assert t.state == art.initial and t.steps == 0 and t.visits == 0


def test_names_and_bool_masks_are_the_same_letters():
    art = chain()
    a, b = art.tracker(), art.tracker()
    rng = np.random.default_rng(0)
    for _ in range(200):
        i = int(rng.integers(0, len(art.labels) + 1))
        mask = np.zeros(len(art.labels), dtype=bool)
        names = set()
        if i < len(art.labels):
            mask[i] = True
            names = {art.labels[i]}
        form = rng.integers(0, 3)
        b.step(mask if form == 0 else list(map(bool, mask)) if form == 1 else tuple(mask))
        a.step(names)
        assert a.state == b.state


def test_safety_violation_is_final():
    art = hint2.compile("F at_red & G !at_green", env=TOY_ENV)
    t = art.tracker()
    t.step({"at_green"})
    assert t.violated and not t.satisfied
    t.step({"at_red"})
    assert t.violated and not t.accepted


def test_recurrence_needs_two_arrivals():
    art = hint2.compile("G F at_red", env=TOY_ENV)
    t = art.tracker()
    t.step({"at_red"})
    assert t.accepted and t.visits == 1 and not t.satisfied
    t.step({"at_red"})  # held: no new arrival
    assert t.visits == 1
    t.step(set())
    t.step({"at_red"})
    assert t.visits == 2 and t.satisfied


def test_low_level_atoms_come_from_the_state():
    art = hint2.compile("let near = norm(pos) - 0.3 < 0;\nF at_red & G !near", env=TOY_ENV)
    t = art.tracker()
    t.step(set(), np.array([0.9, 0.9]))
    assert not t.violated
    t.step(set(), np.array([0.1, 0.0], dtype=np.float32))
    assert t.violated
    with pytest.raises(ValueError, match=r"low-level atoms \(near\): give the state vector"):
        art.tracker().step(set())
    with pytest.raises(ValueError, match="read state index 1 but the state has 1"):
        art.tracker().step(set(), np.array([0.5]))


@pytest.mark.parametrize(
    "labels,match",
    [
        ({"at_rd"}, "`at_rd` is not a label .*did you mean `at_red`"),
        ("at_red", "not one string"),
        ({"at_red", "at_blue"}, r"label set \{at_red, at_blue\} is not feasible"),
        ([True, False], "2 bools for 4 labels"),
        (np.zeros(4, dtype=np.float64), "1-D bool of length 4"),
        (np.zeros((2, 4), dtype=bool), "1-D bool of length 4"),
        ([1, 2], "expected label names .str. or bools, got int"),
        (7, "expected a set of label names or a bool array, got int"),
    ],
)
def test_bad_labels_are_value_errors(labels, match):
    with pytest.raises(ValueError, match=match):
        chain().tracker().step(labels)
