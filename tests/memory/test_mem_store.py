"""EpisodicMemory's columnar arrays against the naive concatenation of the appended episodes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from memhelpers import make_episode, random_episode

from episodic_air.memory import Episode, EpisodicMemory, MemoryFileError, MemoryFormatError


def naive(episodes: list[Episode]) -> dict[str, np.ndarray]:
    """The reference: plain concatenation of the episodes' own arrays."""
    lengths = [len(e) for e in episodes]
    return {
        "observations": np.concatenate([e.observations for e in episodes]),
        "behaviors": np.concatenate([e.behaviors for e in episodes]),
        "rewards": np.concatenate([e.rewards for e in episodes]),
        "ticks": np.concatenate([np.full(len(e), -1, np.int64) if e.ticks is None else e.ticks for e in episodes]),
        "offsets": np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64),
        "goals": np.stack([e.goal for e in episodes]),
        "reached": np.array([e.reached for e in episodes]),
    }


def assert_matches(mem: EpisodicMemory, episodes: list[Episode]) -> None:
    ref = naive(episodes)
    for name, want in ref.items():
        got = getattr(mem, name)
        assert got.dtype == want.dtype or name == "offsets", name
        np.testing.assert_array_equal(got, want, err_msg=name)
    assert mem.offsets.dtype == np.int64 and mem.behaviors.dtype == np.int32
    assert mem.observations.flags.c_contiguous
    assert mem.goal_names == [e.goal_name for e in episodes]
    assert len(mem) == len(episodes) and mem.n_events == int(ref["offsets"][-1])
    for i, ep in enumerate(episodes):
        assert mem.episode(i) == ep
        sl = mem.episode_slice(i)
        np.testing.assert_array_equal(mem.observations[sl], ep.observations)


@pytest.mark.parametrize("backed", [False, True])
def test_columnar_arrays_equal_naive_concatenation(tmp_path: Path, backed: bool) -> None:
    rng = np.random.default_rng(7)
    m = 5
    mem = EpisodicMemory(m, tmp_path / "m.air" if backed else None)
    appended: list[Episode] = []
    ids = []
    for j in range(40):  # crosses several capacity doublings of both event and episode buffers
        ep = random_episode(rng, m, n=int(rng.integers(1, 30)), timed=j % 3 != 0)  # with and without times
        ids.append(mem.append_episode(ep))
        appended.append(ep)
    assert_matches(mem, appended)
    np.testing.assert_array_equal(mem.episode_ids, ids)
    assert ids == sorted(ids) and len(set(ids)) == len(ids)
    assert list(mem) == appended
    assert mem.episode(-1) == appended[-1]
    assert [mem.episode(i).ticks is None for i in range(len(mem))] == [j % 3 == 0 for j in range(40)]
    mem.close()
    if backed:  # the same after a reopen from the file
        with EpisodicMemory.open(tmp_path / "m.air", readonly=True) as again:
            assert_matches(again, appended)


def test_empty_memory_has_well_shaped_arrays() -> None:
    mem = EpisodicMemory(3)
    assert mem.observations.shape == (0, 3) and mem.goals.shape == (0, 3) and mem.ticks.shape == (0,)
    np.testing.assert_array_equal(mem.offsets, [0])
    assert len(mem) == 0 and mem.n_events == 0 and mem.version == 0 and mem.goal_names == []
    with pytest.raises(IndexError):
        mem.episode(0)


def test_views_are_readonly_and_old_views_are_snapshots() -> None:
    mem = EpisodicMemory(2)
    mem.append_episode(make_episode(2, n=3, seed=1))
    old_obs, old_off, old_version = mem.observations, mem.offsets, mem.version
    before = old_obs.copy()
    for name in ("observations", "behaviors", "rewards", "ticks", "offsets", "goals", "episode_ids", "reached"):
        arr = getattr(mem, name)
        assert not arr.flags.writeable, name
        with pytest.raises(ValueError):
            arr.flags.writeable = True
    for seed in range(2, 60):  # grow past the initial capacities
        mem.append_episode(make_episode(2, n=5, seed=seed))
    np.testing.assert_array_equal(old_obs, before)
    np.testing.assert_array_equal(old_off, [0, 3])
    assert mem.version == old_version + 58


def test_append_validates_before_changing_anything() -> None:
    mem = EpisodicMemory(3)
    mem.append_episode(make_episode(3, seed=0))
    version, n = mem.version, mem.n_events
    with pytest.raises(MemoryFormatError, match="m = 3.*m = 4"):
        mem.append_episode(make_episode(4, seed=1))
    with pytest.raises(MemoryFormatError, match="expected an Episode"):
        mem.append_episode("episode")  # type: ignore[arg-type]
    assert (mem.version, mem.n_events, len(mem)) == (version, n, 1)


def test_unregistered_behavior_ids_are_accepted() -> None:
    mem = EpisodicMemory(1)
    ep = Episode(observations=[[0.0], [1.0]], behaviors=[0, 2**31 - 1], rewards=[0.0, 0.0], goal=[1.0])
    mem.append_episode(ep)
    np.testing.assert_array_equal(mem.behaviors, [0, 2**31 - 1])
    assert mem.behaviors_table() == {}


def test_behavior_registry_interns_in_order() -> None:
    mem = EpisodicMemory(2)
    specs = ['[{"schema": "MoveAhead"}]', '[{"schema": "EnterOpening", "side": "left"}]', "[]"]
    assert [mem.behavior_id(s) for s in specs] == [0, 1, 2]
    assert [mem.behavior_id(s) for s in reversed(specs)] == [2, 1, 0]
    assert mem.behaviors_table() == dict(enumerate(specs))
    assert mem.behavior_spec(1) == specs[1]
    with pytest.raises(KeyError):
        mem.behavior_spec(3)
    with pytest.raises(MemoryFormatError, match="str"):
        mem.behavior_id(3)  # type: ignore[arg-type]


@pytest.mark.parametrize("m", [0, -1, 2.0, True])
def test_bad_m(m: object) -> None:
    with pytest.raises(MemoryFormatError, match="EpisodicMemory.m"):
        EpisodicMemory(m)  # type: ignore[arg-type]


def test_closed_memory_rejects_appends_but_stays_readable(tmp_path: Path) -> None:
    with EpisodicMemory(2, tmp_path / "c.air") as mem:
        mem.append_episode(make_episode(2, seed=3))
    assert len(mem) == 1 and mem.episode(0) == make_episode(2, seed=3)
    with pytest.raises(MemoryFileError, match="closed"):
        mem.append_episode(make_episode(2, seed=4))
    mem.close()  # idempotent
