"""Atomic appends (read-only, failures mid-write, writers that read late) and snapshot-consistent concurrent readers."""

from __future__ import annotations

import sqlite3
import threading
from pathlib import Path
from typing import Any

import pytest
from memhelpers import assert_same, dump, make_episode, sha256, snapshot

from episodic_air.memory import EpisodicMemory, MemoryFileError
from episodic_air.memory.sqlite_store import SQLiteStore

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


def test_a_second_writer_reads_the_others_episodes_first_and_appends_after_them(tmp_path: Path) -> None:
    path = tmp_path / "m.air"
    a = EpisodicMemory(2, path)
    b = EpisodicMemory.open(path)
    a.append_episode(make_episode(2, seed=0))
    assert len(b) == 0  # b has not read the file since
    assert b.append_episode(make_episode(2, seed=1)) == 2
    assert list(b) == [make_episode(2, seed=0), make_episode(2, seed=1)]  # positions are the file's
    assert list(b.episode_ids) == [1, 2] and b.refresh() == 0
    assert a.append_episode(make_episode(2, seed=2)) == 3 and list(a.episode_ids) == [1, 2, 3]
    a.close()
    b.close()
    with EpisodicMemory.open(path, readonly=True) as ro:
        assert list(ro) == [make_episode(2, seed=0), make_episode(2, seed=1), make_episode(2, seed=2)]
