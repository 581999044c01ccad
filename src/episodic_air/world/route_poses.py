"""Start poses on the hallway part of a demonstrated route: where a kidnapped robot is put down.

The ``kidnapped`` condition of the evaluation starts AIR anywhere along a route it
was taught, facing the way the demonstrations drove there. A route's hallway part is its centre line,
an ``(N, 2)`` polyline in metres from the start door's hallway point to the goal door's, through the
junctions it turns at (:func:`episodic_air.planner.hallway_route`). :func:`kidnapped_pose` draws a
point uniformly by arc length on it (away from both ends by
``end_margin_m``), offsets it sideways by up to ``lateral_m`` and faces it along its segment, the
direction of travel, up to ``yaw_jitter_deg`` off. The randomness is the caller's generator.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Pose", "arc_length_along", "kidnapped_pose"]

Pose = tuple[float, float, float]
"""``(x, y, yaw)``: metres, metres, radians in ``[-pi, pi)``."""


def _polyline(points: ArrayLike) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 2:
        raise ValueError(f"polyline: expected an (N, 2) array of points with N >= 2, got shape {p.shape}")
    if not np.isfinite(p).all():
        raise ValueError("polyline: expected finite coordinates, got NaN or inf")
    return p


def kidnapped_pose(
    polyline: ArrayLike,
    rng: np.random.Generator,
    *,
    lateral_m: float = 0.2,
    yaw_jitter_deg: float = 10.0,
    end_margin_m: float = 1.0,
) -> Pose:
    """A random pose on ``polyline`` facing along it (the direction of travel).

    The arc length ``s`` is uniform on ``[end_margin_m, L - end_margin_m]`` (``L`` the polyline's
    length), the point at ``s`` is moved by ``u ~ U(-lateral_m, lateral_m)`` along the segment's left
    normal, and the heading is the segment's direction plus ``U(-yaw_jitter_deg, yaw_jitter_deg)``.
    Zero-length segments are skipped. Raises ``ValueError`` on a malformed polyline, negative
    offsets, or a polyline no longer than ``2 * end_margin_m``.
    """
    p = _polyline(polyline)
    for name, value in (("lateral_m", lateral_m), ("yaw_jitter_deg", yaw_jitter_deg), ("end_margin_m", end_margin_m)):
        if not (math.isfinite(value) and value >= 0.0):
            raise ValueError(f"kidnapped_pose: {name}: expected a finite number >= 0, got {value!r}")
    seg = np.diff(p, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    keep = lengths > 1e-9
    seg, lengths, origins = seg[keep], lengths[keep], p[:-1][keep]
    total = float(lengths.sum())
    if total <= 2.0 * end_margin_m:
        raise ValueError(
            f"kidnapped_pose: polyline: expected a length > 2 * end_margin_m = {2.0 * end_margin_m:g} m, "
            f"got {total:g} m"
        )
    s = float(rng.uniform(end_margin_m, total - end_margin_m))
    cum = np.concatenate(([0.0], np.cumsum(lengths)))
    k = min(int(np.searchsorted(cum, s, side="right")) - 1, lengths.size - 1)
    direction = seg[k] / lengths[k]
    normal = np.array([-direction[1], direction[0]])  # the left of the direction of travel
    point = origins[k] + (s - cum[k]) * direction + float(rng.uniform(-lateral_m, lateral_m)) * normal
    yaw = math.atan2(direction[1], direction[0]) + math.radians(float(rng.uniform(-yaw_jitter_deg, yaw_jitter_deg)))
    yaw = (yaw + math.pi) % (2.0 * math.pi) - math.pi
    return (float(point[0]), float(point[1]), float(yaw))


def arc_length_along(polyline: ArrayLike, point: ArrayLike) -> tuple[float, float]:
    """``(s, d)``: the arc length of ``point``'s nearest point on ``polyline`` and its distance to it (m).

    How far along a route a pose is, wherever it stands beside the centre line: ground truth for
    "how far ahead or behind" one position on a route is of another. Zero-length segments are skipped.
    """
    p = _polyline(polyline)
    q = np.asarray(point, dtype=np.float64).reshape(-1)[:2]
    seg = np.diff(p, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    keep = lengths > 1e-9
    seg, lengths, origins = seg[keep], lengths[keep], p[:-1][keep]
    cum = np.concatenate(([0.0], np.cumsum(lengths)))[:-1]
    t = np.clip(np.einsum("ij,ij->i", q - origins, seg) / lengths**2, 0.0, 1.0)
    nearest = origins + t[:, None] * seg
    dist = np.hypot(*(nearest - q).T)
    k = int(np.argmin(dist))
    return float(cum[k] + t[k] * lengths[k]), float(dist[k])
