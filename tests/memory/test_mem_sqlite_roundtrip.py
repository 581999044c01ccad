"""SQLite persistence: exact round trips, stable ids and registry, the file header, inspect_memory."""

from __future__ import annotations

import json
import sqlite3
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from memhelpers import assert_same, make_episode, snapshot

from episodic_air.memory import Episode, EpisodicMemory, MemoryFormatError, inspect_memory
from episodic_air.memory.origin import recorded_by
from episodic_air.memory.sqlite_store import APPLICATION_ID, SCHEMA_VERSION

# ---------------------------------------------------------------- round trip

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@st.composite
def episodes(draw: st.DrawFn, m: int) -> Episode:
    n = draw(st.integers(1, 6))
    return Episode(
        observations=draw(hnp.arrays(np.float64, (n, m), elements=finite)),
        behaviors=draw(hnp.arrays(np.int32, n, elements=st.integers(0, 2**31 - 1))),
        rewards=draw(hnp.arrays(np.float64, n, elements=finite)),
        goal=draw(hnp.arrays(np.float64, m, elements=finite)),
        goal_name=draw(st.text(max_size=8)),
        reached=draw(st.booleans()),
        # with and without times, mixed in one file; equal ticks allowed, up to int64's largest
        ticks=draw(st.none() | st.lists(st.integers(0, 2**63 - 1), min_size=n, max_size=n).map(sorted)),
    )


@st.composite
def memories(draw: st.DrawFn) -> tuple[int, list[Episode], list[str]]:
    m = draw(st.integers(1, 4))
    eps = draw(st.lists(episodes(m), min_size=0, max_size=4))
    specs = draw(st.lists(st.text(max_size=12), max_size=4, unique=True))
    return m, eps, specs


@settings(max_examples=25, deadline=None)
@given(memories())
def test_round_trip_is_bit_exact(case: tuple[int, list[Episode], list[str]]) -> None:
    m, eps, specs = case
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "m.air"
        with EpisodicMemory.open(path, m) as mem:
            ids = [mem.behavior_id(s) for s in specs]
            for ep in eps:
                mem.append_episode(ep)
            before = snapshot(mem)
        assert ids == list(range(len(specs)))
        for readonly in (False, True):
            with EpisodicMemory.open(path, readonly=readonly) as again:
                after = snapshot(again)
                assert again.m == m
                assert [again.episode(i) for i in range(len(again))] == eps
                assert [again.behavior_id(s) for s in specs] == ids  # stable across reopen
            before["version"] = after["version"]  # the version counts appends of this object only
            assert_same(before, after)


def test_ids_and_registry_continue_after_reopen(tmp_path: Path) -> None:
    path = tmp_path / "m.air"
    with EpisodicMemory(3, path) as mem:
        first = mem.append_episode(make_episode(3, seed=0))
        assert mem.behavior_id("a") == 0
    with EpisodicMemory.open(path, 3) as mem:
        assert mem.behavior_id("b") == 1 and mem.behavior_id("a") == 0
        second = mem.append_episode(make_episode(3, seed=1))
    assert second > first
    with EpisodicMemory.open(path) as mem:
        np.testing.assert_array_equal(mem.episode_ids, [first, second])
        assert mem.behaviors_table() == {0: "a", 1: "b"}


def test_file_header_marks_our_format(tmp_path: Path) -> None:
    path = tmp_path / "m.air"
    EpisodicMemory(2, path).close()
    conn = sqlite3.connect(path)
    try:
        assert conn.execute("PRAGMA application_id").fetchone()[0] == APPLICATION_ID
        assert conn.execute("PRAGMA user_version").fetchone()[0] == SCHEMA_VERSION
        assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        assert dict(conn.execute("SELECT key, value FROM meta"))["m"] == "2"
    finally:
        conn.close()


def test_inspect_memory(tmp_path: Path) -> None:
    path = tmp_path / "m.air"
    with EpisodicMemory(2, path) as mem:
        b0, b1 = mem.behavior_id('{"s": "MoveAhead"}'), mem.behavior_id('{"s": "Turn"}')
        ep = Episode(
            observations=[[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]],
            behaviors=[b1, b0, b1],
            rewards=[0.0, 0.5, 1.0],
            goal=[9.0, 8.0],
            goal_name="room 3",
            reached=True,
            ticks=[0, 4, 9],
        )
        with recorded_by("demo --seed 7"), mem.provenance("demonstration", 7):
            ep_id = mem.append_episode(ep)
        untimed = mem.append_episode(Episode(observations=[[1.0, 1.0]], behaviors=[b0], rewards=[0.0],
                                             goal=[9.0, 8.0]))
    info = inspect_memory(path)
    assert info == {
        "path": str(path),
        "m": 2,
        "episodes": [
            {
                "id": ep_id,
                "kind": "demonstration",
                "seed": 7,
                "origin": "demo --seed 7, demonstration 1",
                "goal_name": "room 3",
                "goal": [9.0, 8.0],
                "events": 3,
                "reached": True,
                "behaviors_used": [0, 1],
                "total_reward": 1.5,
                "last_tick": 9,
            },
            {
                "id": untimed,
                "kind": None,  # appended outside a provenance block: unknown
                "seed": None,
                "origin": None,
                "goal_name": "",
                "goal": [9.0, 8.0],
                "events": 1,
                "reached": False,
                "behaviors_used": [0],
                "total_reward": 0.0,
                "last_tick": None,
            },
        ],
        "behaviors": {0: '{"s": "MoveAhead"}', 1: '{"s": "Turn"}'},
    }
    json.dumps(info)
    with EpisodicMemory.open(path) as mem, pytest.raises(MemoryFormatError, match="provenance kind"):
        with mem.provenance("dreamt"):
            pass
