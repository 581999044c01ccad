"""The memory file format: identity (application_id, schema version), tables, and the checks on open.

Everything here reads only: a file is checked by plain reads of its 100-byte SQLite header and,
if that passes, through a ``mode=ro`` connection, so a refused file is never modified.

Versions: 1 (no event times), 2 (``episodes.ticks``, the tick of each event from the start of
its episode, NULL = unknown), 3 (``episodes.kind`` and ``episodes.seed``: where the episode came
from, :data:`EPISODE_KINDS`, and the run seed of the command that recorded it; NULL = unknown) and 4
(``episodes.origin``: that command's line and the episode's number among the episodes of its kind it
recorded, e.g. ``"demo --seed 0, demonstration 4"``; NULL = unknown) are read;
:data:`UPGRADES` holds the statements that take a file of version v to v + 1, which
:mod:`episodic_air.memory.sqlite_store` applies, in one transaction, when it opens an old file
read-write. A read-only open reads an old file as it is.
"""

from __future__ import annotations

import os
import sqlite3
import urllib.parse
from pathlib import Path

from episodic_air.memory.errors import MemoryFileError

__all__ = [
    "APPLICATION_ID",
    "EPISODE_KINDS",
    "FORMAT_NAME",
    "READABLE_VERSIONS",
    "READ_ERRORS",
    "SCHEMA",
    "SCHEMA_V1",
    "SCHEMA_VERSION",
    "TABLES",
    "TABLES_BY_VERSION",
    "UPGRADES",
    "check_header",
    "check_tables",
    "connect",
    "pragmas_read_only",
    "writable",
]

READ_ERRORS = (sqlite3.Error, UnicodeDecodeError)
"""What reading a damaged memory file can raise: SQLite's errors, and a ``UnicodeDecodeError`` where
a damaged schema's text is decoded (``PRAGMA table_info``); each becomes a one-line MemoryFileError."""

APPLICATION_ID = 0x41495231
"""``PRAGMA application_id`` of an episodic-air memory file (the bytes ``b"AIR1"``)."""
SCHEMA_VERSION = 4
"""``PRAGMA user_version`` of the current schema (the one new files get and old ones are upgraded to)."""
READABLE_VERSIONS = (1, 2, 3, 4)
"""The schema versions this code opens; files of any other version are refused."""
FORMAT_NAME = "episodic-air memory"
EPISODE_KINDS = ("demonstration", "own-run", "imported")
"""Where an episode came from: an operator's demonstration, AIR's own drive, a robot log imported."""

_SQLITE_MAGIC = b"SQLite format 3\x00"
_EPISODE_COLUMNS_V1 = (
    "id",
    "goal",
    "goal_name",
    "reached",
    "n_events",
    "m",
    "observations",
    "behaviors",
    "rewards",
    "created",
)
TABLES_BY_VERSION: dict[int, dict[str, tuple[str, ...]]] = {
    1: {"meta": ("key", "value"), "episodes": _EPISODE_COLUMNS_V1, "behaviors": ("id", "spec")},
    # ``ALTER TABLE ... ADD COLUMN`` appends, so an upgraded file has the columns of a new one
    2: {"meta": ("key", "value"), "episodes": (*_EPISODE_COLUMNS_V1, "ticks"), "behaviors": ("id", "spec")},
    3: {"meta": ("key", "value"), "episodes": (*_EPISODE_COLUMNS_V1, "ticks", "kind", "seed"),
        "behaviors": ("id", "spec")},
    4: {"meta": ("key", "value"), "episodes": (*_EPISODE_COLUMNS_V1, "ticks", "kind", "seed", "origin"),
        "behaviors": ("id", "spec")},
}
"""The columns of each table, in order, for every readable schema version."""
TABLES = TABLES_BY_VERSION[SCHEMA_VERSION]
UPGRADES: dict[int, tuple[str, ...]] = {
    1: ("ALTER TABLE episodes ADD COLUMN ticks BLOB",),  # existing episodes: ticks NULL (unknown)
    2: ("ALTER TABLE episodes ADD COLUMN kind TEXT", "ALTER TABLE episodes ADD COLUMN seed INTEGER"),  # NULL: unknown
    3: ("ALTER TABLE episodes ADD COLUMN origin TEXT",),  # existing episodes: origin NULL (unknown)
}
"""The statements that take a file of schema version v to v + 1 (without ``PRAGMA user_version``)."""
SCHEMA_V1 = """
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE episodes(
    id INTEGER PRIMARY KEY,
    goal BLOB NOT NULL,
    goal_name TEXT NOT NULL,
    reached INTEGER NOT NULL,
    n_events INTEGER NOT NULL,
    m INTEGER NOT NULL,
    observations BLOB NOT NULL,
    behaviors BLOB NOT NULL,
    rewards BLOB NOT NULL,
    created REAL NOT NULL
);
CREATE TABLE behaviors(id INTEGER PRIMARY KEY, spec TEXT NOT NULL UNIQUE);
"""
"""The tables of schema version 1 (files written before event times were stored)."""
SCHEMA = """
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE episodes(
    id INTEGER PRIMARY KEY,
    goal BLOB NOT NULL,
    goal_name TEXT NOT NULL,
    reached INTEGER NOT NULL,
    n_events INTEGER NOT NULL,
    m INTEGER NOT NULL,
    observations BLOB NOT NULL,
    behaviors BLOB NOT NULL,
    rewards BLOB NOT NULL,
    created REAL NOT NULL,
    ticks BLOB,
    kind TEXT,
    seed INTEGER,
    origin TEXT
);
CREATE TABLE behaviors(id INTEGER PRIMARY KEY, spec TEXT NOT NULL UNIQUE);
"""
"""The tables of the current schema (:data:`SCHEMA_VERSION`)."""


def connect(path: Path, mode: str, snapshot: bool = False) -> sqlite3.Connection:
    """An autocommit connection (explicit BEGIN/COMMIT) with ``mode`` ro, rw or rwc.

    A WAL file needs its ``-shm`` index to be read; on a read-only filesystem (or directory) where
    SQLite cannot create it, a cleanly closed file (no ``-wal`` left) is opened ``immutable`` instead,
    which reads the main file as it is and writes nothing. ``snapshot`` (``ro`` only): a cleanly
    closed file that no connection has open (no ``-wal``, no ``-shm``) is opened ``immutable`` too, so
    that reading leaves no ``-wal`` or ``-shm`` beside it; such a connection does not see appends made
    after it opened (a one-shot read: ``inspect``, ``replay``, ``run``'s copy in RAM).
    """
    try:
        conn = sqlite3.connect(_uri(path, mode), uri=True, isolation_level=None, timeout=10.0)
        if mode == "ro" and (_needs_immutable(path) or (snapshot and _closed(path))):
            conn.close()
            conn = sqlite3.connect(_uri(path, mode) + "&immutable=1", uri=True, isolation_level=None)
        return conn
    except sqlite3.Error as exc:
        raise MemoryFileError(f"{path}: cannot open as SQLite ({exc})") from None


def writable(path: Path) -> bool:
    """Whether ``path`` (an existing file, or one to create) and its directory can be written.

    ``os.access`` reports a read-only filesystem (EROFS) even to root, who ignores permission bits.
    """
    parent = path.absolute().parent
    return os.access(parent, os.W_OK) and (not path.exists() or os.access(path, os.W_OK))


def _closed(path: Path) -> bool:
    return not Path(f"{path}-shm").exists() and not Path(f"{path}-wal").exists()


def _needs_immutable(path: Path) -> bool:
    shm, wal = Path(f"{path}-shm"), Path(f"{path}-wal")
    return not shm.exists() and not wal.exists() and not os.access(path.absolute().parent, os.W_OK)


def _uri(path: Path, mode: str) -> str:
    return f"file:{urllib.parse.quote(str(path.absolute()))}?mode={mode}"


def check_header(path: Path) -> int:
    """Refuse anything that is not our file, by plain reads of the 100-byte SQLite header; return
    its schema version (one of :data:`READABLE_VERSIONS`).

    In WAL mode the main file's header can be stale while a non-empty ``-wal`` file holds newer
    pages (e.g. after a crash before the first checkpoint); only then are application_id and
    user_version read through a read-only connection instead, which still writes nothing to the file.
    """
    size = path.stat().st_size
    if size == 0:
        raise MemoryFileError(f"{path}: empty file (0 bytes); refusing to take it over as a memory")
    with path.open("rb") as fh:
        head = fh.read(100)
    if not head.startswith(_SQLITE_MAGIC):
        raise MemoryFileError(f"{path}: not an episodic-air memory (not an SQLite database)")
    if len(head) < 100:
        raise MemoryFileError(f"{path}: truncated SQLite file ({size} bytes, shorter than its 100-byte header)")
    wal = Path(f"{path}-wal")
    live_wal = head[18] == 2 and wal.exists() and wal.stat().st_size > 0
    if live_wal:
        app_id, version = pragmas_read_only(path)
    else:
        app_id, version = int.from_bytes(head[68:72], "big"), int.from_bytes(head[60:64], "big")
    if app_id != APPLICATION_ID:
        raise MemoryFileError(
            f"{path}: not an episodic-air memory (SQLite application_id {app_id:#x}, expected {APPLICATION_ID:#x})"
        )
    if version not in READABLE_VERSIONS:
        readable = " and ".join(str(v) for v in READABLE_VERSIONS)
        raise MemoryFileError(f"{path}: memory schema version {version}; this episodic-air reads versions {readable}")
    page_size = int.from_bytes(head[16:18], "big")
    page_size = 65536 if page_size == 1 else page_size
    n_pages = int.from_bytes(head[28:32], "big")
    size_valid = head[24:28] == head[92:96] and n_pages > 0  # the header's page count is trustworthy
    if not live_wal and size_valid and size < n_pages * page_size:
        raise MemoryFileError(
            f"{path}: truncated or corrupt memory file ({size} bytes; its header says {n_pages * page_size})"
        )
    return version


def pragmas_read_only(path: Path) -> tuple[int, int]:
    """(application_id, user_version) through a ``mode=ro`` connection (WAL-aware)."""
    conn = connect(path, "ro", snapshot=True)
    try:
        app_id = int(conn.execute("PRAGMA application_id").fetchone()[0])
        version = int(conn.execute("PRAGMA user_version").fetchone()[0])
    except READ_ERRORS as exc:
        raise MemoryFileError(f"{path}: corrupt memory file ({exc})") from None
    finally:
        conn.close()
    return app_id, version


def check_tables(path: Path, version: int = SCHEMA_VERSION) -> int:
    """Check tables (those of schema ``version``, see :func:`check_header`) and meta through a
    read-only connection (a snapshot: no side files for a closed file); return m."""
    conn = connect(path, "ro", snapshot=True)
    try:
        conn.execute("BEGIN")
        for table, columns in TABLES_BY_VERSION[version].items():
            got = tuple(row[1] for row in conn.execute(f"PRAGMA table_info({table})"))
            if got != columns:
                what = "missing" if not got else f"has columns {got}"
                raise MemoryFileError(f"{path}: not an episodic-air memory (table '{table}' {what})")
        meta = dict(conn.execute("SELECT key, value FROM meta").fetchall())
        conn.execute("COMMIT")
    except READ_ERRORS as exc:
        raise MemoryFileError(f"{path}: corrupt memory file ({exc})") from None
    finally:
        conn.close()
    if meta.get("format") != FORMAT_NAME:
        raise MemoryFileError(f"{path}: not an episodic-air memory (meta format {meta.get('format')!r})")
    try:
        m = int(meta["m"])
    except (KeyError, ValueError):
        raise MemoryFileError(f"{path}: corrupt memory file (meta m = {meta.get('m')!r})") from None
    if m < 1:
        raise MemoryFileError(f"{path}: corrupt memory file (meta m = {m})")
    return m
