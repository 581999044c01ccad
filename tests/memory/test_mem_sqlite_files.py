"""Opening memory files: bad files are refused with a one-line message naming the path, and left unmodified."""

from __future__ import annotations

import os
import sqlite3
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from memhelpers import make_episode, sha256

from episodic_air.memory import EpisodicMemory, MemoryFileError, inspect_memory
from episodic_air.memory.sqlite_store import APPLICATION_ID, SCHEMA_VERSION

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
    conn.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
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
    "other schema version": (_other_version, f"schema version {SCHEMA_VERSION + 1}; this episodic-air reads"),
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


def _wal_only_file(path: Path, app_id: int) -> sqlite3.Connection:
    """A file whose header pages live only in its -wal (a writer that has not checkpointed yet)."""
    from episodic_air.memory.file_format import FORMAT_NAME, SCHEMA

    conn = sqlite3.connect(path, isolation_level=None)
    conn.execute("PRAGMA journal_mode = WAL")
    conn.execute("PRAGMA wal_autocheckpoint = 0")
    conn.executescript(SCHEMA)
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
