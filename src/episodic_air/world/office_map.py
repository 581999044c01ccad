"""The building a map file describes: rooms, their doors, hallways, boxes and the derived walls.

These are plain frozen dataclasses in metres; :mod:`episodic_air.world.maps` parses a TOML file into
an :class:`OfficeMap` and checks it (every mistake is a :class:`MapError`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from episodic_air.errors import EpisodicAirError

__all__ = ["Door", "Hallway", "MapError", "Obstacle", "OfficeMap", "Room"]

_EPS = 1e-6


class MapError(EpisodicAirError):
    """A map file is wrong; the message names the file, the key and the problem."""


@dataclass(frozen=True)
class Door:
    """An opening in a room's wall, onto a hallway.

    ``center`` lies on the wall line; ``orientation`` is the direction of the wall it cuts
    (``"horizontal"``: a wall along x, ``"vertical"``: along y); ``normal`` is the unit vector
    pointing out of the room into the hallway.
    """

    room: int
    center: tuple[float, float]
    width: float
    orientation: str
    normal: tuple[float, float]

    def inside(self, depth: float) -> tuple[float, float]:
        """The point ``depth`` metres from the door centre into its room."""
        return (self.center[0] - depth * self.normal[0], self.center[1] - depth * self.normal[1])

    def outside(self, depth: float) -> tuple[float, float]:
        """The point ``depth`` metres from the door centre out into the hallway."""
        return (self.center[0] + depth * self.normal[0], self.center[1] + depth * self.normal[1])

    @property
    def jambs(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """The two ends of the opening."""
        h = self.width / 2.0
        if self.orientation == "horizontal":
            return ((self.center[0] - h, self.center[1]), (self.center[0] + h, self.center[1]))
        return ((self.center[0], self.center[1] - h), (self.center[0], self.center[1] + h))


@dataclass(frozen=True)
class Room:
    """A numbered rectangular room ``[xmin, xmax] x [ymin, ymax]`` (wall centre lines) with one door."""

    number: int
    xmin: float
    xmax: float
    ymin: float
    ymax: float
    door: Door

    @property
    def center(self) -> tuple[float, float]:
        """The centre of the rectangle."""
        return ((self.xmin + self.xmax) / 2.0, (self.ymin + self.ymax) / 2.0)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)``."""
        return (self.xmin, self.ymin, self.xmax, self.ymax)

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        """True when ``(x, y)`` is strictly inside the room, at least ``margin`` m from its walls."""
        return (self.xmin + margin < x < self.xmax - margin) and (self.ymin + margin < y < self.ymax - margin)


@dataclass(frozen=True)
class Hallway:
    """A rectangle of corridor floor; ``centerline`` runs along its long axis, ``(2, 2)`` metres."""

    name: str
    xmin: float
    xmax: float
    ymin: float
    ymax: float

    @property
    def centerline(self) -> np.ndarray:
        """The segment along the middle of the long axis, ``[[x0, y0], [x1, y1]]``."""
        cx, cy = (self.xmin + self.xmax) / 2.0, (self.ymin + self.ymax) / 2.0
        if self.xmax - self.xmin >= self.ymax - self.ymin:
            return np.array([[self.xmin, cy], [self.xmax, cy]])
        return np.array([[cx, self.ymin], [cx, self.ymax]])

    @property
    def width(self) -> float:
        """The short side, m."""
        return min(self.xmax - self.xmin, self.ymax - self.ymin)

    def contains(self, x: float, y: float) -> bool:
        """True when ``(x, y)`` is inside the rectangle (closed)."""
        return (self.xmin <= x <= self.xmax) and (self.ymin <= y <= self.ymax)


@dataclass(frozen=True)
class Obstacle:
    """A box standing on the floor: centre (m), full size along its own axes (m), yaw (rad)."""

    center: tuple[float, float]
    size: tuple[float, float]
    yaw: float = 0.0

    def corners(self) -> np.ndarray:
        """The four corners in the plane, counter-clockwise, ``(4, 2)``."""
        hx, hy = self.size[0] / 2.0, self.size[1] / 2.0
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        rot = np.array([[c, -s], [s, c]])
        return local @ rot.T + np.asarray(self.center)


@dataclass(frozen=True)
class OfficeMap:
    """A parsed building. ``walls`` are centre-line segments ``(W, 2, 2)`` in metres, axis-aligned."""

    name: str
    walls: np.ndarray
    rooms: dict[int, Room]
    hallways: tuple[Hallway, ...]
    obstacles: tuple[Obstacle, ...]
    wall_thickness: float = 0.1
    wall_height: float = 0.5
    source: str = "<dict>"

    @property
    def doors(self) -> dict[int, Door]:
        """Door of each room, by room number."""
        return {n: r.door for n, r in self.rooms.items()}

    def door_of(self, room: int) -> Door:
        """The door of room ``room``; ``KeyError`` when there is no such room."""
        return self.rooms[room].door

    @property
    def hallway_centerline(self) -> np.ndarray:
        """Centre lines of the hallway rectangles, ``(H, 2, 2)``."""
        return np.stack([h.centerline for h in self.hallways])

    def room_at(self, x: float, y: float, margin: float = 0.0) -> int | None:
        """Number of the room containing ``(x, y)`` (``margin`` m inside its walls), ``None`` elsewhere."""
        for n, r in self.rooms.items():
            if r.contains(x, y, margin):
                return n
        return None

    def in_hallway(self, x: float, y: float) -> bool:
        """True when ``(x, y)`` is on hallway floor (and not in a room)."""
        return self.room_at(x, y) is None and any(h.contains(x, y) for h in self.hallways)

    def hallway_point(self, room: int) -> tuple[float, float]:
        """Where the line out of ``room``'s door meets the centre line of the hallway it opens onto."""
        door = self.door_of(room)
        probe = door.outside(0.05)
        for h in self.hallways:
            if h.contains(*probe):
                if door.orientation == "horizontal":
                    return (door.center[0], (h.ymin + h.ymax) / 2.0)
                return ((h.xmin + h.xmax) / 2.0, door.center[1])
        return door.outside(1.0)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of all walls, including their thickness."""
        w = self.walls.reshape(-1, 2)
        t = self.wall_thickness / 2.0
        return (float(w[:, 0].min() - t), float(w[:, 1].min() - t), float(w[:, 0].max() + t), float(w[:, 1].max() + t))

    def wall_boxes(self) -> np.ndarray:
        """Each wall as an axis-aligned box ``(W, 4)``: ``xmin, ymin, xmax, ymax`` (thickness included)."""
        t = self.wall_thickness / 2.0
        x0 = np.minimum(self.walls[:, 0, 0], self.walls[:, 1, 0])
        x1 = np.maximum(self.walls[:, 0, 0], self.walls[:, 1, 0])
        y0 = np.minimum(self.walls[:, 0, 1], self.walls[:, 1, 1])
        y1 = np.maximum(self.walls[:, 0, 1], self.walls[:, 1, 1])
        vertical = np.abs(x1 - x0) < _EPS
        return np.stack(
            [
                np.where(vertical, x0 - t, x0),
                np.where(vertical, y0, y0 - t),
                np.where(vertical, x1 + t, x1),
                np.where(vertical, y1, y1 + t),
            ],
            axis=1,
        )
