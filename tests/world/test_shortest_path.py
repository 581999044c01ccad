"""The path-length floor against a hand-computed case, and its properties on the office."""

from __future__ import annotations

import math

import numpy as np
import pytest

from episodic_air.world.maps import Obstacle, load_map
from episodic_air.world.shortest_path import inflated_polygons, shortest_path, shortest_path_between


def test_tiny_map_by_hand() -> None:
    """Rooms 1 and 2 of ``tiny``: centres (2, 3) and (8, 3), 1 m doors centred at x = 2 and x = 8 in the
    wall y = 1 (0.1 m thick). Grown by r = 0.25, the wall between the doors spans x in [2.25, 7.75],
    y in [0.7, 1.3] with its corners cut from (2.25, 0.95) to (2.5, 0.7) and from (7.5, 0.7) to (7.75, 0.95).
    The taut path: (2, 3) -> (2.25, 0.95) -> (2.5, 0.7) -> (7.5, 0.7) -> (7.75, 0.95) -> (8, 3);
    the first leg clears the far jamb corner (2.25, 1.05) since at y = 1.05 it is at x = 2 + 0.25 * 1.95 / 2.05.
    """
    p = shortest_path(load_map("tiny"), 1, 2)
    expected = 2 * math.hypot(0.25, 2.05) + 2 * math.hypot(0.25, 0.25) + 5.0
    assert p.length == pytest.approx(expected, abs=1e-9)
    np.testing.assert_allclose(p.polyline, [[2, 3], [2.25, 0.95], [2.5, 0.7], [7.5, 0.7], [7.75, 0.95], [8, 3]])
    assert p.length == pytest.approx(np.linalg.norm(np.diff(p.polyline, axis=0), axis=1).sum())


def test_octagons_are_inside_the_exact_grown_shape() -> None:
    polys = inflated_polygons(load_map("tiny"), 0.25)
    b = load_map("tiny").wall_boxes()
    for poly, (x0, y0, x1, y1) in zip(polys, b, strict=True):
        dx = np.maximum(np.maximum(x0 - poly[:, 0], poly[:, 0] - x1), 0)
        dy = np.maximum(np.maximum(y0 - poly[:, 1], poly[:, 1] - y1), 0)
        np.testing.assert_allclose(np.hypot(dx, dy), 0.25)  # every vertex on the boundary of box + disc


def test_office_route_8_to_2() -> None:
    m = load_map("office")
    p = shortest_path(m, 8, 2)
    assert p.length >= 20.0
    assert p.length == pytest.approx(29.8375, abs=1e-3)
    hall = p.polyline[(p.polyline[:, 1] < 1.0)]
    passed = [n for n, d in m.doors.items() if d.center[1] == 1.0 and hall[:, 0].min() < d.center[0] < hall[:, 0].max()]
    assert len([n for n in passed if n not in (8, 2)]) >= 3
    # symmetric and reversible
    assert shortest_path(m, 2, 8).length == pytest.approx(p.length)
    assert shortest_path(m, 8, 9).length > math.dist(m.rooms[8].center, m.rooms[9].center)


def test_same_room_is_a_straight_line_and_obstacles_lengthen() -> None:
    m = load_map("tiny")
    p = shortest_path_between(m, (1.0, 2.0), (3.0, 4.0))
    assert p.length == pytest.approx(math.dist((1.0, 2.0), (3.0, 4.0)))
    base = shortest_path(m, 1, 2).length
    box = (Obstacle((5.0, 0.3), (1.0, 1.0)),)
    assert shortest_path(m, 1, 2, extra_obstacles=box).length > base + 0.1
    with pytest.raises(ValueError, match="within"):
        shortest_path_between(m, (0.1, 3.0), (8.0, 3.0))
    with pytest.raises(ValueError, match="no collision-free path"):
        shortest_path(m, 1, 2, extra_obstacles=(Obstacle((5.0, 0.0), (1.0, 1.9)),))
