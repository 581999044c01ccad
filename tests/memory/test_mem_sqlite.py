"""SQLite persistence: exact round trips, refusal of bad files (unmodified), atomic appends, snapshot reads."""

from __future__ import annotations

import json
import os
import sqlite3
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from memhelpers import make_episode, sha256

from episodic_air.memory import Episode, EpisodicMemory, MemoryFileError, inspect_memory
from episodic_air.memory.sqlite_store import APPLICATION_ID, SCHEMA_VERSION, SQLiteStore

ARRAYS = ("observations", "behaviors", "rewards", "offsets", "goals", "episode_ids", "reached")


def bits(a: np.ndarray) -> bytes:
    """The exact bytes of an array (bit-for-bit comparison, -0.0 and subnormals included)."""
    return np.ascontiguousarray(a).tobytes()


def snapshot(mem: EpisodicMemory) -> dict[str, Any]:
    out: dict[str, Any] = {name: getattr(mem, name).copy() for name in ARRAYS}
    out.update(goal_names=mem.goal_names, table=mem.behaviors_table(), version=mem.version, k=len(mem))
    return out


def assert_same(a: dict[str, Any], b: dict[str, Any]) -> None:
    assert a.keys() == b.keys()
    for key in a:
        if isinstance(a[key], np.ndarray):
            assert a[key].dtype == b[key].dtype and bits(a[key]) == bits(b[key]), key
        else:
            assert a[key] == b[key], key


def dump(path: Path) -> list[str]:
    """The file's logical content, read through an independent read-only connection."""
    conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        return list(conn.iterdump())
    finally:
        conn.close()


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
            observations=[[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]], behaviors=[b1, b0, b1], rewards=[0.0, 0.5, 1.0],
            goal=[9.0, 8.0], goal_name="room 3", reached=True,
        )
        ep_id = mem.append_episode(ep)
    info = inspect_memory(path)
    assert info == {
        "path": str(path),
        "m": 2,
        "episodes": [
            {"id": ep_id, "goal_name": "room 3", "goal": [9.0, 8.0], "events": 3, "reached": True,
             "behaviors_used": [0, 1], "total_reward": 1.5}
        ],
        "behaviors": {0: '{"s": "MoveAhead"}', 1: '{"s": "Turn"}'},
    }
    json.dumps(info)


# ---------------------------------------------------------------- opening errors


def test_m_mismatch_names_file_and_both_values(tmp_path: Path) -> None:
    path = tmp_path / "m.air"
    EpisodicMemory(2, path).close()
    digest = sha256(path)
    for opener in (lambda: EpisodicMemory.open(path, 3), lambda: EpisodicMemory(3, path)):
        with pytest.raises(MemoryFileError) as info:
            opener()
        msg = str(info.value)
        assert str(path) in msg and "m = 2" in msg and "m = 3" in msg
    assert sha256(path) == digest


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "none.air"
    with pytest.raises(MemoryFileError, match="read-only"):
        EpisodicMemory.open(path, 2, readonly=True)
    with pytest.raises(MemoryFileError, match="pass m"):
        EpisodicMemory.open(path)
    with pytest.raises(MemoryFileError, match="no directory"):
        EpisodicMemory.open(tmp_path / "no" / "m.air", 2)
    assert not path.exists()


def _ours(path: Path, n_episodes: int = 30) -> None:
    with EpisodicMemory(8, path) as mem:
        mem.behavior_id("b")
        for seed in range(n_episodes):
            mem.append_episode(make_episode(8, n=20, seed=seed))


def _other_version(path: Path) -> None:
    _ours(path, 1)
    conn = sqlite3.connect(path)
    conn.execute("PRAGMA user_version = 2")
    conn.close()


def _truncated(path: Path) -> None:
    _ours(path)
    data = path.read_bytes()
    assert len(data) > 8 * 4096
    path.write_bytes(data[: len(data) // 2])


def _short_header(path: Path) -> None:
    _ours(path, 1)
    path.write_bytes(path.read_bytes()[:60])


def _random_bytes(path: Path) -> None:
    path.write_bytes(np.random.default_rng(0).bytes(10_000))


def _sqlite_magic_then_garbage(path: Path) -> None:
    path.write_bytes(b"SQLite format 3\x00" + np.random.default_rng(1).bytes(8192))


def _foreign_sqlite(path: Path) -> None:
    conn = sqlite3.connect(path)
    conn.execute("CREATE TABLE photos(id INTEGER PRIMARY KEY, jpeg BLOB)")
    conn.execute("INSERT INTO photos(jpeg) VALUES (x'ffd8')")
    conn.commit()
    conn.close()


def _our_ids_no_tables(path: Path) -> None:
    conn = sqlite3.connect(path)
    conn.execute("CREATE TABLE episodes(x)")
    conn.execute(f"PRAGMA application_id = {APPLICATION_ID}")
    conn.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
    conn.commit()
    conn.close()


def _corrupt_table_page(path: Path) -> None:
    _ours(path, 3)
    data = bytearray(path.read_bytes())
    data[4096 : 2 * 4096] = b"\xff" * 4096  # page 2: the root b-tree page of the first table (meta)
    path.write_bytes(bytes(data))


def _empty(path: Path) -> None:
    path.write_bytes(b"")


BAD_FILES: dict[str, tuple[Callable[[Path], None], str]] = {
    "other schema version": (_other_version, "schema version 2"),
    "truncated to half": (_truncated, "truncated"),
    "truncated header": (_short_header, "truncated"),
    "random bytes": (_random_bytes, "not an SQLite database"),
    "sqlite magic then garbage": (_sqlite_magic_then_garbage, "not an episodic-air memory"),
    "foreign sqlite": (_foreign_sqlite, "application_id 0x0"),
    "our ids, foreign tables": (_our_ids_no_tables, "table 'meta' missing"),
    "corrupt table page": (_corrupt_table_page, "corrupt"),
    "empty file": (_empty, "empty file"),
}


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_bad_files_are_refused_and_left_unmodified(tmp_path: Path, case: str) -> None:
    make, needle = BAD_FILES[case]
    path = tmp_path / "bad.air"
    make(path)
    digest, listing = sha256(path), sorted(os.listdir(tmp_path))
    openers: list[Callable[[], object]] = [
        lambda: EpisodicMemory.open(path),
        lambda: EpisodicMemory.open(path, 8),
        lambda: EpisodicMemory.open(path, readonly=True),
        lambda: EpisodicMemory(8, path),
        lambda: inspect_memory(path),
    ]
    for opener in openers:
        with pytest.raises(MemoryFileError) as info:
            opener()
        msg = str(info.value)
        assert msg.startswith(f"{path}: ") and needle in msg and "\n" not in msg, msg
        assert isinstance(info.value, ValueError)
    assert sha256(path) == digest
    if case != "corrupt table page":  # only that one passes the header checks and is opened read-only
        assert sorted(os.listdir(tmp_path)) == listing  # no -wal / -shm side files either


def test_directory_is_refused(tmp_path: Path) -> None:
    with pytest.raises(MemoryFileError, match="directory"):
        EpisodicMemory.open(tmp_path, 2)


# ---------------------------------------------------------------- atomicity


def test_readonly_memory_never_writes(tmp_path: Path) -> None:
    path = tmp_path / "m.air"
    with EpisodicMemory(4, path) as mem:
        mem.behavior_id("known")
        mem.append_episode(make_episode(4, seed=0))
    digest, content = sha256(path), dump(path)
    with EpisodicMemory.open(path, readonly=True) as ro:
        before = snapshot(ro)
        with pytest.raises(MemoryFileError, match="read-only") as info:
            ro.append_episode(make_episode(4, seed=1))
        assert str(path) in str(info.value)
        assert ro.behavior_id("known") == 0
        with pytest.raises(MemoryFileError, match="read-only"):
            ro.behavior_id("new")
        assert_same(before, snapshot(ro))
        assert ro.readonly
    assert sha256(path) == digest and dump(path) == content


@pytest.mark.parametrize("error", [sqlite3.OperationalError("database or disk is full"), RuntimeError("crash")])
def test_failure_mid_write_changes_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, error: Exception) -> None:
    path = tmp_path / "m.air"
    mem = EpisodicMemory(3, path)
    kept = make_episode(3, seed=0)
    mem.append_episode(kept)
    mem._store.conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")  # type: ignore[union-attr]
    digest, content, before = sha256(path), dump(path), snapshot(mem)
    real_insert = SQLiteStore._insert_row

    def insert_then_fail(conn: sqlite3.Connection, row: tuple[Any, ...]) -> int:
        real_insert(conn, row)  # the row is really written inside the open transaction ...
        assert conn.in_transaction
        raise error  # ... then the "disk" fails before COMMIT

    monkeypatch.setattr(SQLiteStore, "_insert_row", staticmethod(insert_then_fail))
    expected = MemoryFileError if isinstance(error, sqlite3.Error) else RuntimeError
    with pytest.raises(expected) as info:
        mem.append_episode(make_episode(3, seed=1))
    if expected is MemoryFileError:
        assert str(path) in str(info.value) and "disk is full" in str(info.value)
    assert_same(before, snapshot(mem))
    mem._store.conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")  # type: ignore[union-attr]
    assert sha256(path) == digest and dump(path) == content

    monkeypatch.undo()  # still usable: the next append works and persists
    later = make_episode(3, seed=2)
    mem.append_episode(later)
    mem.close()
    with EpisodicMemory.open(path) as again:
        assert list(again) == [kept, later]


# ---------------------------------------------------------------- concurrent readers


def test_reader_during_an_open_write_sees_the_old_snapshot(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "m.air"
    writer = EpisodicMemory(3, path)
    writer.append_episode(make_episode(3, seed=0))
    early_reader = EpisodicMemory.open(path, readonly=True)
    seen: list[int] = []
    real_insert = SQLiteStore._insert_row

    def insert_then_read(conn: sqlite3.Connection, row: tuple[Any, ...]) -> int:
        ep_id = real_insert(conn, row)
        with EpisodicMemory.open(path, readonly=True) as mid:  # the row is written, not committed
            seen.append(len(mid))
            assert mid.n_events == int(mid.offsets[-1])
        return ep_id

    monkeypatch.setattr(SQLiteStore, "_insert_row", staticmethod(insert_then_read))
    writer.append_episode(make_episode(3, seed=1))
    assert seen == [1]
    with EpisodicMemory.open(path, readonly=True) as late:
        assert len(late) == 2
    assert len(early_reader) == 1
    assert early_reader.refresh() == 1 and len(early_reader) == 2
    assert early_reader.episode(1) == make_episode(3, seed=1)
    assert early_reader.refresh() == 0
    early_reader.close()
    writer.close()


def test_readers_in_parallel_with_a_writer_never_see_partial_episodes(tmp_path: Path) -> None:
    path = tmp_path / "m.air"
    total = 40
    expected = [make_episode(4, n=5 + i % 7, seed=i) for i in range(total)]
    EpisodicMemory(4, path).close()
    errors: list[BaseException] = []

    def write() -> None:
        try:
            with EpisodicMemory.open(path) as mem:
                for ep in expected:
                    mem.append_episode(ep)
        except BaseException as exc:  # pragma: no cover - reported below
            errors.append(exc)

    thread = threading.Thread(target=write)
    thread.start()
    counts: list[int] = []
    while thread.is_alive() or not counts:
        with EpisodicMemory.open(path, readonly=True) as ro:
            k = len(ro)
            counts.append(k)
            assert ro.n_events == sum(len(e) for e in expected[:k])
            for i in (0, k - 1) if k else ():
                assert ro.episode(i) == expected[i]
    thread.join()
    assert not errors
    assert counts == sorted(counts)
    with EpisodicMemory.open(path, readonly=True) as ro:
        assert list(ro) == expected


def _wal_only_file(path: Path, app_id: int) -> sqlite3.Connection:
    """A file whose header pages live only in its -wal (a writer that has not checkpointed yet)."""
    from episodic_air.memory.sqlite_store import _SCHEMA, FORMAT_NAME

    conn = sqlite3.connect(path, isolation_level=None)
    conn.execute("PRAGMA journal_mode = WAL")
    conn.execute("PRAGMA wal_autocheckpoint = 0")
    conn.executescript(_SCHEMA)
    conn.executemany("INSERT INTO meta VALUES (?, ?)", [("format", FORMAT_NAME), ("m", "2")])
    conn.execute(f"PRAGMA application_id = {app_id}")
    conn.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
    return conn


def test_header_only_in_the_wal_is_read_through_sqlite(tmp_path: Path) -> None:
    path = tmp_path / "m.air"
    conn = _wal_only_file(path, APPLICATION_ID)
    try:
        assert int.from_bytes(path.read_bytes()[68:72], "big") == 0  # the main file's header is stale
        with EpisodicMemory.open(path, readonly=True) as ro:
            assert ro.m == 2 and len(ro) == 0
    finally:
        conn.close()


def test_foreign_file_with_a_live_wal_is_refused_unmodified(tmp_path: Path) -> None:
    path = tmp_path / "m.air"
    conn = _wal_only_file(path, 0x12345678)
    try:
        digest = sha256(path)
        with pytest.raises(MemoryFileError, match="application_id 0x12345678"):
            EpisodicMemory.open(path)
        assert sha256(path) == digest
    finally:
        conn.close()


def test_second_writer_must_refresh_before_appending(tmp_path: Path) -> None:
    path = tmp_path / "m.air"
    a = EpisodicMemory(2, path)
    b = EpisodicMemory.open(path)
    a.append_episode(make_episode(2, seed=0))
    before = snapshot(b)
    with pytest.raises(MemoryFileError, match="refresh"):
        b.append_episode(make_episode(2, seed=1))
    assert_same(before, snapshot(b))
    assert b.refresh() == 1
    b.append_episode(make_episode(2, seed=1))
    a.close()
    b.close()
    with EpisodicMemory.open(path, readonly=True) as ro:
        assert list(ro) == [make_episode(2, seed=0), make_episode(2, seed=1)]
