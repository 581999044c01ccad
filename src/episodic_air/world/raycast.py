"""A plain numpy ray caster against 2-D line segments: the independent check of the MuJoCo sonar.

It knows nothing of MuJoCo. :func:`map_segments` turns a map into segments, either the wall centre
lines (``outline=False``) or the outlines of the wall boxes as MuJoCo sees them (``outline=True``,
the default), plus the obstacle outlines.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from episodic_air.world.maps import Obstacle, OfficeMap
from episodic_air.world.pioneer import SONAR_BEAM_WIDTH, SONAR_MAX_RANGE, SONAR_RAYS, sonar_rays_world

__all__ = ["box_segments", "cast_rays", "map_segments", "sonar_scan"]


def cast_rays(origins: np.ndarray, directions: np.ndarray, segments: np.ndarray, max_range: float) -> np.ndarray:
    """Distance along each ray to the nearest segment, capped at ``max_range``.

    ``origins`` and ``directions`` are ``(N, 2)`` (directions need not be unit; the distance is in units
    of ``|direction|``); ``segments`` is ``(S, 2, 2)``. Returns ``(N,)``.
    """
    o = np.asarray(origins, dtype=float)[:, None, :]
    d = np.asarray(directions, dtype=float)[:, None, :]
    p = segments[None, :, 0, :]
    e = segments[None, :, 1, :] - p
    w = p - o
    denom = d[..., 0] * e[..., 1] - d[..., 1] * e[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * e[..., 1] - w[..., 1] * e[..., 0]) / denom
        u = (w[..., 0] * d[..., 1] - w[..., 1] * d[..., 0]) / denom
    ok = (np.abs(denom) > 1e-12) & (t >= 0.0) & (u >= -1e-12) & (u <= 1.0 + 1e-12)
    t = np.where(ok, t, np.inf)
    return np.minimum(t.min(axis=1), max_range) if t.shape[1] else np.full(o.shape[0], max_range)


def box_segments(corners: np.ndarray) -> np.ndarray:
    """The 4 edges of each quadrilateral ``(B, 4, 2)`` as segments ``(4B, 2, 2)``."""
    nxt = np.roll(corners, -1, axis=1)
    return np.stack([corners, nxt], axis=2).reshape(-1, 2, 2)


def map_segments(office_map: OfficeMap, outline: bool = True, extra_obstacles: Iterable[Obstacle] = ()) -> np.ndarray:
    """Segments of the walls (box outlines, or centre lines if ``outline`` is False) and obstacles."""
    parts = []
    if outline:
        b = office_map.wall_boxes()
        corners = np.stack([b[:, [0, 1]], b[:, [2, 1]], b[:, [2, 3]], b[:, [0, 3]]], axis=1)
        parts.append(box_segments(corners))
    else:
        parts.append(office_map.walls.astype(float))
    obs = list(office_map.obstacles) + list(extra_obstacles)
    if obs:
        parts.append(box_segments(np.stack([o.corners() for o in obs])))
    return np.concatenate(parts, axis=0)


def sonar_scan(
    segments: np.ndarray,
    pose: tuple[float, float, float] | np.ndarray,
    max_range: float = SONAR_MAX_RANGE,
    rays: int = SONAR_RAYS,
    beam: float = SONAR_BEAM_WIDTH,
) -> np.ndarray:
    """The 16 noiseless sonar ranges (m) at ``pose``: nearest hit over each beam's rays."""
    origins, dirs = sonar_rays_world(pose, rays, beam)
    n, k = dirs.shape[:2]
    dist = cast_rays(np.repeat(origins, k, axis=0), dirs.reshape(-1, 2), segments, max_range)
    return dist.reshape(n, k).min(axis=1)
