"""What recorded an episode: the command line whose run reproduces it, stored with the episode.

A command wraps its work in ``with recorded_by("demo --seed 0 --demos 5"):``; every episode that a
memory file then stores with a provenance kind (:meth:`EpisodicMemory.provenance
<episodic_air.memory.store.EpisodicMemory.provenance>`) gets the origin ``"demo --seed 0 --demos 5,
demonstration 4"``: the command and the episode's number (1, 2, ...) among the episodes of its kind
that this run of the command stored. Running the command again (on the memory as it was, for AIR's
own runs) records the same episode again. ``numbered=False`` (a command that stores one episode:
``train``, ``run``) stores the command alone.

The origin is the caller's context (a :class:`contextvars.ContextVar`), not a global: threads and
nested blocks each see their own, and outside a block episodes are stored without one.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass, field

__all__ = ["next_origin", "recorded_by"]


@dataclass
class _Recorder:
    command: str
    numbered: bool
    counts: dict[str, int] = field(default_factory=dict)


_RECORDER: ContextVar[_Recorder | None] = ContextVar("episodic_air_recorder", default=None)


@contextmanager
def recorded_by(command: str, *, numbered: bool = True) -> Iterator[None]:
    """Inside the block, episodes stored with a provenance kind get the origin ``command`` (with their
    number among those of their kind when ``numbered``): see the module doc."""
    token = _RECORDER.set(_Recorder(str(command), numbered))
    try:
        yield
    finally:
        _RECORDER.reset(token)


def next_origin(kind: str) -> str | None:
    """The origin of the next episode of ``kind`` stored in this context (counting it), or None outside
    :func:`recorded_by`."""
    recorder = _RECORDER.get()
    if recorder is None:
        return None
    n = recorder.counts.get(kind, 0) + 1
    recorder.counts[kind] = n
    return f"{recorder.command}, {kind} {n}" if recorder.numbered else recorder.command
