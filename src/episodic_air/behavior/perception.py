"""Perceptual triggers: the sonar conditions that end a manoeuvre (Arkin's assemblage sequencing).

Each test reads the 16 sonar ranges only (ARIA order, :data:`~episodic_air.robot.SONAR_ANGLES`):
no pose, no map, no coordinates, so the same tests work in any building. They are written for
rooms and hallways whose walls are within the sonar's 5 m and whose openings are at least about
0.8 m wide (a doorway) -- the size of an opening is only ever compared with the walls beside it.

* :func:`openings` -- the openings seen on the whole ring: runs of neighbouring sonars that read at
  least ``depth`` farther than a sonar up to two places away (a doorway seen from a room; the view
  down a hallway), each with its heading and how deep it is.
* :func:`gap` -- the nearest echo on the left plus the nearest on the right: how wide the space
  the robot stands in is (a doorway, a hallway).
* :func:`side_open` -- both side sonars of one side (front and rear of the axle, 0.23 m apart)
  read far beyond the wall: an opening is level with the robot.
* :func:`front_range` -- what the two forward sonars (+-10 deg) agree on (their minimum, so that
  one dropout, which reads the maximum range, does not open a wall).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from episodic_air.robot import N_SONARS, SONAR_ANGLES

__all__ = [
    "FRONT",
    "FRONT_SECTOR",
    "LEFT_PAIR",
    "RIGHT_PAIR",
    "Opening",
    "front_range",
    "gap",
    "openings",
    "side_open",
    "side_range",
    "side_wall",
]

FloatArray = NDArray[np.float64]

FRONT = (3, 4)
"""The two forward sonars (+10 and -10 deg)."""
REAR = (11, 12)
"""The two rearward sonars (-170 and +170 deg)."""
FRONT_SECTOR = (2, 3, 4, 5)
"""The sonars that look ahead (+-30 and +-10 deg)."""
LEFT_PAIR = (0, 15)
"""The left side sonars (+90 deg), in front of and behind the axle."""
RIGHT_PAIR = (7, 8)
"""The right side sonars (-90 deg), in front of and behind the axle."""

# The ring in angular order (counter-clockwise from the rear): ARIA numbers the front sonars from
# left (+90) to right (-90) and the rear ones from right (-90) round the back to left (+90).
_RING = np.argsort(np.mod(SONAR_ANGLES + math.pi, 2 * math.pi))
_UNIT = np.stack([np.cos(SONAR_ANGLES), np.sin(SONAR_ANGLES)], axis=1)


@dataclass(frozen=True)
class Opening:
    """A run of open sonars: its heading (rad, robot frame, 0 = ahead, + = left) and depth (m)."""

    heading: float
    depth: float
    sonars: tuple[int, ...]


def openings(sonar: FloatArray, depth: float = 1.0) -> list[Opening]:
    """The openings on the whole ring, deepest first.

    A sonar is *open* when it reads at least ``depth`` (m) more than the nearest reading among the
    two sonars on either side of it in the ring; neighbouring open sonars form one opening, whose
    heading is the mean of their unit vectors weighted by how far each reads beyond that nearest
    reading, and whose depth is the largest such excess.
    """
    r = np.asarray(sonar, dtype=np.float64)[:N_SONARS][_RING]
    n = r.shape[0]
    near = np.minimum.reduce([np.roll(r, k) for k in (-2, -1, 1, 2)])
    excess = r - near
    is_open = excess >= depth
    if not is_open.any():
        return []
    if is_open.all():  # open all round: no wall to measure an opening against
        return []
    start = int(np.flatnonzero(~is_open)[0])  # walk the ring from a closed sonar, so runs do not wrap
    runs: list[list[int]] = []
    for k in range(1, n + 1):
        i = (start + k) % n
        if is_open[i]:
            if runs and runs[-1][-1] == (i - 1) % n:
                runs[-1].append(i)
            else:
                runs.append([i])
    out = []
    for run in runs:
        idx = _RING[run]
        w = excess[run]
        v = w @ _UNIT[idx]
        out.append(Opening(math.atan2(float(v[1]), float(v[0])), float(w.max()), tuple(int(i) for i in idx)))
    out.sort(key=lambda o: -o.depth)
    return out


LEFT_SIDE = (1, 0, 15, 14)
"""The sonars that look to the left (+50, +90 front, +90 rear, +130 deg)."""
RIGHT_SIDE = (6, 7, 8, 9)
"""The sonars that look to the right (-50, -90 front, -90 rear, -130 deg)."""


def gap(sonar: FloatArray) -> float:
    """The nearest echo on the left plus the nearest on the right (m): how wide the space the robot
    stands in is, whatever its heading (a doorway about 1 m less the robot's width, a hallway more)."""
    return float(min(sonar[i] for i in LEFT_SIDE) + min(sonar[i] for i in RIGHT_SIDE))



def side_open(sonar: FloatArray, side: str, wall: float, depth: float = 1.0) -> bool:
    """True when both side sonars of ``side`` (``left`` or ``right``) read at least ``depth`` (m) more
    than ``wall``, the distance at which that side's wall was seen: an opening is level with the axle."""
    pair = LEFT_PAIR if side == "left" else RIGHT_PAIR
    return bool(min(float(sonar[pair[0]]), float(sonar[pair[1]])) >= wall + depth)


def side_range(sonar: FloatArray, side: str) -> float:
    """The nearer of the two side sonars of ``side``."""
    pair = LEFT_PAIR if side == "left" else RIGHT_PAIR
    return min(float(sonar[pair[0]]), float(sonar[pair[1]]))


def side_wall(sonar: FloatArray, side: str) -> float:
    """How far the nearest echo on ``side`` is across the robot's axis (m): each of that side's four
    sonars (+-50, +-90 front and rear, +-130 deg) times |sin| of its bearing. Standing level with
    an opening, the two +-90 deg sonars look through it, but the diagonal ones still see the wall
    beside it."""
    idx = LEFT_SIDE if side == "left" else RIGHT_SIDE
    return float(min(float(sonar[i]) * abs(math.sin(float(SONAR_ANGLES[i]))) for i in idx))


def front_range(sonar: FloatArray) -> float:
    """The nearer of the two forward sonars (a dropout, read as the maximum range, never opens a wall)."""
    return min(float(sonar[FRONT[0]]), float(sonar[FRONT[1]]))
