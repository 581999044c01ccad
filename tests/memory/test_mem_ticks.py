"""Event times (Episode.ticks) in the SQLite file: schema version 2, and version-1 files read and upgraded."""

from __future__ import annotations

import sqlite3
import time
from pathlib import Path

import numpy as np
import pytest
from memhelpers import dump, make_episode, sha256

from episodic_air.memory import Episode, EpisodicMemory, MemoryFileError, inspect_memory
from episodic_air.memory.file_format import APPLICATION_ID, FORMAT_NAME, SCHEMA_V1, SCHEMA_VERSION, UPGRADES
from episodic_air.memory.sqlite_store import _upgrade

M = 3
V1_COLUMNS = "id, goal, goal_name, reached, n_events, m, observations, behaviors, rewards, created"


def _v1_episodes() -> list[Episode]:
    rng = np.random.default_rng(4)
    return [
        Episode(observations=rng.normal(size=(n, M)), behaviors=rng.integers(0, 5, n), rewards=rng.normal(size=n),
                goal=rng.uniform(0, 5, M), goal_name=f"room{n}", reached=bool(n % 2))
        for n in (1, 4, 7)
    ]


def _write_v1(path: Path, episodes: list[Episode]) -> None:
    """A schema-version-1 file as the code before event times wrote it: by hand, with SCHEMA_V1."""
    conn = sqlite3.connect(path, isolation_level=None)
    conn.execute("PRAGMA journal_mode = WAL")
    conn.executescript(SCHEMA_V1)
    conn.executemany("INSERT INTO meta VALUES (?, ?)", [("format", FORMAT_NAME), ("m", str(M)),
                                                        ("schema_version", "1")])
    conn.execute("INSERT INTO behaviors VALUES (0, 'forward')")
    for e in episodes:
        conn.execute(
            f"INSERT INTO episodes({V1_COLUMNS}) VALUES (NULL, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            (e.goal.astype("<f8").tobytes(), e.goal_name, int(e.reached), len(e), M,
             e.observations.astype("<f8").tobytes(), e.behaviors.astype("<i4").tobytes(),
             e.rewards.astype("<f8").tobytes(), time.time()),
        )
    conn.execute(f"PRAGMA application_id = {APPLICATION_ID}")
    conn.execute("PRAGMA user_version = 1")
    conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    conn.close()


def _pragma(path: Path, name: str) -> object:
    conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        return conn.execute(f"PRAGMA {name}").fetchall()
    finally:
        conn.close()


def _v1_rows(path: Path) -> list[tuple[object, ...]]:
    conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        return conn.execute(f"SELECT {V1_COLUMNS} FROM episodes ORDER BY id").fetchall()
    finally:
        conn.close()


def test_a_version_1_file_opens_read_only_with_ticks_unknown_and_unchanged(tmp_path: Path) -> None:
    path = tmp_path / "v1.air"
    want = _v1_episodes()
    _write_v1(path, want)
    digest, content = sha256(path), dump(path)
    with EpisodicMemory.open(path, readonly=True) as ro:
        assert list(ro) == want and all(e.ticks is None for e in ro)
        np.testing.assert_array_equal(ro.ticks, np.full(12, -1))
        assert ro.ticks.dtype == np.int64 and len(ro.ticks) == len(ro.behaviors)
        assert ro.behaviors_table() == {0: "forward"}
    assert [e["last_tick"] for e in inspect_memory(path)["episodes"]] == [None, None, None]
    assert sha256(path) == digest and dump(path) == content
    assert _pragma(path, "user_version") == [(1,)]


def test_a_version_1_file_is_upgraded_in_place_by_a_read_write_open(tmp_path: Path) -> None:
    path, fresh = tmp_path / "v1.air", tmp_path / "new.air"
    want = _v1_episodes()
    _write_v1(path, want)
    rows = _v1_rows(path)
    with EpisodicMemory.open(path) as mem:
        assert list(mem) == want and all(e.ticks is None for e in mem)
        assert mem.behaviors_table() == {0: "forward"}
        timed = make_episode(M, n=5, seed=9, timed=True)
        mem.append_episode(timed)
    assert _v1_rows(path)[:3] == rows  # every existing value as it was, bit for bit
    assert _pragma(path, "user_version") == [(SCHEMA_VERSION,)]
    EpisodicMemory(M, fresh).close()
    assert _pragma(path, "table_info(episodes)") == _pragma(fresh, "table_info(episodes)")  # as a new file
    conn = sqlite3.connect(path)
    try:
        assert dict(conn.execute("SELECT key, value FROM meta"))["schema_version"] == str(SCHEMA_VERSION)
        assert conn.execute("SELECT COUNT(*) FROM episodes WHERE ticks IS NULL").fetchone() == (3,)
    finally:
        conn.close()
    for readonly in (True, False):  # the upgraded file opens again, both ways, nothing lost
        with EpisodicMemory.open(path, readonly=readonly) as again:
            assert list(again) == [*want, timed]
            np.testing.assert_array_equal(again.ticks, np.r_[np.full(12, -1), timed.ticks])
    assert timed.ticks is not None and inspect_memory(path)["episodes"][-1]["last_tick"] == int(timed.ticks[-1])


def test_a_failed_upgrade_changes_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "v1.air"
    want = _v1_episodes()
    _write_v1(path, want)
    content = dump(path)
    # the column is added, then the next statement fails: the transaction must take both back
    monkeypatch.setitem(UPGRADES, 1, (*UPGRADES[1], "SELECT no_such_column FROM episodes"))
    with pytest.raises(MemoryFileError) as info:
        EpisodicMemory.open(path)
    msg = str(info.value)
    assert msg.startswith(f"{path}: cannot upgrade the memory from schema version 1 to {SCHEMA_VERSION}")
    assert "no_such_column" in msg and "\n" not in msg
    assert dump(path) == content and _pragma(path, "user_version") == [(1,)]
    monkeypatch.undo()
    with EpisodicMemory.open(path) as mem:  # the real upgrade still works afterwards
        assert list(mem) == want
    assert _pragma(path, "user_version") == [(SCHEMA_VERSION,)]


def test_upgrading_an_upgraded_file_does_nothing(tmp_path: Path) -> None:
    path = tmp_path / "v1.air"
    _write_v1(path, _v1_episodes())
    EpisodicMemory.open(path).close()
    content = dump(path)
    conn = sqlite3.connect(path, isolation_level=None)
    try:  # what a second process that saw version 1 before the first upgraded would do
        _upgrade(path, conn, 1)
    finally:
        conn.close()
    assert dump(path) == content


def test_a_reader_of_a_version_1_file_sees_ticks_written_after_another_connection_upgraded_it(
    tmp_path: Path,
) -> None:
    path = tmp_path / "v1.air"
    want = _v1_episodes()
    _write_v1(path, want)
    with EpisodicMemory.open(path, readonly=True) as ro:
        timed = make_episode(M, n=6, seed=2, timed=True)
        with EpisodicMemory.open(path) as rw:
            rw.append_episode(timed)
        assert ro.refresh() == 1
        assert list(ro) == [*want, timed] and ro.episode(-1).ticks is not None


def _tamper(path: Path, sql: str, *args: object) -> None:
    conn = sqlite3.connect(path)
    conn.execute(sql, args)
    conn.commit()
    conn.close()


@pytest.mark.parametrize(
    ("blob", "needle"),
    [
        (np.array([0, 1], "<i8").tobytes(), "blob sizes"),  # 2 ticks for 3 events
        (np.array([0, 5, 4], "<i8").tobytes(), "ticks: expected non-decreasing ticks, got 4 after 5 at index 2"),
        (np.array([-3, 0, 1], "<i8").tobytes(), "ticks: expected ticks >= 0, got -3 at index 0"),
        ("text", "blob sizes"),
    ],
)
def test_a_corrupt_ticks_blob_is_refused_by_name(tmp_path: Path, blob: object, needle: str) -> None:
    path = tmp_path / "m.air"
    with EpisodicMemory(M, path) as mem:
        ep_id = mem.append_episode(make_episode(M, n=3, seed=0, timed=True))
    _tamper(path, "UPDATE episodes SET ticks = ? WHERE id = ?", blob, ep_id)
    digest = sha256(path)
    for readonly in (True, False):
        with pytest.raises(MemoryFileError) as info:
            EpisodicMemory.open(path, readonly=readonly)
        msg = str(info.value)
        assert msg.startswith(f"{path}: corrupt memory file (episode id {ep_id}") and needle in msg, msg
    assert sha256(path) == digest


def _v1_header_v2_tables(path: Path) -> None:
    EpisodicMemory(M, path).close()
    _tamper(path, "PRAGMA user_version = 1")


def _v2_header_v1_tables(path: Path) -> None:
    _write_v1(path, _v1_episodes())
    _tamper(path, f"PRAGMA user_version = {SCHEMA_VERSION}")


@pytest.mark.parametrize("make", [_v1_header_v2_tables, _v2_header_v1_tables])
def test_tables_must_be_those_of_the_header_version(tmp_path: Path, make: object) -> None:
    path = tmp_path / "m.air"
    make(path)  # type: ignore[operator]
    digest = sha256(path)
    for readonly in (True, False):
        with pytest.raises(MemoryFileError, match="table 'episodes' has columns"):
            EpisodicMemory.open(path, readonly=readonly)
    assert sha256(path) == digest
