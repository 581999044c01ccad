"""The floor under every path length: the shortest collision-free path on the map.

Every wall box and obstacle is grown by the robot's radius ``r`` into an octagon: the box pushed out
by ``r`` along each of its sides, with each corner cut by the chord of the quarter circle that the
exact grown shape (box + disc) has there. The octagon lies inside the exact grown shape, so the
shortest path around octagons is never longer than the exact shortest path for a disc robot: it is a
true lower bound, and within a few millimetres per corner of it. The path is the shortest path in the
visibility graph of the octagon corners (plus start and goal), by Dijkstra (``scipy.sparse.csgraph``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from episodic_air.world.maps import Obstacle, OfficeMap
from episodic_air.world.pioneer import ROBOT_RADIUS

__all__ = ["ShortestPath", "inflated_polygons", "leg_floor", "shortest_path", "shortest_path_between",
           "shortest_path_from"]

_SHRINK = 1e-7  # m: a path may touch a grown obstacle, not enter it


@dataclass(frozen=True)
class ShortestPath:
    """``length`` in m; ``polyline`` ``(K, 2)`` from start to goal."""

    length: float
    polyline: np.ndarray


def _grow(corners: np.ndarray, r: float) -> np.ndarray:
    """The octagon ``(8, 2)`` of a rectangle given by its 4 CCW corners, grown by ``r``."""
    out = []
    for k in range(4):
        p = corners[k]
        prev_dir = p - corners[k - 1]
        next_dir = corners[(k + 1) % 4] - p
        # outward normals of the edges meeting at p (CCW polygon: outward = right of the direction)
        n_prev = np.array([prev_dir[1], -prev_dir[0]]) / np.linalg.norm(prev_dir)
        n_next = np.array([next_dir[1], -next_dir[0]]) / np.linalg.norm(next_dir)
        out.append(p + r * n_prev)
        out.append(p + r * n_next)
    return np.array(out)


def inflated_polygons(
    office_map: OfficeMap, radius: float = ROBOT_RADIUS, extra_obstacles: Iterable[Obstacle] = ()
) -> np.ndarray:
    """Every wall box and obstacle grown by ``radius`` into a CCW octagon: ``(P, 8, 2)``."""
    b = office_map.wall_boxes()
    rects = [np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]) for x0, y0, x1, y1 in b]
    rects += [o.corners() for o in list(office_map.obstacles) + list(extra_obstacles)]
    return np.stack([_grow(c, radius) for c in rects])


def _halfplanes(polys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Outward unit normals ``(P, E, 2)`` and offsets ``(P, E)``: inside is ``n . p < c``."""
    e = np.roll(polys, -1, axis=1) - polys
    n = np.stack([e[..., 1], -e[..., 0]], axis=-1)
    norm = np.linalg.norm(n, axis=-1, keepdims=True)
    n = n / np.where(norm > 0, norm, 1.0)
    c = np.einsum("pei,pei->pe", n, polys) - _SHRINK
    return n, c


def _visible_from(a: np.ndarray, pts: np.ndarray, n: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Which segments ``a -> pts[j]`` miss the interior of every polygon (Cyrus-Beck clipping)."""
    d = pts - a  # (J, 2)
    num = c - np.einsum("pei,i->pe", n, a)  # (P, E): inside at t iff num - t * den > 0
    den = np.einsum("pei,ji->jpe", n, d)  # (J, P, E)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = num[None] / den
    t_lo = np.where(den < 0, t, -np.inf).max(axis=2)
    t_hi = np.where(den > 0, t, np.inf).min(axis=2)
    t_lo = np.maximum(t_lo, 0.0)
    t_hi = np.minimum(t_hi, 1.0)
    parallel_out = ((den == 0) & (num[None] <= 0)).any(axis=2)
    blocked = (t_lo < t_hi) & ~parallel_out
    return ~blocked.any(axis=1)


def _inside_any(pts: np.ndarray, n: np.ndarray, c: np.ndarray) -> np.ndarray:
    s = np.einsum("pei,ji->jpe", n, pts) - c[None]
    return (s < 0).all(axis=2).any(axis=1)


def shortest_path_between(
    office_map: OfficeMap,
    start: tuple[float, float],
    goal: tuple[float, float],
    radius: float = ROBOT_RADIUS,
    extra_obstacles: Iterable[Obstacle] = (),
) -> ShortestPath:
    """Shortest path for a disc of ``radius`` from ``start`` to ``goal`` (m); ``ValueError`` if none."""
    polys = inflated_polygons(office_map, radius, extra_obstacles)
    n, c = _halfplanes(polys)
    ends = np.array([start, goal], dtype=float)
    if _inside_any(ends, n, c).any():
        raise ValueError(f"start {start} or goal {goal} is within {radius} m of a wall or obstacle")
    corners = polys.reshape(-1, 2)
    corners = corners[~_inside_any(corners, n, c)]
    x0, y0, x1, y1 = office_map.bounds
    inb = (corners[:, 0] > x0) & (corners[:, 0] < x1) & (corners[:, 1] > y0) & (corners[:, 1] < y1)
    nodes = np.concatenate([ends, corners[inb]])
    rows, cols, weights = [], [], []
    for i in range(len(nodes) - 1):
        js = np.arange(i + 1, len(nodes))
        vis = _visible_from(nodes[i], nodes[js], n, c)
        js = js[vis]
        w = np.linalg.norm(nodes[js] - nodes[i], axis=1)
        keep = w > 0
        rows.append(np.full(keep.sum(), i))
        cols.append(js[keep])
        weights.append(w[keep])
    graph = csr_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(len(nodes),) * 2)
    dist, pred = dijkstra(graph, directed=False, indices=0, return_predecessors=True)
    if not math.isfinite(dist[1]):
        raise ValueError(f"no collision-free path from {start} to {goal} for radius {radius} m")
    path = [1]
    while path[-1] != 0:
        path.append(int(pred[path[-1]]))
    return ShortestPath(float(dist[1]), nodes[path[::-1]].copy())


def shortest_path(
    office_map: OfficeMap,
    start_room: int,
    goal_room: int,
    radius: float = ROBOT_RADIUS,
    extra_obstacles: Iterable[Obstacle] = (),
) -> ShortestPath:
    """Shortest collision-free path from the centre of ``start_room`` to the centre of ``goal_room``."""
    return shortest_path_between(
        office_map, office_map.rooms[start_room].center, office_map.rooms[goal_room].center, radius, extra_obstacles
    )


def shortest_path_from(
    office_map: OfficeMap,
    start: tuple[float, float],
    goal_room: int,
    radius: float = ROBOT_RADIUS,
    extra_obstacles: Iterable[Obstacle] = (),
) -> ShortestPath:
    """Shortest collision-free path from the point ``start`` (m) to the centre of ``goal_room``: the
    floor under a run that starts at a given pose (``episodic-air run --start``)."""
    return shortest_path_between(office_map, start, office_map.rooms[goal_room].center, radius, extra_obstacles)


def leg_floor(office_map: OfficeMap, start: Iterable[float], goal_room: int) -> float:
    """The floor under a leg's path length: the shortest collision-free path from where it started
    (``start``: its pose, ``(x, y, ...)``) to the goal room's centre (m). A leg that started within a
    robot radius of a wall is measured from there with a 5 cm radius instead (the nearest free point)."""
    x, y = list(start)[:2]
    try:
        return shortest_path_from(office_map, (x, y), goal_room).length
    except ValueError:
        return shortest_path_from(office_map, (x, y), goal_room, radius=0.05).length
