"""Helpers shared by the memory-layer tests (imported as ``memhelpers``; a unique name, unlike conftest)."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from episodic_air.memory import Episode


def random_episode(rng: np.random.Generator, m: int, n: int | None = None, name: str = "") -> Episode:
    """An episode with n events (random 1..12 if None) of m sensors; values span many magnitudes."""
    n = int(rng.integers(1, 13)) if n is None else n
    obs = rng.normal(size=(n, m)) * 10.0 ** rng.integers(-3, 4, size=(n, m))
    return Episode(
        observations=obs,
        behaviors=rng.integers(0, 7, size=n),
        rewards=rng.normal(size=n),
        goal=rng.uniform(0.0, 5.0, size=m),
        goal_name=name or f"goal-{int(rng.integers(100))}",
        reached=bool(rng.integers(2)),
    )


def sha256(path: Path) -> str:
    """The sha256 of a file's bytes."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def make_episode(m: int, n: int | None = None, seed: int = 0) -> Episode:
    """A reproducible random episode."""
    return random_episode(np.random.default_rng(seed), m, n)
