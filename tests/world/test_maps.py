"""Maps as data: the shipped maps load, the office has the properties the experiments need, and every
kind of bad map file gets its own MapError naming the file, the key and the problem."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w

from episodic_air.world.maps import MAPS, MapError, OfficeMap, load_map, map_from_dict, register_map

TINY: dict[str, Any] = {
    "name": "t",
    "wall_thickness": 0.1,
    "hallways": [{"name": "main", "x": [0.0, 10.0], "y": [-1.0, 1.0]}],
    "rooms": [
        {"number": 1, "x": [0.0, 4.0], "y": [1.0, 5.0], "door": {"center": [2.0, 1.0], "width": 1.0}},
        {"number": 2, "x": [6.0, 10.0], "y": [1.0, 5.0], "door": {"center": [8.0, 1.0], "width": 1.0}},
    ],
}


@pytest.mark.parametrize("name", sorted(MAPS.names()))
def test_every_shipped_map_loads(name: str) -> None:
    m = load_map(name)
    assert isinstance(m, OfficeMap)
    assert m.walls.ndim == 3 and m.walls.shape[1:] == (2, 2)
    for n, room in m.rooms.items():
        assert room.number == n and room.door.room == n
        assert m.room_at(*room.center) == n
        assert m.in_hallway(*room.door.outside(0.3))
        assert m.room_at(*room.door.inside(0.3)) == n


def test_office_has_what_the_experiments_need() -> None:
    m = load_map("office")
    assert len(m.rooms) >= 8
    assert len(m.hallways) >= 2  # a corridor junction
    assert all(abs(h.width - 2.0) < 1e-9 for h in m.hallways)
    assert all(d.width == 1.0 for d in m.doors.values())
    d8, d2 = m.door_of(8), m.door_of(2)
    assert abs(d8.center[0] - d2.center[0]) >= 20.0
    # at least 3 look-alike doors on the same wall line between them, identical rooms
    between = [
        d
        for n, d in m.doors.items()
        if n not in (8, 2)
        and d.center[1] == d8.center[1]
        and min(d8.center[0], d2.center[0]) < d.center[0] < max(d8.center[0], d2.center[0])
    ]
    assert len(between) >= 3
    sizes = {(r.xmax - r.xmin, r.ymax - r.ymin) for r in (m.rooms[n] for n in (2, 3, 4, 5, 6, 7, 8))}
    assert len(sizes) == 1


def test_queries() -> None:
    m = load_map("tiny")
    assert m.room_at(5.0, 0.0) is None and m.in_hallway(5.0, 0.0)
    assert m.room_at(2.0, 3.0) == 1 and not m.in_hallway(2.0, 3.0)
    assert m.room_at(0.1, 3.0, margin=0.25) is None
    assert m.room_at(20.0, 0.0) is None and not m.in_hallway(20.0, 0.0)
    assert m.hallway_point(1) == (2.0, 0.0)
    assert m.door_of(2).normal == (0.0, -1.0) and m.door_of(2).orientation == "horizontal"
    np.testing.assert_allclose(m.hallway_centerline, [[[0.0, 0.0], [10.0, 0.0]]])
    x0, y0, x1, y1 = m.bounds
    assert (x0, y0, x1, y1) == pytest.approx((-0.05, -1.05, 10.05, 5.05))
    # the door gap is open, the rest of the wall closed
    horiz = [w for w in m.walls if w[0, 1] == w[1, 1] == 1.0]
    covered = sorted((min(w[0, 0], w[1, 0]), max(w[0, 0], w[1, 0])) for w in horiz)
    assert covered == [(0.0, 1.5), (2.5, 7.5), (8.5, 10.0)]


def test_walls_do_not_overlap() -> None:
    m = load_map("office")
    for i, a in enumerate(m.walls):
        for b in m.walls[i + 1 :]:
            for axis in (0, 1):
                other = 1 - axis
                if a[0, other] == a[1, other] == b[0, other] == b[1, other]:  # collinear on this axis
                    lo = max(min(a[:, axis]), min(b[:, axis]))
                    hi = min(max(a[:, axis]), max(b[:, axis]))
                    assert hi <= lo + 1e-9


def _bad(mutate: Any) -> dict[str, Any]:
    d = copy.deepcopy(TINY)
    mutate(d)
    return d


def _set(path: list[Any], value: Any) -> Any:
    def f(d: dict[str, Any]) -> None:
        node: Any = d
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value

    return f


def _delete(path: list[Any]) -> Any:
    def f(d: dict[str, Any]) -> None:
        node: Any = d
        for k in path[:-1]:
            node = node[k]
        del node[path[-1]]

    return f


BAD_MAPS = {
    "overlapping rooms": (_set(["rooms", 1, "x"], [3.0, 7.0]), "rooms[1]", "overlaps room 1"),
    "room overlaps hallway": (_set(["rooms", 1, "y"], [0.5, 5.0]), "rooms[1]", "overlaps hallway"),
    "door not on a wall": (_set(["rooms", 0, "door", "center"], [2.0, 2.0]), "rooms[0].door.center", "not on a wall"),
    "door onto nothing": (_set(["rooms", 0, "door", "center"], [2.0, 5.0]), "rooms[0].door", "open onto a hallway"),
    "door too wide": (_set(["rooms", 0, "door", "width"], 4.0), "rooms[0].door", "does not fit"),
    "room without a door": (_delete(["rooms", 1, "door"]), "rooms[1].door", "has no door"),
    "unknown top key": (_set(["colour"], "red"), "colour", "unknown key"),
    "unknown room key": (_set(["rooms", 0, "label"], "lab"), "rooms[0].label", "unknown key"),
    "wrong type width": (_set(["rooms", 0, "door", "width"], "wide"), "rooms[0].door.width", "expected a number"),
    "wrong type bounds": (_set(["hallways", 0, "x"], 10.0), "hallways[0].x", "list of two numbers"),
    "wrong type number": (_set(["rooms", 0, "number"], "one"), "rooms[0].number", "positive integer"),
    "empty interval": (_set(["rooms", 0, "x"], [4.0, 0.0]), "rooms[0].x", "min < max"),
    "duplicate room": (_set(["rooms", 1, "number"], 1), "rooms[1].number", "defined twice"),
    "missing rooms": (_delete(["rooms"]), "rooms", "missing"),
    "obstacle on a wall": (
        _set(["obstacles"], [{"center": [3.9, 3.0], "size": [0.5, 0.5]}]),
        "obstacles[0]",
        "overlaps a wall",
    ),
    "obstacle outside": (
        _set(["obstacles"], [{"center": [5.0, 3.0], "size": [0.5, 0.5]}]),
        "obstacles[0].center",
        "outside the building",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_MAPS))
def test_bad_map_gets_its_own_error(case: str, tmp_path: Path) -> None:
    mutate, key, problem = BAD_MAPS[case]
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(_bad(mutate)))
    with pytest.raises(MapError) as err:
        load_map(path)
    msg = str(err.value)
    assert str(path) in msg and f"'{key}'" in msg and problem in msg, msg


def test_good_dict_parses_and_missing_file_and_bad_toml(tmp_path: Path) -> None:
    assert set(map_from_dict(copy.deepcopy(TINY)).rooms) == {1, 2}
    with pytest.raises(MapError, match="no such file"):
        load_map(tmp_path / "nope.toml")
    bad = tmp_path / "broken.toml"
    bad.write_text("[[rooms]\nnumber = ")
    with pytest.raises(MapError, match=r"broken\.toml.*not valid TOML"):
        load_map(bad)
    assert issubclass(MapError, ValueError)


def test_registry_raises_on_duplicates(tmp_path: Path) -> None:
    path = tmp_path / "mine.toml"
    path.write_text(tomli_w.dumps(TINY))
    with pytest.raises(ValueError, match="already registered"):
        register_map("office", path)
    register_map("test-mine", path)
    try:
        assert set(load_map("test-mine").rooms) == {1, 2}
    finally:
        MAPS.remove("test-mine")
    assert "test-mine" not in MAPS
    with pytest.raises(KeyError, match="unknown map 'test-mine'"):
        MAPS.remove("test-mine")
