"""Maps as data: a TOML description of an office building, parsed into an :class:`OfficeMap`.

A map file lists axis-aligned rectangles: **hallways** (free floor; overlapping hallways merge, which
makes corridor junctions) and numbered **rooms**, each with exactly one **door** on one of its sides
that opens onto a hallway; optionally **obstacles** (boxes). The walls are not written by hand: they are
the boundary between regions of different kind (room / hallway / outside, or two rooms), minus the door
gaps, so that a map cannot leak. Example::

    name = "tiny"
    wall_thickness = 0.1      # m
    wall_height = 0.5         # m

    [[hallways]]
    name = "main"
    x = [0.0, 10.0]           # m, [min, max]
    y = [-1.0, 1.0]

    [[rooms]]
    number = 1
    x = [0.0, 4.0]
    y = [1.0, 5.0]
    door = { center = [2.0, 1.0], width = 1.0 }

    [[obstacles]]
    center = [1.0, 4.0]
    size = [0.5, 0.5]         # m, full extents along the box's own axes
    yaw_deg = 0.0

Every mistake raises :class:`MapError` naming the file, the key and the problem.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Iterable
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.registry import Registry
from episodic_air.world.office_map import _EPS, Door, Hallway, MapError, Obstacle, OfficeMap, Room

__all__ = [
    "MAPS",
    "Door",
    "Hallway",
    "MapError",
    "MapRegistry",
    "Obstacle",
    "OfficeMap",
    "Room",
    "load_map",
    "map_from_dict",
    "register_map",
]

# --------------------------------------------------------------------------------------------- parsing

_TOP_KEYS = {"name", "description", "wall_thickness", "wall_height", "hallways", "rooms", "obstacles"}
_HALL_KEYS = {"name", "x", "y"}
_ROOM_KEYS = {"number", "x", "y", "door"}
_DOOR_KEYS = {"center", "width"}
_OBST_KEYS = {"center", "size", "yaw_deg"}


class _Ctx:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, problem: str) -> MapError:
        shown = key if key.isprintable() else repr(key)[1:-1]  # the message stays one line
        return MapError(f"map file {self.source}: key '{shown}': {problem}")


def _number(ctx: _Ctx, key: str, v: object, positive: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(float(v)):
        raise ctx.fail(key, f"expected a number, got {type(v).__name__} {v!r}")
    if positive and float(v) <= 0:
        raise ctx.fail(key, f"expected a positive number, got {v!r}")
    return float(v)


def _pair(ctx: _Ctx, key: str, v: object, increasing: bool = False) -> tuple[float, float]:
    if not isinstance(v, list) or len(v) != 2:
        raise ctx.fail(key, f"expected a list of two numbers, got {v!r}")
    a, b = _number(ctx, f"{key}[0]", v[0]), _number(ctx, f"{key}[1]", v[1])
    if increasing and not b > a + _EPS:
        raise ctx.fail(key, f"expected [min, max] with min < max, got {v!r}")
    return a, b


def _table(ctx: _Ctx, key: str, v: object, allowed: set[str], required: Iterable[str]) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise ctx.fail(key, f"expected a table, got {type(v).__name__}")
    def sub(k: str) -> str:
        return k if key == "<top>" else f"{key}.{k}"

    for k in v:
        if k not in allowed:
            raise ctx.fail(sub(k), f"unknown key (allowed: {', '.join(sorted(allowed))})")
    for k in required:
        if k not in v:
            raise ctx.fail(sub(k), "missing")
    return v


def _overlap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> bool:
    return a[0] < b[2] - _EPS and b[0] < a[2] - _EPS and a[1] < b[3] - _EPS and b[1] < a[3] - _EPS


def _merge(intervals: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for a, b in sorted(intervals):
        if out and a <= out[-1][1] + _EPS:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def _subtract(intervals: list[tuple[float, float]], holes: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out = intervals
    for h0, h1 in holes:
        nxt: list[tuple[float, float]] = []
        for a, b in out:
            if h1 <= a + _EPS or h0 >= b - _EPS:
                nxt.append((a, b))
                continue
            if h0 > a + _EPS:
                nxt.append((a, h0))
            if h1 < b - _EPS:
                nxt.append((h1, b))
        out = nxt
    return out


def map_from_dict(data: dict[str, Any], source: str = "<dict>") -> OfficeMap:
    """Build and validate an :class:`OfficeMap` from the parsed TOML table ``data``."""
    ctx = _Ctx(source)
    _table(ctx, "<top>", data, _TOP_KEYS, ["hallways", "rooms"])
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str):
        raise ctx.fail("name", f"expected a string, got {type(name).__name__}")
    thickness = _number(ctx, "wall_thickness", data.get("wall_thickness", 0.1), positive=True)
    height = _number(ctx, "wall_height", data.get("wall_height", 0.5), positive=True)

    # hallways
    if not isinstance(data["hallways"], list) or not data["hallways"]:
        raise ctx.fail("hallways", "expected a non-empty array of tables [[hallways]]")
    halls: list[Hallway] = []
    for i, h in enumerate(data["hallways"]):
        key = f"hallways[{i}]"
        _table(ctx, key, h, _HALL_KEYS, ["x", "y"])
        hx, hy = _pair(ctx, f"{key}.x", h["x"], True), _pair(ctx, f"{key}.y", h["y"], True)
        hname = h.get("name", f"hallway{i}")
        if not isinstance(hname, str):
            raise ctx.fail(f"{key}.name", f"expected a string, got {type(hname).__name__}")
        halls.append(Hallway(hname, hx[0], hx[1], hy[0], hy[1]))

    # rooms (door checked after the region grid exists)
    if not isinstance(data["rooms"], list) or not data["rooms"]:
        raise ctx.fail("rooms", "expected a non-empty array of tables [[rooms]]")
    raw_rooms: list[tuple[str, int, tuple[float, float, float, float], dict[str, Any]]] = []
    seen: set[int] = set()
    for i, r in enumerate(data["rooms"]):
        key = f"rooms[{i}]"
        _table(ctx, key, r, _ROOM_KEYS, ["number", "x", "y"])
        num = r["number"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise ctx.fail(f"{key}.number", f"expected a positive integer, got {num!r}")
        if num in seen:
            raise ctx.fail(f"{key}.number", f"room {num} defined twice")
        seen.add(num)
        rx, ry = _pair(ctx, f"{key}.x", r["x"], True), _pair(ctx, f"{key}.y", r["y"], True)
        if "door" not in r:
            raise ctx.fail(f"{key}.door", f"room {num} has no door")
        door = _table(ctx, f"{key}.door", r["door"], _DOOR_KEYS, ["center", "width"])
        raw_rooms.append((key, num, (rx[0], ry[0], rx[1], ry[1]), door))

    # overlaps: rooms never overlap anything (their walls would cross); hallways may merge
    for i, (ki, ni, bi, _) in enumerate(raw_rooms):
        for kj, nj, bj, _ in raw_rooms[i + 1 :]:
            if _overlap(bi, bj):
                raise ctx.fail(kj, f"room {nj} overlaps room {ni} (their walls would cross)")
        for h in halls:
            if _overlap(bi, (h.xmin, h.ymin, h.xmax, h.ymax)):
                raise ctx.fail(ki, f"room {ni} overlaps hallway '{h.name}' (their walls would cross)")

    # region grid: label each compressed cell (-1 outside, 0 hallway, n room n)
    xs = sorted({v for _, _, b, _ in raw_rooms for v in (b[0], b[2])} | {v for h in halls for v in (h.xmin, h.xmax)})
    ys = sorted({v for _, _, b, _ in raw_rooms for v in (b[1], b[3])} | {v for h in halls for v in (h.ymin, h.ymax)})

    def label(x: float, y: float) -> int:
        for _, n, b, _ in raw_rooms:
            if b[0] < x < b[2] and b[1] < y < b[3]:
                return n
        for h in halls:
            if h.xmin < x < h.xmax and h.ymin < y < h.ymax:
                return 0
        return -1

    cx = [(a + b) / 2 for a, b in zip(xs[:-1], xs[1:], strict=True)]
    cy = [(a + b) / 2 for a, b in zip(ys[:-1], ys[1:], strict=True)]
    grid = np.array([[label(x, y) for y in cy] for x in cx], dtype=int).reshape(len(cx), len(cy))

    def lab(i: int, j: int) -> int:
        return int(grid[i, j]) if 0 <= i < len(cx) and 0 <= j < len(cy) else -1

    # doors
    rooms: dict[int, Room] = {}
    holes_v: dict[float, list[tuple[float, float]]] = {}
    holes_h: dict[float, list[tuple[float, float]]] = {}
    for key, num, b, d in raw_rooms:
        dkey = f"{key}.door"
        center = _pair(ctx, f"{dkey}.center", d["center"])
        width = _number(ctx, f"{dkey}.width", d["width"], positive=True)
        x, y = center
        sides = []
        if abs(y - b[1]) < _EPS and b[0] - _EPS <= x <= b[2] + _EPS:
            sides.append(("horizontal", (0.0, -1.0), b[1], x, b[0], b[2]))
        if abs(y - b[3]) < _EPS and b[0] - _EPS <= x <= b[2] + _EPS:
            sides.append(("horizontal", (0.0, 1.0), b[3], x, b[0], b[2]))
        if abs(x - b[0]) < _EPS and b[1] - _EPS <= y <= b[3] + _EPS:
            sides.append(("vertical", (-1.0, 0.0), b[0], y, b[1], b[3]))
        if abs(x - b[2]) < _EPS and b[1] - _EPS <= y <= b[3] + _EPS:
            sides.append(("vertical", (1.0, 0.0), b[2], y, b[1], b[3]))
        if not sides:
            raise ctx.fail(f"{dkey}.center", f"door {list(center)} of room {num} is not on a wall of the room")
        orient, normal, line, along, lo, hi = sides[0]
        if len(sides) > 1 or along - width / 2 < lo + thickness - _EPS or along + width / 2 > hi - thickness + _EPS:
            raise ctx.fail(dkey, f"door of room {num} (width {width} m) does not fit on its wall (too near a corner)")
        # the far side of the whole opening must be hallway
        probe = 1e-3
        for t in np.linspace(along - width / 2 + 1e-3, along + width / 2 - 1e-3, 7):
            px, py = (t, line + normal[1] * probe) if orient == "horizontal" else (line + normal[0] * probe, t)
            if label(px, py) != 0:
                raise ctx.fail(dkey, f"door of room {num} does not open onto a hallway")
        the_door = Door(num, (x, y), width, orient, normal)
        holes = holes_h if orient == "horizontal" else holes_v
        holes.setdefault(line, []).append((along - width / 2, along + width / 2))
        rooms[num] = Room(num, b[0], b[2], b[1], b[3], the_door)

    # walls: boundary between cells of different label, minus door gaps
    segs: list[tuple[tuple[float, float], tuple[float, float]]] = []
    for i, xv in enumerate(xs):
        ivs = [(ys[j], ys[j + 1]) for j in range(len(cy)) if lab(i - 1, j) != lab(i, j)]
        for a, bb in _subtract(_merge(ivs), _merge(_near(holes_v, xv))):
            segs.append(((xv, a), (xv, bb)))
    for j, yv in enumerate(ys):
        ivs = [(xs[i], xs[i + 1]) for i in range(len(cx)) if lab(i, j - 1) != lab(i, j)]
        for a, bb in _subtract(_merge(ivs), _merge(_near(holes_h, yv))):
            segs.append(((a, yv), (bb, yv)))
    walls = np.array(segs, dtype=float).reshape(-1, 2, 2)

    # obstacles
    obstacles: list[Obstacle] = []
    raw_obst = data.get("obstacles", [])
    if not isinstance(raw_obst, list):
        raise ctx.fail("obstacles", "expected an array of tables [[obstacles]]")
    for i, o in enumerate(raw_obst):
        key = f"obstacles[{i}]"
        _table(ctx, key, o, _OBST_KEYS, ["center", "size"])
        c = _pair(ctx, f"{key}.center", o["center"])
        s = _pair(ctx, f"{key}.size", o["size"])
        if s[0] <= 0 or s[1] <= 0:
            raise ctx.fail(f"{key}.size", f"expected positive sizes, got {o['size']!r}")
        ob = Obstacle(c, s, math.radians(_number(ctx, f"{key}.yaw_deg", o.get("yaw_deg", 0.0))))
        if label(*c) < 0:
            raise ctx.fail(f"{key}.center", f"obstacle at {list(c)} is outside the building")
        if _obstacle_hits_walls(ob, walls, thickness):
            raise ctx.fail(key, f"obstacle at {list(c)} overlaps a wall")
        obstacles.append(ob)

    return OfficeMap(
        name, walls, dict(sorted(rooms.items())), tuple(halls), tuple(obstacles), thickness, height, source
    )


def _near(holes: dict[float, list[tuple[float, float]]], v: float) -> list[tuple[float, float]]:
    return [iv for k, lst in holes.items() if abs(k - v) < _EPS for iv in lst]


def _obstacle_hits_walls(ob: Obstacle, walls: np.ndarray, thickness: float) -> bool:
    """Separating-axis test of the obstacle box against every wall box."""
    poly = ob.corners()
    t = thickness / 2
    for (x0, y0), (x1, y1) in walls:
        bx0, bx1 = min(x0, x1) - (t if abs(x1 - x0) < _EPS else 0), max(x0, x1) + (t if abs(x1 - x0) < _EPS else 0)
        by0, by1 = min(y0, y1) - (t if abs(y1 - y0) < _EPS else 0), max(y0, y1) + (t if abs(y1 - y0) < _EPS else 0)
        box = np.array([[bx0, by0], [bx1, by0], [bx1, by1], [bx0, by1]])
        axes = [
            np.array([1.0, 0.0]),
            np.array([0.0, 1.0]),
            np.array([math.cos(ob.yaw), math.sin(ob.yaw)]),
            np.array([-math.sin(ob.yaw), math.cos(ob.yaw)]),
        ]
        if all((poly @ a).max() > (box @ a).min() + _EPS and (box @ a).max() > (poly @ a).min() + _EPS for a in axes):
            return True
    return False


# --------------------------------------------------------------------------------------------- registry


class MapRegistry(Registry[Callable[[], OfficeMap]]):
    """Map loaders by name; registering a name twice raises ``ValueError``."""

    kind = "map"
    duplicate_error = ValueError

    def register(self, name: str, loader: Callable[[], OfficeMap]) -> None:
        self._add(name, loader)


MAPS = MapRegistry()
"""Shipped (and user-registered) maps by name: ``MAPS[name]()`` loads one."""


def register_map(name: str, path: str | Path) -> None:
    """Register the map file ``path`` under ``name``; raises ``ValueError`` if the name is taken."""
    p = Path(path)
    MAPS.register(name, lambda: _load_file(p))


def _load_file(path: Path) -> OfficeMap:
    if not path.is_file():
        raise MapError(f"map file {path}: key '<file>': no such file")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise MapError(f"map file {path}: key '<toml>': not valid TOML ({exc})") from None
    except OSError as exc:  # no permission, ...
        raise MapError(f"map file {path}: key '<file>': cannot read ({exc.strerror or exc})") from None
    return map_from_dict(data, str(path))


def load_map(name_or_path: str | Path) -> OfficeMap:
    """Load a registered map by name (``"office"``) or a TOML file by path."""
    if isinstance(name_or_path, str) and name_or_path in MAPS:
        return MAPS[name_or_path]()
    return _load_file(Path(name_or_path))


def _register_shipped() -> None:
    root = resources.files("episodic_air") / "data" / "maps"
    for entry in sorted(root.iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".toml"):
            register_map(entry.name[: -len(".toml")], Path(str(entry)))


_register_shipped()
