"""The episodic memory C (Section III.A-B): every closed episode E = {(e_1..e_n), g} (Eq 1), column-wise.

All events of all episodes live in columnar arrays (observations (N, m), behaviors (N,),
rewards (N,), ticks (N,)); episode i owns rows ``offsets[i]:offsets[i+1]``. Recollection (Eq 9-10) reads
``goals``; matching and selection (Eq 11-20) read slices of the event arrays, never lists of
Python objects.

The arrays are read-only views of amortised-growth buffers (capacity doubles), so appending an
episode costs O(n_new) amortised. A view taken before an append stays valid and unchanged (it is
a snapshot); consumers that cache derived data key it on :attr:`EpisodicMemory.version`.

**Behavior ids.** A behavior b (Eq 4) is a set of motor schemata; the memory stores it as a small
int. :meth:`EpisodicMemory.behavior_id` interns a canonical description (e.g. a JSON list of
schemata with their parameters) and returns ids 0, 1, 2, ... in order of first registration,
persisted in the same file. :meth:`append_episode` accepts *any* non-negative int32 id, registered
or not: the registry is a naming service, not a gate, so a caller with its own numbering (e.g.
``SelectionConfig.fallback_behavior``) needs no registration; unregistered ids simply have no spec.

**Provenance.** Inside ``with memory.provenance(kind, seed):`` every episode appended to a memory
file is stored with where it came from (``demonstration``, ``own-run``, ``imported``), the run seed
of the command that recorded it and, inside :func:`~episodic_air.memory.origin.recorded_by`, that
command's line and the episode's number among those of its kind (what reproduces it); ``inspect``
shows them.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from episodic_air.memory.episode import Episode
from episodic_air.memory.errors import MemoryFileError, MemoryFormatError
from episodic_air.memory.file_format import EPISODE_KINDS
from episodic_air.memory.origin import next_origin
from episodic_air.memory.sqlite_store import UNKNOWN_TICK, EpisodeBlock, SQLiteStore

__all__ = ["EpisodicMemory"]

_MIN_EVENTS = 64
_MIN_EPISODES = 8
_T = TypeVar("_T", bound=np.generic)


def _readonly(a: npt.NDArray[_T]) -> npt.NDArray[_T]:
    a.flags.writeable = False
    return a


class EpisodicMemory:
    """The robot's episodic memory C: closed episodes (Eq 1) in columnar arrays, optionally on SQLite.

    Parameters
    ----------
    m:
        The observation length m (Eq 3, 5); every episode must have it.
    path:
        ``None`` for an in-memory store; otherwise a memory file, opened or created (see :meth:`open`).
    """

    def __init__(self, m: int, path: str | Path | None = None) -> None:
        if isinstance(m, bool) or not isinstance(m, int | np.integer) or m < 1:
            raise MemoryFormatError(f"EpisodicMemory.m: expected a positive int, got {m!r}")
        store = SQLiteStore.open(path, int(m)) if path is not None else None
        try:
            self._setup(int(m), store)
        except BaseException:
            if store is not None:
                store.close()
            raise

    @classmethod
    def open(cls, path: str | Path, m: int | None = None, *, readonly: bool = False,
             snapshot: bool = False) -> EpisodicMemory:
        """Open the SQLite memory at ``path`` (created, with ``m``, if it does not exist).

        ``m`` is read from an existing file; if given and different, :class:`MemoryFileError` names
        the file and both values. ``readonly=True`` never writes; appending then raises. ``snapshot``
        with it: a closed file is read without leaving ``-wal``/``-shm`` files, and appends made by
        others after the open are not seen (a one-shot read).
        """
        store = SQLiteStore.open(path, m, readonly=readonly, snapshot=snapshot)
        self = cls.__new__(cls)
        try:
            self._setup(store.m, store)
        except BaseException:
            store.close()
            raise
        return self

    @classmethod
    def copy_in_ram(cls, path: str | Path) -> EpisodicMemory:
        """A copy in RAM of the memory file (the same behavior ids, episodes and ids), read as a snapshot:
        the file and its folder are left as they were. Appending to the copy writes nothing."""
        store = SQLiteStore.open(path, readonly=True, snapshot=True)
        try:
            block = store.load()
        finally:
            store.close()
        ram = cls(block.m)
        ram._absorb(block)
        return ram

    def _setup(self, m: int, store: SQLiteStore | None) -> None:
        self._m = m
        self._store = store
        self._closed = False
        self._n = 0  # events N
        self._k = 0  # episodes k
        self._version = 0
        self._obs = _readonly(np.empty((_MIN_EVENTS, m), np.float64))
        self._beh = _readonly(np.empty(_MIN_EVENTS, np.int32))
        self._rew = _readonly(np.empty(_MIN_EVENTS, np.float64))
        self._ticks = _readonly(np.empty(_MIN_EVENTS, np.int64))
        self._off = _readonly(np.zeros(_MIN_EPISODES + 1, np.int64))
        self._goals = _readonly(np.empty((_MIN_EPISODES, m), np.float64))
        self._ids = _readonly(np.empty(_MIN_EPISODES, np.int64))
        self._reached = _readonly(np.empty(_MIN_EPISODES, np.bool_))
        self._goal_names: list[str] = []
        self._provenance: tuple[str | None, int | None] = (None, None)
        self._specs: list[str] = []
        self._spec_ids: dict[str, int] = {}
        if store is not None:
            self._absorb(store.load())

    # ------------------------------------------------------------------ growth
    @staticmethod
    def _grown(buf: npt.NDArray[_T], used: int, need: int) -> npt.NDArray[_T]:
        cap = buf.shape[0]
        if need <= cap:
            return buf
        while cap < need:
            cap *= 2
        new = np.empty((cap, *buf.shape[1:]), buf.dtype)
        new[:used] = buf[:used]
        return _readonly(new)

    def _reserve(self, n_new: int, k_new: int) -> None:
        """Make room for n_new events and k_new episodes; changes nothing visible."""
        n, k = self._n, self._k
        self._obs = self._grown(self._obs, n, n + n_new)
        self._beh = self._grown(self._beh, n, n + n_new)
        self._rew = self._grown(self._rew, n, n + n_new)
        self._ticks = self._grown(self._ticks, n, n + n_new)
        self._off = self._grown(self._off, k + 1, k + 1 + k_new)
        self._goals = self._grown(self._goals, k, k + k_new)
        self._ids = self._grown(self._ids, k, k + k_new)
        self._reached = self._grown(self._reached, k, k + k_new)

    def _write(self, buf: npt.NDArray[np.generic], at: slice, values: npt.ArrayLike) -> None:
        buf.flags.writeable = True
        try:
            buf[at] = values
        finally:
            buf.flags.writeable = False

    def _extend(
        self,
        ids: npt.ArrayLike,
        lengths: npt.NDArray[np.int64],
        goals: npt.ArrayLike,
        goal_names: list[str],
        reached: npt.ArrayLike,
        observations: npt.ArrayLike,
        behaviors: npt.ArrayLike,
        rewards: npt.ArrayLike,
        ticks: npt.ArrayLike,
    ) -> None:
        """Append already validated episodes to the arrays (room must be reserved)."""
        n_new, k_new = int(lengths.sum()), len(lengths)
        n, k = self._n, self._k
        ev, ep = slice(n, n + n_new), slice(k, k + k_new)
        self._write(self._obs, ev, observations)
        self._write(self._beh, ev, behaviors)
        self._write(self._rew, ev, rewards)
        self._write(self._ticks, ev, ticks)
        self._write(self._off, slice(k + 1, k + 1 + k_new), n + np.cumsum(lengths))
        self._write(self._goals, ep, goals)
        self._write(self._ids, ep, ids)
        self._write(self._reached, ep, reached)
        self._goal_names.extend(goal_names)
        self._n, self._k = n + n_new, k + k_new
        self._version += 1

    def _absorb_behaviors(self, table: dict[int, str]) -> None:
        """Add the file's behaviors (``{id: spec}``, ids 0..n-1) that this memory does not hold yet."""
        for i, spec in sorted(table.items()):
            if i >= len(self._specs):
                self._specs.append(spec)
                self._spec_ids[spec] = i

    def _absorb(self, block: EpisodeBlock) -> None:
        self._absorb_behaviors(block.behaviors_table)
        if len(block.ids):
            self._reserve(int(block.lengths.sum()), len(block.ids))
            self._extend(
                block.ids,
                block.lengths,
                block.goals,
                block.goal_names,
                block.reached,
                block.observations,
                block.behaviors,
                block.rewards,
                block.ticks,
            )

    # ------------------------------------------------------------------ appending
    def append_episode(self, episode: Episode) -> int:
        """Add a closed episode E = {(e_1..e_n), g} (Eq 1) and return its stable id.

        Atomic: the episode is validated (its m must equal the memory's), written to the file in
        one transaction, and only then added to the arrays. If the write fails,
        :class:`MemoryFileError` names the file and the arrays and the file are as before.
        Behavior ids need not be registered (see the module docstring). Episodes that other
        connections appended to the same file since this memory last read it are read in the same
        transaction and added first (as :meth:`refresh` would), so positions and ids stay those of
        the file; the write waits for another writer's lock as long as it is held
        (:mod:`~episodic_air.memory.sqlite_store`).
        """
        self._check_open()
        if not isinstance(episode, Episode):
            raise MemoryFormatError(f"append_episode: expected an Episode, got {type(episode).__name__}")
        if episode.m != self._m:
            raise MemoryFormatError(
                f"Episode.observations: expected m = {self._m} sensors (the memory's), got m = {episode.m}"
            )
        if self._store is not None and self._store.readonly:
            raise MemoryFileError(f"{self._store.path}: memory opened read-only; cannot append an episode")
        self._reserve(len(episode), 1)  # may allocate; nothing visible changes yet
        if self._store is not None:
            last = int(self._ids[self._k - 1]) if self._k else 0
            kind, seed = self._provenance
            origin = None if kind is None else next_origin(kind)
            ep_id, others = self._store.insert_episode(episode, after_id=last, kind=kind, seed=seed, origin=origin)
            if others is not None and len(others.ids):  # appended by other connections before this one
                self._absorb(others)
                self._reserve(len(episode), 1)
        else:
            ep_id = int(self._ids[self._k - 1]) + 1 if self._k else 1  # as SQLite's rowids
        self._extend(
            [ep_id],
            np.array([len(episode)], np.int64),
            episode.goal[None, :],
            [episode.goal_name],
            [episode.reached],
            episode.observations,
            episode.behaviors,
            episode.rewards,
            np.full(len(episode), UNKNOWN_TICK, np.int64) if episode.ticks is None else episode.ticks,
        )
        return ep_id

    @contextmanager
    def provenance(self, kind: str | None, seed: int | None = None) -> Iterator[None]:
        """Store the episodes appended inside the ``with`` block as of ``kind`` (one of
        :data:`~episodic_air.memory.file_format.EPISODE_KINDS`) with run seed ``seed`` (see the module doc)."""
        if kind is not None and kind not in EPISODE_KINDS:
            raise MemoryFormatError(f"provenance kind: expected one of {', '.join(EPISODE_KINDS)}, got {kind!r}")
        before = self._provenance
        self._provenance = (kind, seed)
        try:
            yield
        finally:
            self._provenance = before

    def refresh(self) -> int:
        """Read episodes and behaviors that another connection appended since; return how many
        episodes were added (0 for an in-memory store). One consistent snapshot."""
        self._check_open()
        if self._store is None:
            return 0
        last = int(self._ids[self._k - 1]) if self._k else 0
        block = self._store.load(after_id=last)
        self._absorb(block)
        return len(block.ids)

    # ------------------------------------------------------------------ behavior registry
    def behavior_id(self, spec: str) -> int:
        """The id of behavior b (Eq 4) described by the canonical string ``spec``, registering it
        (ids 0, 1, 2, ... in order of first registration, persisted, stable across reopen)."""
        if not isinstance(spec, str):
            raise MemoryFormatError(f"behavior spec: expected a str, got {type(spec).__name__}")
        if spec in self._spec_ids:
            return self._spec_ids[spec]
        self._check_open()
        if self._store is None:
            new_id = len(self._specs)
            self._specs.append(spec)
            self._spec_ids[spec] = new_id
            return new_id
        # in the file's registry, which other connections may have grown since this memory read it
        new_id, table = self._store.register_behavior(spec)
        self._absorb_behaviors(table)
        return new_id

    def behavior_spec(self, behavior_id: int) -> str:
        """The canonical description registered for ``behavior_id`` (KeyError if none)."""
        if isinstance(behavior_id, bool) or not 0 <= int(behavior_id) < len(self._specs):
            raise KeyError(f"behavior id {behavior_id!r} is not registered ({len(self._specs)} behaviors)")
        return self._specs[int(behavior_id)]

    def behaviors_table(self) -> dict[int, str]:
        """All registered behaviors, ``{id: spec}``."""
        return dict(enumerate(self._specs))

    # ------------------------------------------------------------------ columnar views
    @property
    def observations(self) -> npt.NDArray[np.float64]:
        """(N, m) float64 C-contiguous read-only: every stored o (Eq 3), episode after episode."""
        return self._obs[: self._n]

    @property
    def behaviors(self) -> npt.NDArray[np.int32]:
        """(N,) int32 read-only behavior ids b (Eq 4)."""
        return self._beh[: self._n]

    @property
    def rewards(self) -> npt.NDArray[np.float64]:
        """(N,) float64 read-only rewards r (Eq 2)."""
        return self._rew[: self._n]

    @property
    def ticks(self) -> npt.NDArray[np.int64]:
        """(N,) int64 read-only: each event's tick from the start of its episode, -1 for every event
        of an episode stored without times (written before times were stored, or built without)."""
        return self._ticks[: self._n]

    @property
    def offsets(self) -> npt.NDArray[np.int64]:
        """(k+1,) int64 read-only: episode i's events are rows ``offsets[i]:offsets[i+1]``."""
        return self._off[: self._k + 1]

    @property
    def goals(self) -> npt.NDArray[np.float64]:
        """(k, m) float64 read-only goals g (Eq 5), one per episode."""
        return self._goals[: self._k]

    @property
    def episode_ids(self) -> npt.NDArray[np.int64]:
        """(k,) int64 read-only stable episode ids (the SQLite row ids), increasing."""
        return self._ids[: self._k]

    @property
    def reached(self) -> npt.NDArray[np.bool_]:
        """(k,) bool read-only: whether each episode ended with its goal reached."""
        return self._reached[: self._k]

    @property
    def goal_names(self) -> list[str]:
        """The goal names, one per episode (a copy)."""
        return list(self._goal_names)

    def goal_names_since(self, start: int) -> list[str]:
        """The goal names of the episodes at storage positions ``start..`` (a copy of that tail only)."""
        return self._goal_names[start : self._k]

    @property
    def m(self) -> int:
        """The observation length m (Eq 3)."""
        return self._m

    @property
    def n_events(self) -> int:
        """N, the number of stored events over all episodes."""
        return self._n

    @property
    def version(self) -> int:
        """Increments on every append (and on a :meth:`refresh` that found episodes)."""
        return self._version

    @property
    def path(self) -> Path | None:
        """The memory file, or None for an in-memory store."""
        return None if self._store is None else self._store.path

    @property
    def readonly(self) -> bool:
        """True if opened with ``readonly=True``."""
        return self._store is not None and self._store.readonly

    # ------------------------------------------------------------------ episodes
    def _position(self, i: int) -> int:
        if isinstance(i, bool) or not isinstance(i, int | np.integer):
            raise TypeError(f"episode position must be an int, got {type(i).__name__}")
        if not -self._k <= i < self._k:
            raise IndexError(f"episode position {i} out of range for a memory of {self._k} episodes")
        return int(i) % self._k

    def episode_slice(self, i: int) -> slice:
        """The rows of episode i (position 0..k-1, negatives allowed) in the event arrays."""
        p = self._position(i)
        return slice(int(self._off[p]), int(self._off[p + 1]))

    def episode(self, i: int) -> Episode:
        """Episode i (by position 0..k-1, negatives allowed) as an :class:`Episode` (Eq 1)."""
        p = self._position(i)
        sl = self.episode_slice(p)
        ticks = self._ticks[sl]
        return Episode(
            observations=self._obs[sl],
            behaviors=self._beh[sl],
            rewards=self._rew[sl],
            goal=self._goals[p],
            goal_name=self._goal_names[p],
            reached=bool(self._reached[p]),
            ticks=None if ticks[0] == UNKNOWN_TICK else ticks,
        )

    def __len__(self) -> int:
        """k, the number of episodes."""
        return self._k

    def __iter__(self) -> Iterator[Episode]:
        for i in range(self._k):
            yield self.episode(i)

    def __repr__(self) -> str:
        where = "in memory" if self._store is None else str(self._store.path)
        return f"EpisodicMemory(m={self._m}, episodes={self._k}, events={self._n}, {where})"

    # ------------------------------------------------------------------ lifetime
    def _check_open(self) -> None:
        if self._closed:
            raise MemoryFileError(f"{self.path or 'in-memory store'}: memory is closed")

    def close(self) -> None:
        """Close the file (idempotent). The arrays stay readable; appending raises."""
        self._closed = True
        if self._store is not None:
            self._store.close()

    def __enter__(self) -> EpisodicMemory:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
