"""Synthetic data: sonar-like readings of a corridor with look-alike doors."""

from __future__ import annotations

import numpy as np


def corridor_readings(n: int, m: int = 32, rng: np.random.Generator | None = None, noise: float = 0.05) -> np.ndarray:
    """n events of m readings: 16 sonars (m) that see doors and walls, then 16 bumpers (0/1).

    The left and right sonars read 1 m of wall, or 3 m at a door every 7 events; the front sonars
    see the end of the corridor coming closer. Bumpers are silent. Like real episodes, events
    repeat with small differences (perceptual aliasing).
    """
    rng = rng or np.random.default_rng(0)
    obs = np.zeros((n, m))
    sonars = min(16, m)
    for i in range(n):
        door_left = i % 7 == 3
        door_right = i % 11 == 5
        row = np.full(sonars, 1.0)
        row[: sonars // 4] = 3.0 if door_left else 1.0
        row[sonars // 4 : sonars // 2] = max(5.0 - 0.02 * i, 0.3)
        row[sonars // 2 : 3 * sonars // 4] = 3.0 if door_right else 1.0
        row += rng.normal(0.0, noise, sonars)
        obs[i, :sonars] = np.clip(row, 0.0, 5.0)
    return obs


