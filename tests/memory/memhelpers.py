"""Helpers shared by the memory-layer tests (imported as ``memhelpers``; a unique name, unlike conftest)."""

from __future__ import annotations

import hashlib
import sqlite3
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.memory import Episode, EpisodicMemory


def random_episode(
    rng: np.random.Generator, m: int, n: int | None = None, name: str = "", timed: bool = False
) -> Episode:
    """An episode with n events (random 1..12 if None) of m sensors; values span many magnitudes.

    ``timed`` gives it ticks (non-decreasing, repeats possible), drawn after everything else so the
    rest of the episode is the same either way."""
    n = int(rng.integers(1, 13)) if n is None else n
    obs = rng.normal(size=(n, m)) * 10.0 ** rng.integers(-3, 4, size=(n, m))
    behaviors = rng.integers(0, 7, size=n)
    rewards = rng.normal(size=n)
    goal = rng.uniform(0.0, 5.0, size=m)
    goal_name = name or f"goal-{int(rng.integers(100))}"
    reached = bool(rng.integers(2))
    ticks = np.cumsum(rng.integers(0, 30, size=n)) if timed else None
    return Episode(observations=obs, behaviors=behaviors, rewards=rewards, goal=goal, goal_name=goal_name,
                   reached=reached, ticks=ticks)


def sha256(path: Path) -> str:
    """The sha256 of a file's bytes."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def make_episode(m: int, n: int | None = None, seed: int = 0, timed: bool = False) -> Episode:
    """A reproducible random episode (with ticks if ``timed``)."""
    return random_episode(np.random.default_rng(seed), m, n, timed=timed)


ARRAYS = ("observations", "behaviors", "rewards", "ticks", "offsets", "goals", "episode_ids", "reached")


def bits(a: np.ndarray) -> bytes:
    """The exact bytes of an array (bit-for-bit comparison, -0.0 and subnormals included)."""
    return np.ascontiguousarray(a).tobytes()


def snapshot(mem: EpisodicMemory) -> dict[str, Any]:
    """Copies of everything an EpisodicMemory exposes."""
    out: dict[str, Any] = {name: getattr(mem, name).copy() for name in ARRAYS}
    out.update(goal_names=mem.goal_names, table=mem.behaviors_table(), version=mem.version, k=len(mem))
    return out


def assert_same(a: dict[str, Any], b: dict[str, Any]) -> None:
    """Two snapshots are equal, arrays bit for bit."""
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
