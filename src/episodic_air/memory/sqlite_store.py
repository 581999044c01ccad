"""The SQLite layer of the episodic memory: one file holds every episode (Eq 1) and the behavior registry.

File format (schema version :data:`SCHEMA_VERSION`):

- ``PRAGMA application_id`` = :data:`APPLICATION_ID` (``"AIR1"``) marks our files; ``PRAGMA
  user_version`` = the schema version; ``PRAGMA journal_mode=WAL``, so readers see consistent
  snapshots while a writer records.
- ``meta(key TEXT PRIMARY KEY, value TEXT)``: ``format``, ``m`` (the observation length of Eq 3),
  ``schema_version`` (for people; the header's user_version is what is checked).
- ``episodes(id INTEGER PRIMARY KEY, goal BLOB, goal_name TEXT, reached INT, n_events INT, m INT,
  observations BLOB, behaviors BLOB, rewards BLOB, created REAL, ticks BLOB,
  kind TEXT, seed INTEGER, origin TEXT)``: one row per episode
  E = {(e_1..e_n), g}; blobs are little-endian float64 (goal, observations in C order, rewards),
  int32 (behaviors) and int64 (ticks, the tick of each event from the episode's start; NULL when
  unknown), so restoring is bit-exact. ``id`` is the episode's stable id. ``kind`` (one of
  :data:`~episodic_air.memory.file_format.EPISODE_KINDS`), ``seed`` (the run seed of the command that
  recorded it) and ``origin`` (that command's line and the episode's number among those of its kind
  it recorded: what reproduces it) say where it came from; NULL when unknown.
- ``behaviors(id INTEGER PRIMARY KEY, spec TEXT UNIQUE)``: the registry of behaviors b (Eq 4), a
  canonical description per id 0, 1, 2, ...

Opening an existing file first checks its 100-byte header with plain file reads, then its tables
through a ``mode=ro`` connection: a file that is empty, not SQLite, another program's SQLite file,
a schema version it does not read, truncated or corrupt raises :class:`MemoryFileError` and is
left byte-for-byte unmodified. A file of schema version 1 (no ``ticks`` column) opened read-only is
read as it is, its episodes' ticks unknown; opened read-write it is first upgraded in place, in one
transaction (:data:`~episodic_air.memory.file_format.UPGRADES`, then ``user_version``), its existing
data unchanged. Each episode is written in one transaction (``BEGIN IMMEDIATE`` ...
``COMMIT``), rolled back on any error.

Any number of processes may append to one file: SQLite's write lock serialises them. A writer takes
the lock (``BEGIN IMMEDIATE``), reads inside that transaction the episodes appended by others since
it last read the file, writes its own and commits, so no episode is refused and ids stay in file
order. A lock held longer than :data:`LOCK_WAIT_S` (another process writing a large episode, a
backup, a slow disk) is waited for again, with one line on stderr each time: the work is never
dropped.
"""

from __future__ import annotations

import os
import sqlite3
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from episodic_air.memory._validation import tick_array
from episodic_air.memory.episode import Episode
from episodic_air.memory.errors import MemoryFileError, MemoryFormatError
from episodic_air.memory.file_format import (
    APPLICATION_ID,
    FORMAT_NAME,
    READ_ERRORS,
    SCHEMA,
    SCHEMA_VERSION,
    TABLES,
    TABLES_BY_VERSION,
    UPGRADES,
    check_header,
    check_tables,
    connect,
    writable,
)

__all__ = ["APPLICATION_ID", "LOCK_WAIT_S", "SCHEMA_VERSION", "UNKNOWN_TICK", "EpisodeBlock", "SQLiteStore",
           "inspect_memory"]

LOCK_WAIT_S = 10.0
"""How long one attempt to take a memory file's write lock waits (SQLite's busy timeout) before it says so on
stderr and waits again."""


@dataclass
class EpisodeBlock:
    """Episodes read in one snapshot, already concatenated column-wise (k episodes, N events)."""

    m: int
    ids: npt.NDArray[np.int64]
    lengths: npt.NDArray[np.int64]
    goals: npt.NDArray[np.float64]
    goal_names: list[str]
    reached: npt.NDArray[np.bool_]
    observations: npt.NDArray[np.float64]
    behaviors: npt.NDArray[np.int32]
    rewards: npt.NDArray[np.float64]
    ticks: npt.NDArray[np.int64]  # (N,) event ticks; -1 for every event of an episode without times
    behaviors_table: dict[int, str] = field(default_factory=dict)
    kinds: list[str | None] = field(default_factory=list)  # (k,) where each episode came from; None: unknown
    seeds: list[int | None] = field(default_factory=list)  # (k,) the run seed of each episode; None: unknown
    origins: list[str | None] = field(default_factory=list)  # (k,) what recorded each episode; None: unknown


def _f8(a: npt.NDArray[Any]) -> bytes:
    return np.ascontiguousarray(a, dtype="<f8").tobytes()


def _i4(a: npt.NDArray[Any]) -> bytes:
    return np.ascontiguousarray(a, dtype="<i4").tobytes()


def _i8(a: npt.NDArray[Any] | None) -> bytes | None:
    return None if a is None else np.ascontiguousarray(a, dtype="<i8").tobytes()


UNKNOWN_TICK = -1
"""The tick stored in the columns (:attr:`EpisodeBlock.ticks`) for events of an episode without times."""


class _ChangedVersion(Exception):
    """Internal: another process changed the file's schema version to one this code cannot upgrade."""


class SQLiteStore:
    """One open memory file: its observation length ``m``, its connection, reads and atomic writes.

    Use :meth:`open`; the constructor is internal.
    """

    def __init__(self, path: Path, m: int, conn: sqlite3.Connection, readonly: bool) -> None:
        self.path = path
        self.m = m
        self.readonly = readonly
        self._conn: sqlite3.Connection | None = conn

    # ------------------------------------------------------------------ opening
    @classmethod
    def open(cls, path: str | Path, m: int | None = None, *, readonly: bool = False,
             snapshot: bool = False) -> SQLiteStore:
        """Open the memory at ``path``, or create it (with ``m`` sensors) when it does not exist.

        ``m`` given and different from the file's raises; ``readonly=True`` opens with ``mode=ro``
        and never writes (a non-existent path then raises); ``snapshot`` with it reads a closed file
        without leaving ``-wal`` or ``-shm`` files (:func:`~episodic_air.memory.file_format.connect`).
        Every failure is a :class:`MemoryFileError` naming the path, and leaves an existing file unmodified. A
        read-write open of an older schema version upgrades the file first (one transaction).
        """
        p = Path(path)
        if m is not None and (isinstance(m, bool) or not isinstance(m, int) or m < 1):
            raise MemoryFileError(f"{p}: expected m (observation length) a positive int, got {m!r}")
        if p.is_dir():
            raise MemoryFileError(f"{p}: is a directory, not a memory file")
        if not p.exists():
            if readonly:
                raise MemoryFileError(f"{p}: no such memory file (cannot create one read-only)")
            if m is None:
                raise MemoryFileError(f"{p}: no such memory file; pass m to create a new one")
            return cls._create(p, m)
        try:
            version = check_header(p)
        except OSError as exc:
            raise MemoryFileError(f"{p}: cannot read ({exc.strerror or exc})") from None
        file_m = check_tables(p, version)
        if m is not None and m != file_m:
            raise MemoryFileError(f"{p}: memory has observation length m = {file_m}, but m = {m} was requested")
        if not readonly and not writable(p):
            raise MemoryFileError(
                f"{p}: memory file is read-only (file or directory not writable); it can only be opened readonly"
            )
        conn = connect(p, "ro" if readonly else "rw", snapshot=readonly and snapshot)
        if readonly:
            conn.execute("PRAGMA query_only = ON")
        elif version != SCHEMA_VERSION:
            try:
                _upgrade(p, conn, version)
            except BaseException:
                conn.close()
                raise
        return cls(p, file_m, conn, readonly)

    @classmethod
    def _create(cls, path: Path, m: int) -> SQLiteStore:
        if not path.parent.is_dir():
            raise MemoryFileError(f"{path}: cannot create a memory file (no directory {path.parent})")
        if not writable(path):
            raise MemoryFileError(f"{path}: cannot create a memory file (directory {path.parent} is read-only)")
        # Built under a temporary name and linked into place only when complete: a process killed
        # while creating leaves no half-made file at ``path`` (only a stray temporary, never opened).
        tmp = path.with_name(f".{path.name}.creating-{os.getpid()}")
        for suffix in ("", "-wal", "-shm", "-journal"):
            Path(str(tmp) + suffix).unlink(missing_ok=True)
        conn = connect(tmp, "rwc")
        try:
            conn.execute("PRAGMA journal_mode = WAL")
            conn.execute("BEGIN IMMEDIATE")
            for stmt in SCHEMA.split(";"):
                if stmt.strip():
                    conn.execute(stmt)
            conn.executemany(
                "INSERT INTO meta(key, value) VALUES (?, ?)",
                [("format", FORMAT_NAME), ("m", str(m)), ("schema_version", str(SCHEMA_VERSION))],
            )
            conn.execute(f"PRAGMA application_id = {APPLICATION_ID}")
            conn.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
            conn.execute("COMMIT")
            # put the header (application_id, user_version) into the main file, where _check_header reads it
            conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
            conn.close()
        except sqlite3.Error as exc:
            conn.close()
            for suffix in ("", "-wal", "-shm", "-journal"):  # we created it: leave nothing behind
                Path(str(tmp) + suffix).unlink(missing_ok=True)
            raise MemoryFileError(f"{path}: cannot create a memory file ({exc})") from None
        try:
            os.link(tmp, path)  # atomic, and never replaces a file another process created meanwhile
        except FileExistsError:
            pass  # created concurrently: open that one
        except OSError as exc:
            if not path.exists():  # a filesystem without hard links: a rename is atomic too
                try:
                    os.replace(tmp, path)
                except OSError:
                    pass
                else:
                    return cls.open(path, m)
            raise MemoryFileError(f"{path}: cannot create a memory file ({exc.strerror or exc})") from None
        finally:
            for suffix in ("", "-wal", "-shm", "-journal"):
                Path(str(tmp) + suffix).unlink(missing_ok=True)
        return cls.open(path, m)

    # ------------------------------------------------------------------ reading
    @property
    def conn(self) -> sqlite3.Connection:
        if self._conn is None:
            raise MemoryFileError(f"{self.path}: memory file is closed")
        return self._conn

    def load(self, after_id: int = 0) -> EpisodeBlock:
        """All episodes with id > ``after_id`` (ascending) and the full behavior registry, read in
        one transaction, so the result is one consistent snapshot even while a writer appends."""
        conn = self.conn
        try:
            conn.execute("BEGIN")
            try:
                return self._read(conn, after_id)
            finally:
                conn.execute("COMMIT")
        except READ_ERRORS as exc:
            raise MemoryFileError(f"{self.path}: corrupt memory file ({exc})") from None

    def _read(self, conn: sqlite3.Connection, after_id: int) -> EpisodeBlock:
        """:meth:`load` inside the caller's transaction."""
        m = self.m
        try:
            table = {int(i): str(s) for i, s in conn.execute("SELECT id, spec FROM behaviors ORDER BY id")}
            k, total, obs_bytes = conn.execute(
                "SELECT COUNT(*), COALESCE(SUM(n_events), 0), COALESCE(SUM(length(observations)), 0) "
                "FROM episodes WHERE id > ?",
                (after_id,),
            ).fetchone()
            if obs_bytes != total * m * 8:
                raise MemoryFileError(
                    f"{self.path}: corrupt memory file ({obs_bytes} observation bytes for {total} events, m = {m})"
                )
            block = EpisodeBlock(
                m=m,
                ids=np.empty(k, np.int64),
                lengths=np.empty(k, np.int64),
                goals=np.empty((k, m), np.float64),
                goal_names=[],
                reached=np.empty(k, np.bool_),
                observations=np.empty((total, m), np.float64),
                behaviors=np.empty(total, np.int32),
                rewards=np.empty(total, np.float64),
                ticks=np.empty(total, np.int64),
                behaviors_table=table,
            )
            # A read-only open of a version-1 file has no ticks column (read in this snapshot:
            # another connection may upgrade the file while this one has it open).
            version = int(conn.execute("PRAGMA user_version").fetchone()[0])
            columns = TABLES_BY_VERSION.get(version, TABLES)["episodes"]
            timed = "ticks" in columns
            told = "kind" in columns  # version 3: where each episode came from
            traced = "origin" in columns  # version 4: the command that recorded it
            rows = conn.execute(
                "SELECT id, goal, goal_name, reached, n_events, m, observations, behaviors, rewards, "
                f"{'ticks' if timed else 'NULL'}, {'kind, seed' if told else 'NULL, NULL'}, "
                f"{'origin' if traced else 'NULL'} FROM episodes WHERE id > ? ORDER BY id",
                (after_id,),
            )
            start = 0
            for i, row in enumerate(rows):
                start = self._decode_row(row, block, i, start)
        except READ_ERRORS as exc:
            raise MemoryFileError(f"{self.path}: corrupt memory file ({exc})") from None
        if sorted(table) != list(range(len(table))):
            raise MemoryFileError(f"{self.path}: corrupt memory file (behavior ids {sorted(table)} not 0..n-1)")
        if not (np.isfinite(block.observations).all() and np.isfinite(block.rewards).all()):
            raise MemoryFileError(f"{self.path}: corrupt memory file (non-finite observation or reward)")
        if not np.isfinite(block.goals).all() or (block.behaviors < 0).any():
            raise MemoryFileError(f"{self.path}: corrupt memory file (non-finite goal or negative behavior id)")
        return block

    def _decode_row(self, row: tuple[Any, ...], block: EpisodeBlock, i: int, start: int) -> int:
        ep_id, goal, goal_name, reached, n, m, obs, beh, rew, ticks, kind, seed, origin = row
        expect = {
            "goal": (goal, m * 8),
            "observations": (obs, n * m * 8),
            "behaviors": (beh, n * 4),
            "rewards": (rew, n * 8),
        }
        if ticks is not None:
            expect["ticks"] = (ticks, n * 8)
        if m != self.m or n < 1 or any(not isinstance(b, bytes) or len(b) != size for b, size in expect.values()):
            raise MemoryFileError(f"{self.path}: corrupt memory file (episode id {ep_id}: blob sizes, n={n}, m={m})")
        stop = start + n
        if stop > block.observations.shape[0]:
            raise MemoryFileError(f"{self.path}: corrupt memory file (episode id {ep_id}: event count)")
        block.ids[i] = ep_id
        block.lengths[i] = n
        block.goals[i] = np.frombuffer(goal, "<f8")
        block.goal_names.append(str(goal_name))
        block.reached[i] = bool(reached)
        block.kinds.append(None if kind is None else str(kind))
        block.seeds.append(None if seed is None else int(seed))
        block.origins.append(None if origin is None else str(origin))
        block.observations[start:stop] = np.frombuffer(obs, "<f8").reshape(n, m)
        block.behaviors[start:stop] = np.frombuffer(beh, "<i4")
        block.rewards[start:stop] = np.frombuffer(rew, "<f8")
        if ticks is None:
            block.ticks[start:stop] = UNKNOWN_TICK
        else:
            try:
                block.ticks[start:stop] = tick_array(np.frombuffer(ticks, "<i8"), "ticks", n)
            except MemoryFormatError as exc:
                raise MemoryFileError(f"{self.path}: corrupt memory file (episode id {ep_id}: {exc})") from None
        return stop

    # ------------------------------------------------------------------ writing
    def _writable(self) -> sqlite3.Connection:
        if self.readonly:
            raise MemoryFileError(f"{self.path}: memory opened read-only; cannot write")
        return self.conn

    def insert_episode(self, episode: Episode, after_id: int | None = None, kind: str | None = None,
                       seed: int | None = None, origin: str | None = None) -> tuple[int, EpisodeBlock | None]:
        """Write one episode E (Eq 1) in one transaction; return its id and, when ``after_id`` is given, the
        episodes with ids above ``after_id`` that other connections appended before it (an
        :class:`EpisodeBlock`, read in the same transaction; ``None`` without ``after_id``). On any error roll
        back and raise :class:`MemoryFileError` (the file is as before). ``kind``, ``seed`` and ``origin``: where
        it came from (NULL: unknown).

        ``after_id`` is the newest episode id the caller holds (0 for none): the caller absorbs the block
        returned and then its own episode, and holds the file's episodes in file order.
        """
        conn = self._writable()
        row = (
            _f8(episode.goal),
            episode.goal_name,
            int(episode.reached),
            len(episode),
            episode.m,
            _f8(episode.observations),
            _i4(episode.behaviors),
            _f8(episode.rewards),
            time.time(),
            _i8(episode.ticks),
            kind,
            None if seed is None else int(seed),
            origin,
        )
        others: EpisodeBlock | None = None
        try:
            _begin_write(conn, self.path)
            try:
                if after_id is not None:
                    newest = int(conn.execute("SELECT COALESCE(MAX(id), 0) FROM episodes").fetchone()[0])
                    if newest < after_id:
                        raise MemoryFileError(
                            f"{self.path}: the memory's newest episode is {newest}, but this connection read "
                            f"episodes up to {after_id} (episodes were removed by another program)"
                        )
                    others = self._read(conn, after_id)
                ep_id = self._insert_row(conn, row)
                conn.execute("COMMIT")
            except BaseException:
                if conn.in_transaction:
                    conn.execute("ROLLBACK")
                raise
        except sqlite3.Error as exc:
            raise MemoryFileError(f"{self.path}: cannot append the episode ({exc})") from None
        return ep_id, others

    @staticmethod
    def _insert_row(conn: sqlite3.Connection, row: tuple[Any, ...]) -> int:
        cur = conn.execute(
            "INSERT INTO episodes(goal, goal_name, reached, n_events, m, observations, behaviors, rewards, created, "
            "ticks, kind, seed, origin) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            row,
        )
        assert cur.lastrowid is not None
        return int(cur.lastrowid)

    def register_behavior(self, spec: str) -> tuple[int, dict[int, str]]:
        """The id of ``spec`` in the file's behavior registry, registered (as the next id) in one transaction if
        it is not there yet; returned with the whole registry ``{id: spec}`` as read in that transaction, so a
        caller learns the behaviors other connections registered and never takes an id twice."""
        conn = self._writable()
        try:
            _begin_write(conn, self.path)
            try:
                table = {int(i): str(s) for i, s in conn.execute("SELECT id, spec FROM behaviors ORDER BY id")}
                if sorted(table) != list(range(len(table))):
                    raise MemoryFileError(
                        f"{self.path}: corrupt memory file (behavior ids {sorted(table)} not 0..n-1)")
                known = {s: i for i, s in table.items()}
                if spec in known:
                    behavior_id = known[spec]
                else:
                    behavior_id = len(table)
                    conn.execute("INSERT INTO behaviors(id, spec) VALUES (?, ?)", (behavior_id, spec))
                    table[behavior_id] = spec
                conn.execute("COMMIT")
            except BaseException:
                if conn.in_transaction:
                    conn.execute("ROLLBACK")
                raise
        except sqlite3.Error as exc:
            raise MemoryFileError(f"{self.path}: cannot register behavior {spec!r} ({exc})") from None
        return behavior_id, table

    def close(self) -> None:
        """Close the connection (idempotent)."""
        if self._conn is not None:
            self._conn.close()
            self._conn = None


def _begin_write(conn: sqlite3.Connection, path: Path) -> None:
    """``BEGIN IMMEDIATE`` on ``conn`` (memory file ``path``): take the write lock, however long another writer
    holds it.

    Each attempt waits up to :data:`LOCK_WAIT_S` (SQLite's busy timeout); a lock still held then is reported
    on stderr (one line per attempt: the file, how long it has waited, that nothing is lost) and waited for
    again. Any other error is raised.
    """
    started = time.monotonic()
    while True:
        conn.execute(f"PRAGMA busy_timeout = {max(1, int(LOCK_WAIT_S * 1000))}")
        try:
            conn.execute("BEGIN IMMEDIATE")
            return
        except sqlite3.OperationalError as exc:
            if "locked" not in str(exc) and "busy" not in str(exc):
                raise
        print(f"episodic-air: {path}: another process has held this memory's write lock for "
              f"{time.monotonic() - started:.0f} s; still waiting (nothing is lost)", file=sys.stderr, flush=True)


def _upgrade(path: Path, conn: sqlite3.Connection, version: int) -> None:
    """Take the file from schema ``version`` to :data:`SCHEMA_VERSION` in one transaction
    (:data:`UPGRADES`, meta's ``schema_version``, then ``PRAGMA user_version``): on any error
    nothing changes.

    The version is read again under the write lock: another process may have upgraded the file
    since :func:`check_header` looked (then there is nothing to do).
    """
    try:
        _begin_write(conn, path)
        try:
            now = int(conn.execute("PRAGMA user_version").fetchone()[0])
            if now not in (version, SCHEMA_VERSION):
                raise _ChangedVersion(now)
            version = now
            for v in range(version, SCHEMA_VERSION):
                for stmt in UPGRADES[v]:
                    conn.execute(stmt)
            if version != SCHEMA_VERSION:
                conn.execute("UPDATE meta SET value = ? WHERE key = 'schema_version'", (str(SCHEMA_VERSION),))
                conn.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
            conn.execute("COMMIT")
        except BaseException:
            if conn.in_transaction:
                conn.execute("ROLLBACK")
            raise
        conn.execute("PRAGMA wal_checkpoint(PASSIVE)")  # the new user_version into the main file's header
    except _ChangedVersion as exc:
        raise MemoryFileError(
            f"{path}: memory schema version changed to {exc.args[0]} while opening; this episodic-air "
            f"writes version {SCHEMA_VERSION}"
        ) from None
    except sqlite3.Error as exc:
        raise MemoryFileError(
            f"{path}: cannot upgrade the memory from schema version {version} to {SCHEMA_VERSION} ({exc})"
        ) from None


def inspect_memory(path: str | Path) -> dict[str, Any]:
    """A JSON-ready summary of a memory file, opened read-only as a snapshot (for ``inspect --json``): the
    file and its folder are left as they were.

    Returns ``{"path", "m", "episodes": [{"id", "kind", "seed", "origin", "goal_name", "goal", "events",
    "reached", "behaviors_used", "total_reward", "last_tick"}], "behaviors": {id: spec}}``; ``last_tick``
    is the tick of the episode's last event from its start, None if the episode has no times; ``kind``
    (one of :data:`~episodic_air.memory.file_format.EPISODE_KINDS`), ``seed`` and ``origin`` (the command
    that recorded it, e.g. ``"demo --seed 0, demonstration 4"``) are None when unknown.
    """
    store = SQLiteStore.open(path, readonly=True, snapshot=True)
    try:
        block = store.load()
    finally:
        store.close()
    offsets = np.concatenate([[0], np.cumsum(block.lengths)])
    episodes = []
    for i in range(len(block.ids)):
        sl = slice(int(offsets[i]), int(offsets[i + 1]))
        episodes.append(
            {
                "id": int(block.ids[i]),
                "kind": block.kinds[i],
                "seed": block.seeds[i],
                "origin": block.origins[i],
                "goal_name": block.goal_names[i],
                "goal": [float(v) for v in block.goals[i]],
                "events": int(block.lengths[i]),
                "reached": bool(block.reached[i]),
                "behaviors_used": [int(b) for b in np.unique(block.behaviors[sl])],
                "total_reward": float(block.rewards[sl].sum()),
                "last_tick": None if block.ticks[sl.stop - 1] == UNKNOWN_TICK else int(block.ticks[sl.stop - 1]),
            }
        )
    return {"path": os.fspath(path), "m": block.m, "episodes": episodes, "behaviors": dict(block.behaviors_table)}
