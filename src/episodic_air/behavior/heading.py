"""The robot's heading in the building's frame, from the sonar ring and its own commands (no odometry).

Office buildings are rectilinear: their walls run along two perpendicular directions (the
*Manhattan world* of Coughlan and Yuille, 1999). The heading of the robot against that frame is
known, up to a multiple of 90 deg, from any ring that sees two or more points of one wall; the
turns the robot has commanded since (an efference copy, as :mod:`episodic_air.behavior.course`
keeps) say which multiple. :class:`HeadingTracker` combines the two, so a manoeuvre can turn "90
deg to the left of the hallway's axis" and stop there, whatever the hallway's width, the door's
width or the speed at which the drive really turns (the commands may be off by a third: a drive
scaled by 0.7-1.3 turns 63-117 deg for 90 commanded, well inside the 45 deg that tells one
multiple from the next).

**The frame from one ring** (:func:`frame_angle`). For each hypothesis theta of the frame's angle
in the robot frame (a grid over [-45, 45) deg), each echo is put where a 15 deg beam returns it
from a wall of that frame: the beam's nearest ray to the wall normal closest to its axis (the
nearest point of the cone, not the point on its axis: an oblique beam on the axis would read the
wall some 0.2-1 m too near), and its distance along that normal is taken. A wall is a set of
echoes at one distance along one normal; the score of theta is the number of echoes within
:data:`WALL_TOL_M` of the best-supported distance of each normal, softly weighted. The best theta
is refined by a parabola through its neighbours. Echoes at the maximum range (dropouts, open
views) are no points. Rings of the last few ticks, moved into the robot's present frame by its
commands (:class:`Ring` via :meth:`HeadingTracker.update`), add their echoes: a turn in place
sweeps the beams over the walls.

**Tracking** (:class:`HeadingTracker`). The heading ``psi`` (rad, counter-clockwise, 0 = the
robot's heading when the tracker was reset, snapped to the frame) advances by each commanded turn
and is then set to the multiple of 90 deg plus the measured frame offset nearest to it, when the
ring supports a measurement (:data:`MIN_SUPPORT` echoes on walls, standing out over the other
hypotheses by :data:`MIN_CONTRAST`) and the fit lies within
:data:`MAX_JUMP_RAD` (plus the drift since the last fit taken) of the commands' account: a fit
farther off is a mis-fit, not a slip of the commands. The commands also give ``position`` (the commanded
travel laid along the tracked heading, in the frame): a few metres' account of where the robot went,
for a manoeuvre that drives to a place it perceived.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from episodic_air.robot import CONTROL_DT, N_SONARS, SONAR_BEAM_WIDTH, SONAR_MAX_RANGE, SONAR_POSES

__all__ = ["HeadingTracker", "Ring", "frame_angle", "wrap"]

FloatArray = NDArray[np.float64]

WALL_TOL_M = 0.06
"""Echoes within this of one distance along a wall normal are on one wall (sonar noise is 0.05 m)."""
MIN_SUPPORT = 3.0
"""Support (pairs of echoes on one wall, at two tolerances) needed for a measurement of the frame..."""
MIN_CONTRAST = 2.0
"""...and at least this many times the median support over the coarse hypotheses. In open space (a
crossing of hallways, the middle of a wide room) every echo is a corner or a far wall's patch, and a
point seen from a moving robot lines up with other points along some normal whatever the hypothesis:
the support is spread over all of them, and its best is a coincidence of corners, not a wall. Along a
hallway or beside a room's wall the best hypothesis stands out. The value is the least at which the
ray-cast crossing of ``tests/behavior/test_frame_manoeuvres.py`` keeps the heading (checked on the
operator's runs of tuning buildings, ``docs/tuning/heading_contrast/``). Below the ratio the commands
keep the heading, as they do with too few echoes."""
COARSE_GRID = np.radians(np.arange(-45.0, 45.0, 2.0))
"""The hypotheses of the frame's angle, first 2 deg apart..."""
FINE_OFFSETS = np.radians(np.arange(-2.0, 2.01, 0.25))
"""...then 0.25 deg apart around the best, refined by a parabola."""
ACROSS_CONE_RAD = math.radians(35.0)
"""Beams within this of a direction measure the distance to a wall across it (:meth:`HeadingTracker.wall_across`)..."""
ACROSS_MIN_ECHOES = 3
"""...when at least this many agree on it..."""
NEAREST_SHARE = 0.4
"""...or, asked for the nearest wall, at least this share of the best-agreed distance's echoes."""
MAX_JUMP_RAD = math.radians(12.0)
"""A fit may move the heading by this much from the commands' account (the fit's own scatter)..."""
DRIFT_PER_TICK_RAD = math.radians(3.0)
"""...plus this per measurement since the last fit taken (a turn at the full 10 deg a tick on a drive
off by a third)."""
MEMORY_TICKS = 6
"""Rings of this many past ticks, moved by the commands, join the present one."""
_HALF_BEAM = SONAR_BEAM_WIDTH / 2.0
_FAR = SONAR_MAX_RANGE - 0.05


def wrap(a: float) -> float:
    """``a`` (rad) in [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@dataclass
class Ring:
    """One ring's echoes in the robot's present frame: beam origins ``(n, 2)``, axes and ranges ``(n,)``."""

    origins: FloatArray
    axes: FloatArray
    ranges: FloatArray

    @classmethod
    def of(cls, sonar: FloatArray) -> Ring:
        """The echoes of a 16-sonar reading in the robot's frame (readings at the maximum range dropped)."""
        r = np.asarray(sonar, dtype=np.float64)[:N_SONARS]
        keep = r < _FAR
        return cls(SONAR_POSES[keep, :2].copy(), SONAR_POSES[keep, 2].copy(), r[keep].copy())

    def moved(self, dx: float, dy: float, dyaw: float) -> Ring:
        """This ring seen from a frame that moved by ``(dx, dy)`` (m, in this frame) and turned by ``dyaw``."""
        c, s = math.cos(dyaw), math.sin(dyaw)
        rel = self.origins - np.array([dx, dy])
        origins = np.stack([c * rel[:, 0] + s * rel[:, 1], -s * rel[:, 0] + c * rel[:, 1]], axis=1)
        return Ring(origins, self.axes - dyaw, self.ranges)


def _concat(rings: list[Ring]) -> Ring:
    return Ring(np.concatenate([r.origins for r in rings]), np.concatenate([r.axes for r in rings]),
                np.concatenate([r.ranges for r in rings]))


def _scores(ring: Ring, grid: FloatArray) -> FloatArray:
    """The support of each frame hypothesis in ``grid``: pairs of echoes on one wall (see the module doc)."""
    # the wall normal of the hypothesis nearest each beam axis: theta + k * 90 deg
    delta = (grid[:, None] - ring.axes[None, :] + math.pi / 4) % (math.pi / 2) - math.pi / 4  # (G, n): within 45 deg
    normal = ring.axes[None, :] + delta
    ray = ring.axes[None, :] + np.clip(delta, -_HALF_BEAM, _HALF_BEAM)  # the cone's ray nearest that normal
    px = ring.origins[None, :, 0] + ring.ranges[None, :] * np.cos(ray)
    py = ring.origins[None, :, 1] + ring.ranges[None, :] * np.sin(ray)
    dist = px * np.cos(normal) + py * np.sin(normal)  # distance of the echo along its wall normal (< 5 m)
    k = np.round((normal - grid[:, None]) / (math.pi / 2)).astype(np.int64) % 4  # which of the four normals
    # one sorted key per hypothesis: normal first, then distance; pairs closer than the tolerance are on one wall
    g, n = dist.shape
    key = np.sort(k * 16.0 + dist + 64.0 * np.arange(g)[:, None], axis=1).ravel()
    out = np.zeros(g)
    for tol in (WALL_TOL_M / 2.0, WALL_TOL_M):  # two widths: a smoother peak to refine
        above = np.searchsorted(key, key + tol, side="right") - np.arange(g * n) - 1
        out += above.reshape(g, n).sum(axis=1)
    return out / 2.0


def _best(ring: Ring, grid: FloatArray) -> tuple[float, float, float]:
    """The best hypothesis of ``grid`` (refined by a parabola), its support and the median support."""
    s = _scores(ring, grid)
    i = int(np.argmax(s))
    lo, hi = s[i - 1] if i > 0 else s[i], s[i + 1] if i + 1 < s.shape[0] else s[i]
    den = lo - 2.0 * s[i] + hi
    shift = 0.5 * (lo - hi) / den if den < -1e-9 else 0.0
    step = float(grid[1] - grid[0])
    return float(grid[i]) + max(-0.5, min(0.5, shift)) * step, float(s[i]), float(np.median(s))


def frame_angle(ring: Ring) -> tuple[float, float] | None:
    """The angle (rad, in [-45, 45) deg) of the building's frame in the robot frame, and its support
    (pairs of echoes on one wall); None when that is below :data:`MIN_SUPPORT` or does not stand out
    over the other hypotheses (:data:`MIN_CONTRAST`)."""
    if ring.ranges.shape[0] < 3:
        return None
    coarse, _, median = _best(ring, COARSE_GRID)
    theta, support, _ = _best(ring, coarse + FINE_OFFSETS)
    if support < MIN_SUPPORT or support < MIN_CONTRAST * median:
        return None
    return (theta + math.pi / 4) % (math.pi / 2) - math.pi / 4, support


class HeadingTracker:
    """The heading in the building's frame, tracked through the robot's commands (see the module doc).

    :meth:`advance` every tick (cheap: the commands and the ring memory); :meth:`measure` when a
    manoeuvre needs the heading (the frame fit, some 0.3 ms)."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        """Forget everything: the heading starts at 0, and the first measurement snaps it to the frame."""
        self.psi = 0.0
        self.measured = False  # whether a ring has yet supported a fit of the frame
        self.position = np.zeros(2)  # where the commands put the robot since the reset (m, the frame of psi)
        self._unfitted = 0  # measurements since the last fit was taken
        self._rings: deque[Ring] = deque(maxlen=MEMORY_TICKS)

    def advance(self, sonar: FloatArray, v: float = 0.0, omega: float = 0.0) -> None:
        """Move the past rings and the heading by the command ``(v, omega)`` sent since the last
        reading, and add ``sonar``, the reading that followed it."""
        dyaw = omega * CONTROL_DT
        if self._rings and (v or omega):
            dx, dy = v * CONTROL_DT * math.cos(dyaw / 2.0), v * CONTROL_DT * math.sin(dyaw / 2.0)
            self._rings = deque((r.moved(dx, dy, dyaw) for r in self._rings), maxlen=MEMORY_TICKS)
        self._rings.append(Ring.of(sonar))
        mid = self.psi + dyaw / 2.0
        self.position = self.position + v * CONTROL_DT * np.array([math.cos(mid), math.sin(mid)])
        self.psi += dyaw

    def measure(self) -> float:
        """The heading (rad) after fitting the frame to the remembered rings (the commands alone when
        they support no fit)."""
        found = frame_angle(_concat(list(self._rings))) if self._rings else None
        if found is not None:
            # the robot's heading in the frame is minus the frame's angle in the robot's, up to 90 deg
            base = -found[0]
            k = round((self.psi - base) / (math.pi / 2))
            fitted = base + k * math.pi / 2
            # a fit that moves the heading by more than the commands can have drifted since the last one
            # is a mis-fit (a doorway's jambs, a ring of few walls): the commands are kept
            if not self.measured or abs(fitted - self.psi) <= MAX_JUMP_RAD + DRIFT_PER_TICK_RAD * self._unfitted:
                self.psi = fitted
                self.measured = True
                self._unfitted = 0
                return self.psi
        self._unfitted += 1
        return self.psi

    @staticmethod
    def snapped(psi: float) -> float:
        """The frame direction (a multiple of 90 deg) nearest ``psi``."""
        return float(round(psi / (math.pi / 2)) * math.pi / 2)

    def wall_across(self, direction: float, nearest: bool = False) -> float | None:
        """The distance (m) along the frame direction ``direction`` (rad, the frame of :attr:`psi`) to
        a wall across it, from the remembered rings: the distance most of the echoes within
        :data:`ACROSS_CONE_RAD` of that direction agree on (their cones' nearest rays to it), or
        None when fewer than :data:`ACROSS_MIN_ECHOES` agree (open that way). ``nearest``: the
        nearest distance that at least :data:`NEAREST_SHARE` as many agree on (a wall with a door
        in it, whose jambs' echoes are fewer than those of the room seen through it)."""
        if not self._rings:
            return None
        ring = _concat(list(self._rings))
        rel = direction - self.psi  # the direction in the robot's frame
        off = np.angle(np.exp(1j * (ring.axes - rel)))
        near = np.abs(off) <= ACROSS_CONE_RAD
        if near.sum() < ACROSS_MIN_ECHOES:
            return None
        e = np.maximum(np.abs(off[near]) - _HALF_BEAM, 0.0)
        o = ring.origins[near]
        along = o[:, 0] * math.cos(rel) + o[:, 1] * math.sin(rel) + ring.ranges[near] * np.cos(e)
        v = np.sort(along)
        count = np.searchsorted(v, v + WALL_TOL_M, side="right") - np.searchsorted(v, v - WALL_TOL_M, side="left")
        if count.max() < ACROSS_MIN_ECHOES:
            return None
        if nearest:
            i = int(np.flatnonzero(count >= max(ACROSS_MIN_ECHOES, NEAREST_SHARE * count.max()))[0])
            return float(np.median(v[np.abs(v - v[i]) <= WALL_TOL_M]))
        return float(np.median(v[count == count.max()]))
