"""Behaviour cloning peers: kNN against a naive distance loop and scikit-learn's classifier; the MLP on a toy task."""

from __future__ import annotations

import numpy as np
from sklearn.neighbors import KNeighborsClassifier

from episodic_air.controller import Demonstration
from episodic_air.peers import make_peer
from episodic_air.peers.bc_knn import BCKNN, distance_vote
from episodic_air.peers.bc_mlp import BCMLP, stack_window
from episodic_air.peers.common import Sensors, scale_readings

PIONEER = Sensors.pioneer()


def _random_demos(rng: np.random.Generator, n: int = 3, t: int = 80) -> list[Demonstration]:
    out = []
    for _ in range(n):
        obs = np.hstack([rng.uniform(0.0, 5.0, (t, 16)), rng.integers(0, 2, (t, 16))])
        out.append(Demonstration("room2", obs, rng.integers(0, 4, t).astype(np.int32)))
    return out


def _naive_knn(demos: list[Demonstration], z: np.ndarray, k: int) -> int:
    rows = [(o, b) for d in demos for o, b in zip(d.observations, d.behaviors, strict=True)]
    scale = np.array([5.0] * 16 + [1.0] * 16)
    dist = []
    for o, b in rows:
        dist.append((float(np.sqrt(sum(((z[s] - o[s]) / scale[s]) ** 2 for s in range(32)))), int(b)))
    dist.sort(key=lambda p: p[0])
    votes: dict[int, float] = {}
    for d, b in dist[:k]:
        votes[b] = votes.get(b, 0.0) + 1.0 / d
    best = max(votes.values())
    return min(b for b, v in votes.items() if v == best)


def test_knn_against_a_naive_distance_loop_and_sklearn() -> None:
    rng = np.random.default_rng(0)
    demos = _random_demos(rng)
    peer = BCKNN(demos, k=5)
    peer.begin("room2")
    x = scale_readings(np.concatenate([d.observations for d in demos]), PIONEER)
    ref = KNeighborsClassifier(n_neighbors=5, weights="distance").fit(x, np.concatenate([d.behaviors for d in demos]))
    for _ in range(40):
        z = np.hstack([rng.uniform(0.0, 5.0, 16), rng.integers(0, 2, 16)])
        got = peer.act(z)
        assert got == _naive_knn(demos, z, 5)
        assert got == int(ref.predict(scale_readings(z[None, :], PIONEER))[0])


def test_knn_exact_match_wins_and_no_memory_of_time() -> None:
    rng = np.random.default_rng(1)
    demos = _random_demos(rng)
    peer = make_peer("bc-knn-memoryless", demos, 0)
    peer.begin("room2")
    z = demos[1].observations[17]
    first = peer.act(z)
    assert first == demos[1].behaviors[17]
    for o in demos[0].observations[:10]:
        peer.act(o)
    assert peer.act(z) == first
    assert distance_vote(np.array([0.0, 0.1, 0.1]), np.array([2, 5, 5], dtype=np.int32)) == 2


def test_window_stacking_by_hand() -> None:
    obs = np.arange(8.0).reshape(4, 2)  # ticks 0..3, two readings each
    got = stack_window(obs, 3)
    expected = np.array([[0, 1, 0, 1, 0, 1], [0, 1, 0, 1, 2, 3], [0, 1, 2, 3, 4, 5], [2, 3, 4, 5, 6, 7]], float)
    np.testing.assert_array_equal(got, expected)


def _separable(rng: np.random.Generator, t: int) -> Demonstration:
    obs = np.hstack([rng.uniform(0.0, 5.0, (t, 16)), np.zeros((t, 16))])
    return Demonstration("room2", obs, np.where(obs[:, 0] < 2.5, 1, 4).astype(np.int32))


def test_mlp_learns_a_separable_task() -> None:
    rng = np.random.default_rng(2)
    peer = BCMLP([_separable(rng, 1000) for _ in range(2)], seed=3, window=1)
    test = _separable(rng, 300)
    peer.begin("room2")
    acts = np.array([peer.act(o) for o in test.observations])
    # window 1: each tick on its own readings
    assert np.mean(acts == test.behaviors) > 0.95


def test_mlp_window_sees_the_past() -> None:
    # behavior = whether the reading 3 ticks ago was near: invisible to a window of 1, visible to a window of 4
    rng = np.random.default_rng(4)

    def demo(t: int) -> Demonstration:
        near = rng.random(t) < 0.5
        obs = np.hstack([np.where(near, 1.0, 4.0)[:, None] * np.ones((t, 16)), np.zeros((t, 16))])
        lagged = np.concatenate([np.zeros(3, bool), near[:-3]])
        return Demonstration("room2", obs, np.where(lagged, 2, 5).astype(np.int32))

    train, test = [demo(1000) for _ in range(2)], demo(300)
    accuracy = {}
    for window in (1, 4):
        peer = BCMLP(train, seed=5, window=window)
        peer.begin("room2")
        acts = np.array([peer.act(o) for o in test.observations])
        accuracy[window] = np.mean(acts[3:] == test.behaviors[3:])
    assert accuracy[4] > 0.95
    assert accuracy[1] < 0.7


def test_mlp_seed_reproduces_and_another_seed_differs() -> None:
    rng = np.random.default_rng(6)
    demos = [_separable(rng, 200)]
    a, b, c = (BCMLP(demos, seed=s, window=2) for s in (7, 7, 8))
    for i in range(len(a.models["room2"].coefs_)):
        np.testing.assert_array_equal(a.models["room2"].coefs_[i], b.models["room2"].coefs_[i])
    assert not np.array_equal(a.models["room2"].coefs_[0], c.models["room2"].coefs_[0])
