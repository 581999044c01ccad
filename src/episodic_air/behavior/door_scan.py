"""Finding a room's door from a turn in place: the readings of a whole turn, in the building's frame.

A 15 deg sonar cone reads *through* a doorway only while the whole cone fits in the gap: a 0.8 m
door closer than some 3 m, a 1.5 m one closer than some 5.7 m, for a few degrees of turn per
sonar. One ring rarely shows it; a whole turn in place sweeps each of the 16 cones over it once.
:class:`DoorScan` keeps every reading of the turn as a beam in the building's frame (the heading
of :class:`~episodic_air.behavior.heading.HeadingTracker`, the sonar's place on the hull) and then:

1. **The room's walls** (Eq 1): for each of the frame's four directions ``n_k`` the walls of a
   rectangular room lie across it at a distance ``d_k``. Each beam within :data:`WALL_CONE_RAD`
   of ``n_k`` puts the wall at ``o . n_k + r cos(e)``, ``e`` the angle from ``n_k`` to the cone's
   nearest ray (the cone returns its nearest point), and ``d_k`` is the nearest distance many of
   them agree on from both sides of the robot's line to the wall (:func:`_mode`); ``inf`` where
   none do (a wall beyond the sonar's range).
2. **The readings through the walls** (Eq 2): the range a beam would read if the room were closed,
   ``r_hat = min_k (d_k - o . n_k) / cos(e_k)``, against what it read; ``r > r_hat +``
   :data:`THROUGH_M` looks through the wall it would have hit (a beam more oblique to it than
   :data:`OBLIQUE_RAD` never does).
3. **The door**: those readings grouped by the wall they pass and where along it they cross
   (gaps over :data:`CLUSTER_GAP_M` split groups; a group spread wider than any door,
   :data:`DOOR_SPAN_MAX_M`, looks past a nearer face, a box, not through a door; with no echo
   through any wall, the no-echo readings, a group holding :data:`NO_ECHO_SHARE` of the beams
   crossing there at least); the door is the group of most readings deeper than :data:`DEEP_M`,
   then of most readings (ties: deepest). Its bearing from the robot (frame) is that of the
   group's median crossing point.

Sensors and commands only: the frame comes from the sonar ring, the turn from the commands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from episodic_air.robot import N_SONARS, SONAR_BEAM_WIDTH, SONAR_MAX_RANGE, SONAR_POSES

__all__ = ["Door", "DoorScan"]

FloatArray = NDArray[np.float64]

WALL_CONE_RAD = math.radians(40.0)
"""Beams within this of a wall direction measure that wall's distance..."""
WALL_TOL_M = 0.08
"""...where many of them agree within this (sonar noise is 0.05 m)..."""
NEAR_PILE_SHARE = 0.4
"""...the nearest such pile with at least this share of the best pile's beams (:func:`_mode`)..."""
WALL_SHARE = 0.2
"""...and at least this share of all the beams toward the wall (a pile, not a coincidence of spread ones)..."""
WALL_STRADDLE_RAD = math.radians(2.0)
"""...from directions on both sides of the wall's normal, at least this far from it (the wall runs
across the robot's line to it; a box's face or a neighbour seen at one angle lies to one side)..."""
WALL_SIDE_SHARE = 0.1
"""...with at least this share of the pile's beams on each side."""
THROUGH_M = 0.6
"""A reading this much beyond the closed room's range looks through a wall (or past a door's jamb:
a cone whose nearest ray passes the door reads the wall beside it farther on)..."""
OBLIQUE_RAD = math.radians(60.0)
"""...unless its cone's nearest ray meets that wall more obliquely than this: there a degree of heading
moves the closed room's range by more than the scan's heading is good for (a beam 80 deg off a wall
0.5 m away reads it at 2.2 m with its nearest ray at 76 deg, at 2.9 m with it at 80)."""
CLUSTER_GAP_M = 0.35
"""Crossing points of through-readings farther apart than this along a wall are two openings."""
DEEP_M = 1.2
"""Through-readings this far beyond the closed room read the space beyond a door (a hallway is wider);
the group with most of them is the door, before the count of all its readings."""
DOOR_SPAN_MAX_M = 2.0
"""Through-readings whose crossings spread wider than this along the wall are not one door."""
NO_ECHO_SHARE = 0.25
"""Read as no echo beyond a wall, a door's group holds at least this share of the beams crossing the
wall where it does (dropouts, 2 % of readings, hold a few per cent)."""
MIN_READINGS = 2
"""Through-readings a door needs (one alone may be a spurious echo)."""
NARROWEST_DOOR_M = 0.7
"""The narrowest doorway the robot (0.44 m wide) is asked to pass: the gap :meth:`DoorScan.door_readings`
counts the beams of."""
_HALF_BEAM = SONAR_BEAM_WIDTH / 2.0
_FAR = SONAR_MAX_RANGE - 0.05


@dataclass(frozen=True)
class Door:
    """A door found by a scan: its bearing (rad, frame), the frame direction of its wall (a multiple
    of 90 deg), its distance (m) to the crossing point, and how many readings looked through it."""

    bearing: float
    wall_direction: float
    distance: float
    readings: int


def _mode(values: FloatArray, offsets: FloatArray) -> float:
    """The nearest distance that many beams agree on (within :data:`WALL_TOL_M`, at least
    :data:`NEAR_PILE_SHARE` as many as the best-agreed one and :data:`WALL_SHARE` of all ``values``)
    from both sides of the normal (``offsets`` from it beyond :data:`WALL_STRADDLE_RAD` either way,
    :data:`WALL_SIDE_SHARE` of them at least on each):
    the wall; ``inf`` when no pile is. Beams that meet another wall first spread, except those at
    one angle, which agree on one side only, as those on a box's face do; beams through a door near
    the robot (a wide one, or one just behind it) may agree on the space beyond more than on the
    door's own wall, which the jambs' beams still show nearer. A wall beyond the sonar's range shows
    no pile of its own."""
    order = np.argsort(values)
    v, a = values[order], offsets[order]
    count = np.searchsorted(v, v + WALL_TOL_M, side="right") - np.searchsorted(v, v - WALL_TOL_M, side="left")
    for i in np.flatnonzero(count >= max(NEAR_PILE_SHARE * count.max(), WALL_SHARE * v.size)):
        near = np.abs(v - v[i]) <= WALL_TOL_M
        side = min(int(np.sum(a[near] <= -WALL_STRADDLE_RAD)), int(np.sum(a[near] >= WALL_STRADDLE_RAD)))
        if side >= WALL_SIDE_SHARE * near.sum():
            return float(np.median(v[near]))
    return math.inf


class DoorScan:
    """The readings of a turn in place (see the module doc); :meth:`add` each tick, :meth:`door` at the end."""

    def __init__(self) -> None:
        self._origins: list[FloatArray] = []
        self._axes: list[FloatArray] = []
        self._ranges: list[FloatArray] = []

    def add(self, sonar: FloatArray, psi: float) -> None:
        """The ring read at heading ``psi`` (rad, frame), the robot standing where it started."""
        c, s = math.cos(psi), math.sin(psi)
        xy = SONAR_POSES[:, :2]
        self._origins.append(np.stack([c * xy[:, 0] - s * xy[:, 1], s * xy[:, 0] + c * xy[:, 1]], axis=1))
        self._axes.append(SONAR_POSES[:, 2] + psi)
        self._ranges.append(np.asarray(sonar, dtype=np.float64)[:N_SONARS].copy())

    @property
    def turned(self) -> int:
        """Rings added."""
        return len(self._ranges)

    def door_readings(self, distance: float) -> float:
        """About how many of the turn's readings fit their cone through a doorway :data:`NARROWEST_DOOR_M`
        wide ``distance`` m off, faced square: each sonar once a ring while its axis sweeps the angle the
        gap leaves beside the cone's footprint, ``(w - 2 r tan(beam / 2)) / r``."""
        if len(self._axes) < 2 or distance <= 0.0:
            return 0.0
        turn = abs(float(np.median(np.diff([a[0] for a in self._axes]))))
        window = (NARROWEST_DOOR_M - 2.0 * distance * math.tan(_HALF_BEAM)) / distance
        return N_SONARS * window / turn if turn > 0.0 and window > 0.0 else 0.0

    def _beams(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """Every beam of the turn: origin, axis, range; and for each frame direction the axis's offset
        from it, the angle to the cone's nearest ray, and the origin's projection on it."""
        o = np.concatenate(self._origins)
        ax = np.concatenate(self._axes)
        r = np.concatenate(self._ranges)
        normals = np.arange(4) * (math.pi / 2)
        off = (ax[None, :] - normals[:, None] + math.pi) % (2 * math.pi) - math.pi  # (4, n) axis from each normal
        e = np.maximum(np.abs(off) - _HALF_BEAM, 0.0)  # to the cone's nearest ray
        proj = o[None, :, 0] * np.cos(normals)[:, None] + o[None, :, 1] * np.sin(normals)[:, None]
        return o, ax, r, off, e, proj

    def walls(self) -> FloatArray:
        """The distance (m) from the turn's centre to the wall across each frame direction 0, 90, 180,
        270 deg (Eq 1); ``inf`` where no wall shows within the sonar's range."""
        d = np.full(4, np.inf)
        if not self._ranges:
            return d
        _, _, r, off, e, proj = self._beams()
        echo = r < _FAR
        for k in range(4):
            near = (np.abs(off[k]) <= WALL_CONE_RAD) & echo
            if near.sum() >= 3:
                d[k] = _mode(proj[k, near] + r[near] * np.cos(e[k, near]), off[k, near])  # Eq 1
        return d

    def door(self, walls: FloatArray | None = None) -> Door | None:
        """The door (see the module doc), or None when no group of readings looks through a wall;
        ``walls``: the room's walls as :meth:`walls` gives them, if known better (an earlier scan's)."""
        if not self._ranges:
            return None
        d = self.walls() if walls is None else np.asarray(walls, dtype=np.float64)
        if not np.isfinite(d).sum() >= 2:
            return None
        o, ax, r, off, e, proj = self._beams()
        normals = np.arange(4) * (math.pi / 2)
        echo = r < _FAR
        cos_e = np.cos(e)
        with np.errstate(divide="ignore", invalid="ignore"):
            r_k = np.where((cos_e > 0.05) & (np.abs(off) < math.pi / 2 - 0.05), (d[:, None] - proj) / cos_e, np.inf)
        r_k = np.where(r_k > 0, r_k, np.inf)
        k_hit = np.argmin(r_k, axis=0)
        beam = np.arange(r.shape[0])
        r_hat = r_k[k_hit, beam]  # Eq 2
        beyond = np.isfinite(r_hat) & (r > r_hat + THROUGH_M) & (e[k_hit, beam] <= OBLIQUE_RAD)
        through = beyond & echo  # (no echo: more often a dropout than a view)
        views_only = through.sum() >= MIN_READINGS
        if not views_only:
            through = beyond
        if through.sum() < MIN_READINGS:
            return None
        # where every beam's axis crosses the wall it meets, along that wall
        hit_x = o[:, 0] + np.where(np.isfinite(r_hat), r_hat, 0.0) * np.cos(ax)
        hit_y = o[:, 1] + np.where(np.isfinite(r_hat), r_hat, 0.0) * np.sin(ax)
        along_all = -hit_x * np.sin(normals[k_hit]) + hit_y * np.cos(normals[k_hit])
        # where each through-reading crosses the wall it passes, along that wall
        idx = np.flatnonzero(through)
        groups: list[tuple[int, float, list[int]]] = []
        for k in range(4):
            sel = idx[k_hit[idx] == k]
            if sel.size == 0:
                continue
            px = o[sel, 0] + r_hat[sel] * np.cos(ax[sel])
            py = o[sel, 1] + r_hat[sel] * np.sin(ax[sel])
            along = -px * math.sin(normals[k]) + py * math.cos(normals[k])
            order = np.argsort(along)
            runs: list[list[int]] = [[int(order[0])]]
            for a, b in zip(order[:-1], order[1:], strict=True):
                if along[b] - along[a] > CLUSTER_GAP_M:
                    runs.append([])
                runs[-1].append(int(b))
            for run in runs:
                # a beam that looks through fits its whole cone in the gap: crossings spread wider than
                # any door are beams past a nearer face (a box, a jog of the wall), not through a door
                if np.ptp(along[run]) > DOOR_SPAN_MAX_M:
                    continue
                if not views_only:
                    # no echo beyond: a door, or dropouts -- which strike a share of the beams there
                    # as small as anywhere, where a door takes most of those whose cones fit it
                    lo, hi = float(along[run].min()), float(along[run].max())
                    there = np.isfinite(r_hat) & (k_hit == k) & (along_all >= lo) & (along_all <= hi)
                    if len(run) < NO_ECHO_SHARE * there.sum():
                        continue
                groups.append((k, float(np.median(along[run])), [int(sel[i]) for i in run]))
        groups = [g for g in groups if len(g[2]) >= MIN_READINGS]
        if not groups:
            return None
        depth = r - r_hat
        # a group that reads the space beyond (a hallway) beats one that only reads a little past a
        # nearer face (a box before the wall, the wall beside a door's jamb)
        k, along_c, members = max(groups, key=lambda g: (int(np.sum(depth[g[2]] > DEEP_M)), len(g[2]),
                                                         float(np.max(depth[g[2]]))))
        n = normals[k]
        x = d[k] * math.cos(n) - along_c * math.sin(n)
        y = d[k] * math.sin(n) + along_c * math.cos(n)
        return Door(math.atan2(y, x), float(n), math.hypot(x, y), len(members))
