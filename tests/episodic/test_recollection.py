import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from episodic_air.config import RecollectionConfig
from episodic_air.episodic.likelihood import similarity
from episodic_air.episodic.recollection import Recollector, goal_similarities, recall, recall_by_name


def test_similarities_match_f_l(rng: np.random.Generator) -> None:
    goals = rng.uniform(0, 5, (30, 32))
    g = rng.uniform(0, 5, 32)
    sigma = np.full(32, 1.5)
    expected = [similarity(g, row, sigma) for row in goals]
    np.testing.assert_allclose(goal_similarities(g, goals, 1 / sigma), expected, rtol=1e-12)


@settings(max_examples=60, deadline=None)
@given(
    st.integers(0, 40),
    st.integers(1, 8),
    st.floats(0.0, 1.0),
    st.sampled_from(["capped", "full"]),
    st.integers(0, 2**31),
)
def test_recall_contract(k_stored: int, cap: int, theta: float, history: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    goals = rng.choice([0.0, 1.0, 3.0], size=(k_stored, 4)) + rng.normal(0, 0.1, (k_stored, 4))
    g = np.zeros(4)
    inv_sigma = np.full(4, 1.0)
    cfg = RecollectionConfig(theta_rho=theta, k=cap, history=history)  # type: ignore[arg-type]
    got = recall(g, goals, inv_sigma, cfg)
    # Naive reference: scan newest to oldest, keep relevant ones, stop at K when capped.
    ref = []
    for i in range(k_stored - 1, -1, -1):
        if similarity(g, goals[i], 1 / inv_sigma) >= theta:
            ref.append(i)
    if history == "capped":
        ref = ref[:cap]
        assert len(got) <= cap
    assert list(got) == ref
    assert all(np.diff(got) < 0)  # newest first


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**31), st.integers(1, 6), st.sampled_from(["capped", "full"]))
def test_recollector_equals_recall_as_memory_grows(seed: int, cap: int, history: str) -> None:
    rng = np.random.default_rng(seed)
    goals = rng.choice([0.0, 1.0, 3.0], size=(60, 4))
    cfg = RecollectionConfig(theta_rho=0.6, k=cap, history=history)  # type: ignore[arg-type]
    inv_sigma = np.ones(4)
    rec = Recollector(cfg, inv_sigma)
    g = goals[0].copy()
    for k in list(range(0, 60, 7)) + [60, 60]:
        if k == 35:
            g = goals[1].copy()  # the goal changes: everything is recomputed
        np.testing.assert_array_equal(rec(g, goals[:k]), recall(g, goals[:k], inv_sigma, cfg))


def test_recall_by_name_keeps_look_alike_goals_apart() -> None:
    # Rooms 2 and 5 of the office look alike: one goal vector for both, two names.
    look = np.full(4, 1.0)
    names = ["room2", "room5", "room2", "room5", "room5", "room2", "room2"]
    goals = np.tile(look, (len(names), 1))
    inv_sigma = np.ones(4)
    by_similarity = RecollectionConfig(theta_rho=0.5, k=3)
    by_name = RecollectionConfig(theta_rho=0.5, k=3, key="name")
    # The paper's key recalls the three latest of either room; the name key only room 2's.
    np.testing.assert_array_equal(recall(look, goals, inv_sigma, by_similarity), [6, 5, 4])
    np.testing.assert_array_equal(recall_by_name("room2", names, by_name), [6, 5, 2])
    np.testing.assert_array_equal(recall_by_name("room5", names, by_name), [4, 3, 1])
    full = RecollectionConfig(k=3, key="name", history="full")
    np.testing.assert_array_equal(recall_by_name("room2", names, full), [6, 5, 2, 0])


@settings(max_examples=40, deadline=None)
@given(st.lists(st.sampled_from(["a", "b", "c"]), max_size=30), st.integers(1, 6), st.integers(0, 30))
def test_recollector_by_name_equals_recall_by_name(names: list[str], cap: int, split: int) -> None:
    cfg = RecollectionConfig(k=cap, key="name")
    goals = np.zeros((len(names), 2))
    rec = Recollector(cfg, np.ones(2))
    cut = min(split, len(names))
    # Incrementally: first a prefix of the memory, then all of it, then another goal.
    for n_stored in (cut, len(names)):
        for goal in ("a", "b"):
            got = rec(np.zeros(2), goals[:n_stored], goal, lambda s, n=n_stored: names[s:n])
            np.testing.assert_array_equal(got, recall_by_name(goal, names[:n_stored], cfg))


def test_recollector_by_name_needs_the_names() -> None:
    rec = Recollector(RecollectionConfig(key="name"), np.ones(2))
    with pytest.raises(ValueError, match="needs the goal's name"):
        rec(np.zeros(2), np.zeros((1, 2)))
