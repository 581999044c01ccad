"""What no peer can learn from is refused with a one-line ValueError naming the peer and the goal."""

from __future__ import annotations

import numpy as np
import pytest

from episodic_air.controller import Demonstration
from episodic_air.peers import PEERS, make_peer
from tests.peers.conftest import ramp_demonstration

NAMES = ["pfoe", "pfoe-1pct", "pfoe-advance", "pfoe-mode", "pfoe-replay", "bc-gbt", "bc-history",
         "bc-knn-memoryless", "bc-mlp-1s"]


def test_registry_names() -> None:
    from episodic_air.evaluation.controllers import CONTROLLERS

    assert PEERS.names() == NAMES
    assert CONTROLLERS.names()[-len(NAMES):] == NAMES  # evaluate can run every one closed-loop, in this order
    with pytest.raises(ValueError, match=r"unknown peer 'bc-rnn' \(known: pfoe, pfoe-1pct, .*, bc-mlp-1s\)"):
        make_peer("bc-rnn", [ramp_demonstration()], 0)
    with pytest.raises(ValueError, match=r"^bc-gbt: bad parameters \{'depth': 3\}"):
        make_peer("bc-gbt", [ramp_demonstration()], 0, params={"depth": 3})


@pytest.mark.parametrize("name", NAMES)
def test_no_demonstrations(name: str) -> None:
    with pytest.raises(ValueError, match=f"^{name}: no demonstrations to learn from") as e:
        make_peer(name, [], 0)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("name", NAMES)
def test_a_single_behavior(name: str) -> None:
    d = ramp_demonstration("room9")
    one = Demonstration("room9", d.observations, np.full(d.behaviors.shape, 4, dtype=np.int32))
    with pytest.raises(ValueError, match=f"^{name}: the demonstrations toward goal 'room9' show a single behavior "
                                         r"\(id 4\)"):
        make_peer(name, [ramp_demonstration("room2"), one], 0)


@pytest.mark.parametrize("name", NAMES)
def test_a_goal_without_demonstrations(name: str) -> None:
    peer = make_peer(name, [ramp_demonstration("room2"), ramp_demonstration("room5", seed=1)], 0)
    known = r"\(demonstrated: room2, room5\)"
    with pytest.raises(ValueError, match=rf"^{name}: no demonstrations toward goal 'room9' {known}"):
        peer.begin("room9")


@pytest.mark.parametrize("name", NAMES)
def test_empty_and_mixed_width_demonstrations(name: str) -> None:
    with pytest.raises(ValueError, match=f"^{name}: demonstration 1 toward goal 'room2' has no ticks"):
        make_peer(name, [ramp_demonstration(), Demonstration("room2", np.zeros((0, 32)), np.zeros(0, np.int32))], 0)
    narrow = Demonstration("room2", np.ones((5, 8)), np.array([0, 1, 0, 1, 0], np.int32))
    with pytest.raises(ValueError, match=f"^{name}: demonstration 1 toward goal 'room2' has 8 readings per tick, "
                                         "the sensors have 32"):
        make_peer(name, [ramp_demonstration(), narrow], 0)


@pytest.mark.parametrize("name", NAMES)
def test_per_goal_models(name: str) -> None:
    # room2 runs behaviors 3 then 7; room5 the same readings with behaviors 1 then 6
    base = ramp_demonstration("room5")
    other = Demonstration("room5", base.observations, np.where(base.behaviors == 3, 1, 6).astype(np.int32))
    peer = make_peer(name, [ramp_demonstration("room2"), other], 0)
    for goal, allowed in (("room2", {3, 7}), ("room5", {1, 6})):
        peer.begin(goal)
        assert {peer.act(o) for o in base.observations} <= allowed
        peer.end(True, base.observations[-1])


@pytest.mark.parametrize("name", NAMES)
def test_config_names_the_peer_and_its_settings(name: str) -> None:
    peer = make_peer(name, [ramp_demonstration()], 3)
    cfg = peer.config()  # type: ignore[attr-defined]
    assert cfg["peer"] == name
    expected = {"pfoe": ("redraw_prob", 0.1), "pfoe-1pct": ("redraw_prob", 0.01), "pfoe-advance": ("redraw_prob", 0.1),
                "pfoe-mode": ("vote", "mode-event"), "pfoe-replay": ("redraw_prob", 1 / 11),
                "bc-gbt": ("learning_rate", 0.1), "bc-history": ("hold_ticks", 3), "bc-knn-memoryless": ("k", 5),
                "bc-mlp-1s": ("window_ticks", 10)}[name]
    assert cfg[expected[0]] == (expected[1] if isinstance(expected[1], str) else pytest.approx(expected[1]))


def test_the_pfoe_variants_are_one_change_each() -> None:
    from dataclasses import asdict

    from episodic_air.peers.pfoe import VARIANTS

    base = asdict(VARIANTS["pfoe"])
    assert base["redraw_prob"] == 0.1  # the authors' redraw
    for name in ("pfoe-1pct", "pfoe-advance", "pfoe-mode"):
        changed = {k for k, v in asdict(VARIANTS[name]).items() if v != base[k]}
        assert len(changed) == 1, (name, changed)
    assert {k for k, v in asdict(VARIANTS["pfoe-replay"]).items() if v != base[k]} == {
        "redraw_prob", "advance_probs", "vote"}
