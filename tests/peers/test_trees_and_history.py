"""The tree peers: compiled trees against scikit-learn's predict, bc-history's inputs by hand, its hold,
any sensor count, and the tuning grid's winner against a direct recount."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.ensemble import HistGradientBoostingClassifier

from episodic_air.controller import Demonstration
from episodic_air.peers import make_peer
from episodic_air.peers.bc_gbt import BCGBT
from episodic_air.peers.bc_history import BCHistory, history_features, lags_for
from episodic_air.peers.common import Sensors, scale_readings
from episodic_air.peers.trees import CompiledTrees, fit_trees
from episodic_air.peers.tuning import GRIDS, leave_one_out_score, tune


@pytest.mark.parametrize("classes", [2, 4])
def test_compiled_trees_predict_as_sklearn(classes: int) -> None:
    rng = np.random.default_rng(classes)
    x = rng.random((1500, 12))
    y = (x[:, 0] * classes).astype(int) + 10 * (x[:, 1] > 0.7)  # labels need not be 0..k-1
    model = HistGradientBoostingClassifier(max_iter=60, early_stopping=False, random_state=0).fit(x, y)
    trees = CompiledTrees.of(model)
    probe = rng.random((300, 12))
    probe[:5, 3] = np.nan  # a missing reading goes where scikit-learn sends it
    np.testing.assert_array_equal([trees.predict(z) for z in probe], model.predict(probe))
    np.testing.assert_allclose(np.array([trees.raw(z) for z in probe]).reshape(300, -1),
                               model._raw_predict(probe), rtol=1e-10, atol=1e-10)


def test_a_fit_is_made_once_per_data_and_settings_and_equals_a_fresh_one() -> None:
    rng = np.random.default_rng(5)
    x = rng.random((600, 6))
    y = (x[:, 0] * 3).astype(int)
    first = fit_trees(x, y, 0.1, 15, 0)
    assert fit_trees(x.copy(), y.copy(), 0.1, 15, 0) is first  # the same data again: the same fit, not refitted
    fresh = HistGradientBoostingClassifier(learning_rate=0.1, max_leaf_nodes=15, max_iter=200, early_stopping=False,
                                           random_state=0).fit(x, y)
    probe = rng.random((200, 6))
    np.testing.assert_array_equal([first.predict(z) for z in probe], fresh.predict(probe))
    other = fit_trees(x, y, 0.2, 15, 0)  # another setting, and other labels, are other fits
    assert other is not first and fit_trees(x, 2 - y, 0.1, 15, 0) is not first
    assert [other.predict(z) for z in probe] != [first.predict(z) for z in probe] or not np.array_equal(
        other.value, first.value)


def _wall(rng: np.random.Generator, t: int, m: int = 24) -> Demonstration:
    """A 24-range robot, 8 m full scale: the behavior is the nearest of the first 3 ranges' band."""
    obs = rng.uniform(0.2, 8.0, (t, m))
    b = np.digitize(obs[:, :3].min(axis=1), [1.0, 2.5]).astype(np.int32) + 20
    return Demonstration("lap", obs, b)


def test_bc_gbt_is_memoryless_trees_on_scaled_readings() -> None:
    rng = np.random.default_rng(1)
    sensors = Sensors.of(24, [8.0])
    demos = [_wall(rng, 400) for _ in range(2)]
    peer = BCGBT(demos, 0, sensors=sensors)
    x = scale_readings(np.concatenate([d.observations for d in demos]), sensors)
    ref = HistGradientBoostingClassifier(max_iter=200, early_stopping=False, random_state=0).fit(
        x, np.concatenate([d.behaviors for d in demos]))
    probe = _wall(rng, 200)
    peer.begin("lap")
    got = [peer.act(o) for o in probe.observations]
    np.testing.assert_array_equal(got, ref.predict(scale_readings(probe.observations, sensors)))
    assert np.mean(np.array(got) == probe.behaviors) > 0.9
    with pytest.raises(ValueError, match="has 24 readings per tick, the sensors have 32"):
        BCGBT(demos, 0)  # the Pioneer's 32 readings are nobody's default here


def test_history_features_by_hand() -> None:
    scaled = np.arange(12.0).reshape(6, 2)  # ticks 0..5, two readings
    np.testing.assert_array_equal(lags_for(4), [0, 1, 2, 3, 4])
    np.testing.assert_array_equal(lags_for(2), [0, 1, 2])  # rounded lags that coincide appear once
    got = history_features(scaled, np.array([0, 2]))
    want = np.array([[0, 1, 0, 1, 0], [2, 3, 0, 1, 1], [4, 5, 0, 1, 2], [6, 7, 2, 3, 3], [8, 9, 4, 5, 4],
                     [10, 11, 6, 7, 5]], dtype=float)
    np.testing.assert_array_equal(got, want)


def _lagged(rng: np.random.Generator, t: int) -> Demonstration:
    """The behavior is whether the reading 20 ticks ago was near: no single reading says it."""
    near = np.repeat(rng.random(t // 10 + 1) < 0.5, 10)[:t]
    obs = np.where(near, 1.0, 4.0)[:, None] * np.ones((t, 4)) + rng.normal(0, 0.05, (t, 4))
    lagged = np.concatenate([np.zeros(20, bool), near[:-20]])
    return Demonstration("g", obs, np.where(lagged, 2, 5).astype(np.int32))


def test_bc_history_sees_seconds_back_where_memoryless_trees_cannot() -> None:
    rng = np.random.default_rng(2)
    sensors = Sensors.of(4, [5.0])
    train, probe = [_lagged(rng, 1500) for _ in range(2)], _lagged(rng, 600)
    acc = {}
    for name, params in (("bc-gbt", {}), ("bc-history", {"window": 20, "hold": 1, "previous": False})):
        peer = make_peer(name, train, 0, sensors, params)
        peer.begin("g")
        acc[name] = float(np.mean(np.array([peer.act(o) for o in probe.observations])[20:] == probe.behaviors[20:]))
    assert acc["bc-history"] > 0.95 and acc["bc-gbt"] < 0.7


def test_bc_history_holds_a_new_choice_for_hold_ticks() -> None:
    rng = np.random.default_rng(3)
    sensors = Sensors.of(4, [5.0])
    train = [_lagged(rng, 800)]
    flips = rng.uniform(0.2, 4.8, (300, 4))  # readings that make the trees change their mind often
    runs = {}
    for hold in (1, 6):
        peer = BCHistory(train, 0, window=0, hold=hold, previous=False, sensors=sensors)
        peer.begin("g")
        runs[hold] = np.array([peer.act(o) for o in flips])
    free = runs[1]
    assert np.sum(free[1:] != free[:-1]) > 10
    held = runs[6]
    switches = np.flatnonzero(held[1:] != held[:-1]) + 1
    assert switches.size > 0 and np.all(np.diff(switches) >= 6)  # each choice runs at least 6 ticks
    assert switches.size < np.sum(free[1:] != free[:-1])


def test_tuning_scores_each_point_by_leave_one_out_and_picks_the_best() -> None:
    rng = np.random.default_rng(4)
    sensors = Sensors.of(24, [8.0])
    demos = [_wall(rng, 150) for _ in range(3)]
    rec = tune("bc-knn-memoryless", demos, 0, sensors)
    assert [r["params"] for r in rec["grid"]] == GRIDS["bc-knn-memoryless"] and rec["folds"] == 3
    for row in rec["grid"]:
        # a direct recount: train on two, replay the third
        c = n = 0
        for i in range(3):
            peer = make_peer("bc-knn-memoryless", [d for j, d in enumerate(demos) if j != i], 0, sensors, row["params"])
            peer.begin("lap")
            c += sum(peer.act(o) == b for o, b in zip(demos[i].observations, demos[i].behaviors, strict=True))
            n += demos[i].behaviors.shape[0]
        assert (row["correct"], row["ticks"]) == (c, n) == leave_one_out_score("bc-knn-memoryless", demos,
                                                                                row["params"], 0, sensors)
    best = max(r["accuracy"] for r in rec["grid"])
    assert rec["winner"] == next(r["params"] for r in rec["grid"] if r["accuracy"] == best)


def test_evaluate_drives_each_peer_with_its_winner_on_the_tuning_seeds() -> None:
    import json
    from pathlib import Path

    from episodic_air.peers import PEERS
    from episodic_air.peers.tuning import TUNED

    record = json.loads((Path(__file__).resolve().parents[2] / "docs/peers/tuning.json").read_text())
    assert record["tuning_seeds"] == [9000, 9001]  # never evaluate's (3000-3019, 4000-4019)
    assert set(record["peers"]) == set(PEERS.names())
    for name, rec in record["peers"].items():
        assert [r["params"] for r in rec["grid"]] == GRIDS[name]
        best = max(r["accuracy"] for r in rec["grid"])
        assert rec["winner"] == next(r["params"] for r in rec["grid"] if r["accuracy"] == best)
        assert TUNED[name] == rec["winner"]
