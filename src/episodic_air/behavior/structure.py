"""A perceptual schema that reads the local structure of the building from the sonar ring.

From the 16 ranges of the Pioneer's ring (ARIA order, :data:`~episodic_air.robot.SONAR_POSES`) and,
optionally, the last few rings moved into the current robot frame by the commanded motion
(:class:`ScanMemory`, an efference copy: no odometry, no pose, no map), :func:`perceive` returns a
:class:`Structure`: the walls as lines, the hallway's axis, width and the robot's offset from its
centre line, the openings (doors, branches, corners) with bearing, width and depth, the distance to
a wall across the hallway ahead (a dead end, the far wall of a T or an L) and the free range ahead.
Robot frame throughout: origin at the drive axle, x ahead, y to the left, angles counter-clockwise.

Method
------
*Beam model (Eq 1).* A sonar at ``s`` with heading ``theta`` and a cone of half-width
``beta`` = 7.5 deg returns the nearest point of its cone. Against a line with unit normal ``n``
(pointing from the robot to the line, angle ``psi``) at perpendicular distance ``d`` the nearest ray
is the one closest to ``n``, off it by ``e = max(|wrap(psi - theta)| - beta, 0)``, so a reading ``r``
puts the line at::

    d = n . s + r cos(e)                                              (Eq 1)

(the sonar's axis ray would give ``n . s + r cos(psi - theta)``, short by up to ~0.15 m at 40 deg:
the width bias of a fit on axis points). Readings at the maximum range are no echo: not points.

*Walls (Eq 2).* A Hough transform over (line angle ``phi``, signed offset ``rho``): for every
candidate angle (5 deg steps over 180 deg) each return votes at its Eq 1 offset, the side taken
from the sign of its axis point's projection on the normal, into 0.1 m bins with linear
interpolation. The strongest cell gives a wall's angle and offset; a fine sweep of the angle
(0.25 deg steps over +-3 deg) minimises the truncated squared spread of the Eq 1 offsets of its
inliers::

    phi* = argmin_phi sum_i min((d_i(phi) - m(phi))^2, tau^2),  tau = 0.15 m                 (Eq 2)

where ``m(phi)`` is the mean offset of the returns within ``2 tau`` of the cell, re-centred once on
those within ``tau``; the wall is ``m(phi*)``. Its inliers leave the pool and the
next strongest line is taken, up to :data:`MAX_WALLS` lines of at least :data:`MIN_SUPPORT` returns.

*Hallway (Eq 3).* The best supported pair of walls parallel within :data:`PARALLEL_TOL` on opposite
sides of the robot, :data:`MIN_WIDTH` to :data:`MAX_WIDTH` apart; their common angle is swept
again (0.1 deg steps over +-2 deg) for the least within-side squared spread of both walls' Eq 1
offsets, the two-parallel-lines fit::

    phi* = argmin_phi sum_{side} sum_{i in side} (d_i(phi) - mean_side d(phi))^2              (Eq 3)

``width = d_left + d_right`` and ``offset = (d_right - d_left) / 2`` (+ when the robot is left of
the centre line, left taken facing along ``axis``).

*Openings (Eq 4).* Each wall's line is cut into 0.1 m cells and every ray of every cone (the
simulator's :data:`~episodic_air.robot.SONAR_RAYS` rays) that meets the line in view (not grazing,
its foot not behind another wall's line) is judged by the nearest-echo model: a ray that meets the
line more than ``tau`` before the reading passed it, so its cell is *free* (weight 2 for a finite
echo, 1 for no echo: a dropout reads the maximum range, never a finite echo beyond a wall); a ray
that meets it at the reading's range (within ``tau``) may have made the echo, whose weight 1 is
shared among such rays (those whose cell no reading saw through first). A cell is *wall* where its
echo weight is at least 0.5 and a quarter of its free weight. A gap is a run of free cells between
wall cells (bridging up to three cells without evidence) with a free weight of at least
:data:`MIN_GAP_WEIGHT` (one dropout is no door) and a reading :data:`DEPTH_MIN` beyond the line (or,
seen at a glancing angle, twice that weight and twice that far along its ray). Each edge lies
midway between the gap's outermost free cell (inner bound) and the nearest wall cell beyond it
(outer bound), or at another wall's crossing when that lies between them (a corner); a side with
neither is open::

    edge = (inner + outer) / 2  or  the crossing,   width = edge_hi - edge_lo,
    bearing = atan2 of the point midway between the edges on the line                       (Eq 4)

The same evidence vets the lines: a line that readings pass through over more than twice as much of
its own extent as they meet it is no wall. A wall whose returns lie behind another wall's line is
seen through that wall's openings: only its part behind that line is in view, and it does not
bound that wall's gaps.

Accuracy (measured by ``python tests/behavior/test_structure.py``, which prints these figures; rings
of the project's ray caster with 0.05 m noise and 2 % dropouts; the tests assert them with margins)
--------------------------------------------------------------------------------------------------
* Straight hallways 1.6-3.5 m wide, heading +-40 deg, offset up to 0.35 m from a wall, one ring
  (300 poses): axis error median 0.25 deg, 95th percentile 0.83 deg; width error median 0.014 m,
  95th percentile 0.042 m (Eq 1 leaves no cone bias to calibrate); offset error median 0.008 m; a
  hallway found on 98.7 % of poses. No opening on a plain hallway: 0 of 300 single rings, 3 % of
  200 poses with 4 rings driven at 0.3 m/s.
* A door 0.8-1.5 m wide beside the robot (its centre within +-0.5 m of level, heading +-20 deg),
  4 rings driven at 0.3 m/s: found on 85 % of poses, bearing error median 4.7 deg, width error
  median 0.18 m. From a single ring about 65 %.
* L and T ahead (the branch's near corner 1-2 m ahead), 4 rings: the branch on its side found on
  74 % (L) and 59 % (T, both branches) of poses, bearing error median 2 deg; other openings are
  often reported on the hallway's walls near a junction (only 24 % of L poses show none but the
  branch). A dead end 1.5-3.5 m ahead: no opening on the hallway's walls on 98 % of poses, the end
  wall found on 71 %, its distance within 0.03 m (median).
* Rooms 3-7 m by 3-6 m, a door anywhere on one wall, turning in place at 60 deg/s (8 rings): the
  door found on 81 % of poses, bearing error median 1 deg.
* Time per call (processor time, numpy, on the shared 2-core development machine): about 1.3 ms
  for one ring, 1.8 ms with 4 kept rings, 2.1 ms with 8.

Limits
------
Specular sonar (real walls at a glancing angle return nothing) is not modelled by the ray caster;
the memory assumes the robot moved as commanded (wheel slip, a blocked robot or a lagging drive
smear the older rings; keep ``k`` small). Lines need three returns from two sonars spread 0.25 m:
a wall seen by one sonar is not reported, and walls beyond about 4.5 m are rarely seen. Openings are
found only in a reported wall; a door seen from far off at a glancing angle reads as a gap of
unknown width, and near a junction the hallway's walls often show openings that are the junction
seen at a glancing angle. Boxes read as short walls. A room 4.5 m wide or less can read as a
hallway. ``kind`` is a width class only. At 1.3-2 ms per call on the development machine it is
above the 1 ms per call aimed at.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from episodic_air.robot import (
    CONTROL_DT,
    MAX_OMEGA,
    MAX_V,
    N_SONARS,
    SONAR_BEAM_WIDTH,
    SONAR_MAX_RANGE,
    SONAR_POSES,
    SONAR_RAYS,
)

__all__ = [
    "DEPTH_MIN",
    "MAX_WALLS",
    "MAX_WIDTH",
    "MIN_SUPPORT",
    "MIN_WIDTH",
    "PARALLEL_TOL",
    "Opening",
    "ScanMemory",
    "Structure",
    "Wall",
    "perceive",
]

FloatArray = NDArray[np.float64]

MAX_WALLS = 6
"""Lines extracted from one set of returns."""
MIN_SUPPORT = 3
"""Returns a line needs to be a wall."""
MIN_EXTENT = 0.25
"""The spread (m) of a wall's returns along it."""
MAX_RMS = 0.075
"""The largest spread (m) of a wall's returns about its line (the sonar noise is 0.05 m)."""
TAU = 0.15
"""Inlier band of a line (m): three times the sonar noise."""
PARALLEL_TOL = math.radians(8.0)
"""Two walls closer in angle than this are parallel (a hallway's pair)."""
MIN_WIDTH = 0.8
"""The narrowest hallway (m, wall to wall)."""
MAX_WIDTH = 4.5
"""The widest hallway (m): two parallel walls farther apart are a room."""
DEPTH_MIN = 0.5
"""A reading this far (m, along its ray) beyond where its ray meets a wall's line looks through it."""
MIN_GAP_WEIGHT = 2
"""Evidence a gap needs: a finite echo through a wall counts 2, a no-echo reading 1."""
DOOR_MAX = 1.55
"""A gap bounded on both sides and at most this wide (m) is a ``"door"``; wider, a ``"branch"`` (a width
class only: a door and a narrow branch differ by what lies beyond, which one ring does not tell)."""

_HALF_BEAM = SONAR_BEAM_WIDTH / 2.0
_NO_ECHO = SONAR_MAX_RANGE - 0.15  # a no-echo reading plus noise, clipped at the maximum, reads above
_COARSE = np.deg2rad(np.arange(0.0, 180.0, 5.0))
_FINE = np.deg2rad(np.arange(-3.0, 3.0001, 0.25))
_CANDIDATE_BAND = 0.6  # m about a Hough cell: the returns a fine sweep of +-3 deg can bring onto its line
_PAIR_FINE = np.deg2rad(np.arange(-2.0, 2.0001, 0.1))
_BIN = 0.1
_NBINS = int(round(2 * (SONAR_MAX_RANGE + 0.5) / _BIN)) + 2
_RAY_OFFSETS = np.linspace(-_HALF_BEAM, _HALF_BEAM, SONAR_RAYS)
_CELL = 0.1
_SNAP = 0.15  # m: a crossing this far past the echoes beyond a gap still ends it
_HALF_SPAN = SONAR_MAX_RANGE + 1.0
_NCELLS = int(round(2 * _HALF_SPAN / _CELL))
_GRAZING = math.radians(80.0)  # a ray this far off a line's normal still tells it passed the line
_COS_GRAZING = math.cos(_GRAZING)
_COS_FIT = math.cos(math.radians(80.0))  # a return this far off a line's normal does not place it (Eq 1)
_COS_HALF, _SIN_HALF = math.cos(_HALF_BEAM), math.sin(_HALF_BEAM)


@dataclass(frozen=True)
class Wall:
    """A wall seen as a line: its direction ``angle`` (rad, robot frame, in (-pi/2, pi/2]), its
    perpendicular ``distance`` from the axle (m), ``normal`` the bearing (rad, (-pi, pi]) of the foot
    of that perpendicular, ``side`` +1 when that foot is left of the heading (``sin(normal) >= 0``) and
    -1 right, ``support`` the returns on it, ``extent`` the positions (m) of its first and last return
    along ``angle``'s direction, measured from the foot, and ``rms`` their spread about the line (m)."""

    angle: float
    distance: float
    normal: float
    side: int
    support: int
    extent: tuple[float, float]
    rms: float


@dataclass(frozen=True)
class Opening:
    """A gap in a wall: the ``bearing`` (rad, robot frame, 0 ahead, + left) and ``distance`` (m) of its
    centre, its ``width`` along the wall (m; None when a side is not bounded: the wall just ends),
    ``depth`` how far beyond the wall's line the sonar saw through it (m; 5 m readings count as
    their range), ``kind`` ``"door"`` (bounded, at most :data:`DOOR_MAX` wide), ``"branch"`` (bounded,
    wider) or ``"open"`` (unbounded), and ``wall`` the index of the wall in :attr:`Structure.walls`."""

    bearing: float
    distance: float
    width: float | None
    depth: float
    kind: str
    wall: int


@dataclass(frozen=True)
class Structure:
    """The local structure (see the module doc). ``axis`` (rad, (-pi/2, pi/2], 0 = the robot faces along
    the hallway), ``width`` (m, wall to wall) and ``offset`` (m, + left of the centre line facing along
    ``axis``) are None when no hallway pair is seen; ``end`` is the distance (m) along ``axis``'s
    direction to a wall across the hallway (a dead end, the far wall of a T or L), None when none is
    seen; ``ahead`` is the free range straight ahead of the axle (m, at most the sonar's range);
    ``hallway`` the indices of the hallway's two walls (left, right) in ``walls``."""

    walls: tuple[Wall, ...]
    axis: float | None
    width: float | None
    offset: float | None
    openings: tuple[Opening, ...]
    ahead: float
    end: float | None
    hallway: tuple[int, int] | None


class ScanMemory:
    """The last ``k`` rings, each as its sonars' positions, headings and ranges moved into the current
    robot frame by the commanded motion (an efference copy).

    :meth:`push` takes the ring read now and the command ``(v, omega)`` that drove the robot since the
    previous ring (clipped as the drive clips it), integrated as a constant-velocity arc over
    :data:`~episodic_air.robot.CONTROL_DT` (Eq 5)::

        dtheta = omega dt,  dx = v sin(dtheta) / omega,  dy = v (1 - cos(dtheta)) / omega       (Eq 5)
    """

    def __init__(self, k: int = 6, dt: float = CONTROL_DT) -> None:
        if k < 1:
            raise ValueError(f"ScanMemory: k must be >= 1, got {k}")
        self.k = int(k)
        self.dt = float(dt)
        self._rings: deque[tuple[FloatArray, FloatArray, FloatArray]] = deque(maxlen=self.k)

    def reset(self) -> None:
        """Forget every ring."""
        self._rings.clear()

    def __len__(self) -> int:
        return len(self._rings)

    def push(self, sonar: FloatArray, v: float, omega: float) -> None:
        """Move the kept rings by the command ``(v, omega)`` (Eq 5), then keep ``sonar`` (16 ranges)."""
        r = _ring(sonar)
        v = min(max(float(v), -MAX_V), MAX_V)
        w = min(max(float(omega), -MAX_OMEGA), MAX_OMEGA)
        dth = w * self.dt
        if abs(w) < 1e-9:
            dx, dy = v * self.dt, 0.0
        else:
            dx, dy = v * math.sin(dth) / w, v * (1.0 - math.cos(dth)) / w
        if self._rings and (dx != 0.0 or dy != 0.0 or dth != 0.0):
            c, s = math.cos(dth), math.sin(dth)
            moved = []
            for pos, head, rng in self._rings:
                px, py = pos[:, 0] - dx, pos[:, 1] - dy
                new = np.stack([c * px + s * py, -s * px + c * py], axis=1)
                moved.append((new, head - dth, rng))
            self._rings = deque(moved, maxlen=self.k)
        self._rings.append((SONAR_POSES[:, :2].copy(), SONAR_POSES[:, 2].copy(), r))

    def rings(self) -> list[tuple[FloatArray, FloatArray, FloatArray]]:
        """The kept rings, oldest first: ``(positions (16, 2), headings (16,), ranges (16,))`` each."""
        return list(self._rings)


def _ring(sonar: FloatArray) -> FloatArray:
    r = np.asarray(sonar, dtype=np.float64)
    if r.ndim != 1 or r.shape[0] < N_SONARS:
        raise ValueError(f"sonar: expected at least {N_SONARS} ranges, got shape {r.shape}")
    return np.array(r[:N_SONARS], dtype=np.float64)


def _wrap(a: FloatArray | float) -> FloatArray:
    return np.asarray((np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi, dtype=np.float64)


def _line_angle(phi: float) -> float:
    """``phi`` as a line direction in (-pi/2, pi/2]."""
    a = (phi + math.pi / 2.0) % math.pi - math.pi / 2.0
    return math.pi / 2.0 if a <= -math.pi / 2.0 + 1e-12 else a


def _offsets(phi: FloatArray, pos: FloatArray, head: FloatArray, rng: FloatArray) -> FloatArray:
    """Signed Eq 1 offsets ``(A, N)`` of the returns for the line angles ``phi`` ``(A,)`` (NaN where the
    cone cannot reach a line on the return's side)."""
    nx, ny = -np.sin(phi)[:, None], np.cos(phi)[:, None]
    ns = nx * pos[None, :, 0] + ny * pos[None, :, 1]
    ux, uy = np.cos(head), np.sin(head)
    nu = nx * ux[None, :] + ny * uy[None, :]
    axis_proj = ns + rng[None, :] * nu
    sign = np.where(axis_proj >= 0.0, 1.0, -1.0)
    cos_dev = np.minimum(sign * nu, 1.0)  # cos of the angle between the heading and the normal on its side
    sin_dev = np.sqrt(np.maximum(1.0 - cos_dev * cos_dev, 0.0))
    # cos(e) of Eq 1: cos(dev - beta) outside the half-beam, 1 inside it
    cos_e = np.where(cos_dev >= _COS_HALF, 1.0, cos_dev * _COS_HALF + sin_dev * _SIN_HALF)
    d = sign * ns + rng[None, :] * cos_e
    return np.where(cos_dev > _COS_FIT, sign * d, np.nan)


def _fit_line(pos: FloatArray, head: FloatArray, rng: FloatArray, phi0: float,
              rho0: float) -> tuple[float, float, NDArray[np.bool_], FloatArray]:
    """Eq 2: the fine angle, the mean signed offset of the returns within ``TAU`` of the line, which
    returns those are, and every return's Eq 1 offset at that angle."""
    phis = phi0 + _FINE
    off = _offsets(phis, pos, head, rng)
    centre = np.full(phis.shape[0], rho0)
    band = 2.0 * TAU
    for _ in range(2):  # re-centre the band on its mean, then narrow it to the inlier band
        near = np.abs(off - centre[:, None]) < band
        cnt = near.sum(axis=1)
        centre = np.where(cnt > 0, np.where(near, off, 0.0).sum(axis=1) / np.maximum(cnt, 1), centre)
        band = TAU
    res2 = np.where(near, (off - centre[:, None]) ** 2, TAU**2)
    cost = np.minimum(res2, TAU**2).sum(axis=1)  # Eq 2: outside the band every return costs tau^2
    k = int(np.argmin(np.where(cnt >= MIN_SUPPORT, cost, np.inf)))
    return float(phis[k]), float(centre[k]), near[k], off[k]


def _walls(pos: FloatArray, head: FloatArray, rng: FloatArray,
           sonar: NDArray[np.int64]) -> list[tuple[float, float, NDArray[np.bool_], float, float, float]]:
    """Sequential Hough extraction (Eq 2): ``(phi, signed offset, inlier mask, rms, first, last)`` per
    line (``first``, ``last``: its returns' extreme positions along ``phi``). A line is a
    wall when its returns come from at least two sonars (one sonar's returns over the rings of a
    straight drive line up along the drive), spread :data:`MIN_EXTENT` along it and lie within
    :data:`MAX_RMS` of it; the returns of a line that is not are set aside."""
    n = rng.shape[0]
    pool = np.ones(n, dtype=bool)
    out: list[tuple[float, float, NDArray[np.bool_], float, float, float]] = []
    off_all = _offsets(_COARSE, pos, head, rng)
    na = _COARSE.shape[0]
    ok = np.isfinite(off_all)
    x = (np.where(ok, off_all, 0.0) + SONAR_MAX_RANGE + 0.5) / _BIN
    b0 = np.clip(np.floor(x).astype(np.int64), 0, _NBINS - 2)
    frac = np.clip(x - b0, 0.0, 1.0)
    cell_lo = np.arange(na)[:, None] * _NBINS + b0
    w_hi = ok * frac
    w_lo = ok - w_hi
    size = na * _NBINS
    acc = np.bincount(cell_lo.ravel(), w_lo.ravel(), size) + np.bincount(cell_lo.ravel() + 1, w_hi.ravel(), size)
    for _ in range(2 * MAX_WALLS):
        if pool.sum() < MIN_SUPPORT or len(out) == MAX_WALLS:
            break
        votes = acc.reshape(na, _NBINS)
        acc3 = votes.copy()
        acc3[:, 1:] += votes[:, :-1]
        acc3[:, :-1] += votes[:, 1:]
        k, b = np.unravel_index(int(np.argmax(acc3)), acc3.shape)
        if acc3[k, b] < MIN_SUPPORT - 0.5:
            break
        rho0 = b * _BIN - (SONAR_MAX_RANGE + 0.5)
        with np.errstate(invalid="ignore"):
            idx = np.flatnonzero(pool & (np.abs(off_all[k] - rho0) < _CANDIDATE_BAND))
        phi, rho, inl, o = _fit_line(pos[idx], head[idx], rng[idx], float(_COARSE[k]), rho0)
        if inl.sum() < MIN_SUPPORT:  # the strongest cell is no line: nor is any weaker one
            break
        mask = np.zeros(n, dtype=bool)
        mask[idx[inl]] = True
        pool &= ~mask
        gone_lo, gone_hi = cell_lo[:, mask].ravel(), w_hi[:, mask].ravel()
        acc -= np.bincount(gone_lo, w_lo[:, mask].ravel(), size) + np.bincount(gone_lo + 1, gone_hi, size)
        res = o[inl] - rho
        rms = math.sqrt(float(res @ res) / res.shape[0])
        along = math.cos(phi) * (pos[mask, 0] + rng[mask] * np.cos(head[mask])) \
            + math.sin(phi) * (pos[mask, 1] + rng[mask] * np.sin(head[mask]))
        ids = sonar[mask]
        first, last = float(along.min()), float(along.max())
        if rms <= MAX_RMS and last - first >= MIN_EXTENT and bool((ids != ids[0]).any()):
            out.append((phi, rho, mask, rms, first, last))
    return out


def _pair_fit(pos: FloatArray, head: FloatArray, rng: FloatArray, phi0: float,
              left: NDArray[np.bool_], right: NDArray[np.bool_]) -> tuple[float, float, float]:
    """Eq 3: the common angle of two parallel walls and their distances (left, right of ``phi``)."""
    phis = phi0 + _PAIR_FINE
    both = left | right
    off = _offsets(phis, pos[both], head[both], rng[both])
    ok = np.isfinite(off).all(axis=0)  # the returns in view at every angle of the sweep
    lm, rm = ok & left[both], ok & right[both]
    if not lm.any() or not rm.any():
        lm, rm, ok = left[both], right[both], np.ones_like(ok)
    off = np.where(np.isfinite(off), off, 0.0)
    ml = (off * lm).sum(axis=1) / max(int(lm.sum()), 1)
    mr = (off * rm).sum(axis=1) / max(int(rm.sum()), 1)
    cost = (((off - ml[:, None]) * lm) ** 2).sum(axis=1) + (((off - mr[:, None]) * rm) ** 2).sum(axis=1)
    k = int(np.argmin(cost))
    return float(phis[k]), float(ml[k]), float(-mr[k])


@dataclass(frozen=True)
class _Evidence:
    """Each wall's line cut into cells of :data:`_CELL` m along ``(-ny, nx)``, ``(W, cells)``: the weight
    of readings whose rays passed it (``free``: a finite echo 2, no echo 1), of echoes that met it
    (``occ``) and the deepest reading through each cell (``depth``, m beyond the line; ``excess``, m
    along the ray beyond where it met the line)."""

    free: FloatArray
    occ: FloatArray
    depth: FloatArray
    excess: FloatArray


def _evidence(pos: FloatArray, head: FloatArray, rng: FloatArray, lines: FloatArray,
              behind: NDArray[np.bool_]) -> _Evidence:
    """Eq 4's evidence along every wall's line at once. ``lines`` is ``(W, 3)``: unit normal and distance;
    ``behind[i, j]``: wall ``i`` lies behind wall ``j``'s line (it is seen through ``j``'s openings, so
    only its part behind ``j`` is in view); otherwise a ray's foot behind another wall's line is not in
    view. The nearest echo model: a ray that meets the line before the reading passed it (free); an
    echo came from one of the rays that meet the line at its range (shared among them, preferring
    rays whose foot no other reading saw through)."""
    nw = lines.shape[0]
    nx, ny, d = lines[:, 0, None, None], lines[:, 1, None, None], lines[:, 2, None, None]
    ang = head[:, None] + _RAY_OFFSETS[None, :]
    ca, sa = np.cos(ang)[None], np.sin(ang)[None]
    c = nx * ca + ny * sa  # (W, N, R)
    ns = nx * pos[None, :, 0, None] + ny * pos[None, :, 1, None]
    reach = c > _COS_GRAZING
    rr = (d - ns) / np.where(reach, c, 1.0)
    in_view = reach & (rr > 0.0) & (rr < _NO_ECHO - TAU)
    rz = np.where(in_view, rr, 0.0)
    hx = pos[None, :, 0, None] + rz * ca
    hy = pos[None, :, 1, None] + rz * sa
    t = -ny * hx + nx * hy
    if nw > 1:
        proj = lines[None, :, 0, None, None] * hx[:, None] + lines[None, :, 1, None, None] * hy[:, None]
        dj = lines[None, :, 2, None, None]
        beh = behind[:, :, None, None]
        ok = np.where(beh, proj > dj - TAU, proj < dj + TAU) | np.eye(nw, dtype=bool)[:, :, None, None]
        in_view &= ok.all(axis=1)
    echo = rng < _NO_ECHO
    reading = np.where(echo, rng, _NO_ECHO)[None, :, None]
    free = in_view & (rz < reading - TAU)
    hit = in_view & echo[None, :, None] & (np.abs(rz - reading) <= TAU)
    cell = np.minimum(np.maximum(((t + _HALF_SPAN) / _CELL).astype(np.int64), 0), _NCELLS - 1)
    key = cell + (np.arange(nw) * _NCELLS)[:, None, None]
    size = nw * _NCELLS
    # one free vote per reading and cell (a cone's rays meet the line in order: repeats are neighbours)
    first = free.copy()
    first[:, :, 1:] &= ~(free[:, :, :-1] & (cell[:, :, 1:] == cell[:, :, :-1]))
    w_free = np.broadcast_to(np.where(echo, 2.0, 1.0)[None, :, None], free.shape)
    free_w = np.bincount(key[first], w_free[first], size).astype(np.float64)
    clear = hit & (free_w[key] <= 0.0)
    hit = np.where(clear.any(axis=2, keepdims=True), clear, hit)
    share = 1.0 / np.maximum(hit.sum(axis=2, keepdims=True), 1)
    occ = np.bincount(key[hit], np.broadcast_to(share, hit.shape)[hit], size).astype(np.float64)
    depth, excess = np.zeros(size), np.zeros(size)
    beyond = np.broadcast_to(reading - rz, free.shape)
    cos_n = (d - ns) / np.where(in_view, rz, 1.0)
    np.maximum.at(depth, key[free], (beyond * cos_n)[free])
    np.maximum.at(excess, key[free], beyond[free])
    return _Evidence(free_w.reshape(nw, _NCELLS), occ.reshape(nw, _NCELLS), depth.reshape(nw, _NCELLS),
                     excess.reshape(nw, _NCELLS))


def _cells(free: FloatArray, occ: FloatArray) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Cells where an echo met the line (``wall``: shared echo weight at least 0.5, a quarter of the free
    weight) and cells only passed through (``free``)."""
    wall = (occ >= 0.5) & (4.0 * occ >= free)
    return wall, (free > 0.0) & ~wall


def _gaps(free_w: FloatArray, depth: FloatArray, excess: FloatArray, wall: NDArray[np.bool_],
          free: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Runs of cells ``[a, b)`` between wall cells that readings saw through: free cells, bridging up to
    three cells without evidence, with a cell of free weight at least :data:`MIN_GAP_WEIGHT` and a
    reading at least :data:`DEPTH_MIN` beyond the line; or, seen at a glancing angle, twice that
    weight and a reading twice that far along its ray beyond the line."""
    cells = np.flatnonzero(free)
    if cells.size == 0:
        return []
    walls_before = np.cumsum(wall)
    runs: list[tuple[int, int]] = []
    start = last = int(cells[0])
    for c in [int(x) for x in cells[1:]] + [-1]:
        if c >= 0 and c - last <= 4 and walls_before[c] == walls_before[last]:
            last = c
            continue
        weight = free_w[start:last + 1].max()
        deep = depth[start:last + 1].max() >= DEPTH_MIN
        # seen at a glancing angle (a branch ahead): far along the rays, and by more readings
        glancing = excess[start:last + 1].max() >= 2.0 * DEPTH_MIN and weight >= 2 * MIN_GAP_WEIGHT
        if weight >= MIN_GAP_WEIGHT and (deep or glancing):
            runs.append((start, last + 1))
        start = last = c
    return runs


def _openings(ev: _Evidence, lines: list[tuple[float, float, float]],
              behind: NDArray[np.bool_]) -> list[Opening]:
    """Eq 4 for every wall: each gap's edges, midway between its outermost free cell and the nearest
    echo beyond it (or where another wall's line crosses), its width, bearing and depth."""
    out: list[Opening] = []
    wall_all, free_all = _cells(ev.free, ev.occ)
    for wi in range(len(lines)):
        nx, ny, d = lines[wi]
        wall_cells = np.flatnonzero(wall_all[wi])
        gaps: list[tuple[float | None, float | None, float, float, float]] = []
        for a, b in _gaps(ev.free[wi], ev.depth[wi], ev.excess[wi], wall_all[wi], free_all[wi]):
            a_in = a * _CELL - _HALF_SPAN
            b_in = b * _CELL - _HALF_SPAN
            below, above = wall_cells[wall_cells < a], wall_cells[wall_cells >= b]
            out_lo = (below.max() + 1) * _CELL - _HALF_SPAN if below.size else None
            out_hi = above.min() * _CELL - _HALF_SPAN if above.size else None
            # a wall seen through this one (a room beyond a door) does not bound its gaps
            x_lo, x_hi = _crossings(lines[wi], [ln for j, ln in enumerate(lines) if j != wi and not behind[j, wi]],
                                    a_in, b_in)
            # a corner: another wall's line crosses between the gap and the echoes beyond it
            if x_lo is not None and (out_lo is None or x_lo >= out_lo - _SNAP):
                lo: float | None = x_lo
            else:
                lo = None if out_lo is None else (a_in + out_lo) / 2.0
            if x_hi is not None and (out_hi is None or x_hi <= out_hi + _SNAP):
                hi: float | None = x_hi
            else:
                hi = None if out_hi is None else (b_in + out_hi) / 2.0
            depth = float(ev.depth[wi, a:b].max())
            if gaps and _overlap(gaps[-1], lo, hi, a_in, b_in):  # one gap cut by a stray echo: merge
                p_lo, p_hi, p_a, _, p_depth = gaps[-1]
                lo = None if p_lo is None or lo is None else min(p_lo, lo)
                gaps[-1] = (lo, hi, p_a, b_in, max(p_depth, depth))
            else:
                gaps.append((lo, hi, a_in, b_in, depth))
        for lo, hi, a_in, b_in, depth in gaps:
            mid = ((lo if lo is not None else a_in) + (hi if hi is not None else b_in)) / 2.0
            cx, cy = d * nx - ny * mid, d * ny + nx * mid
            width = None if lo is None or hi is None else float(hi - lo)
            kind = "open" if width is None else ("door" if width <= DOOR_MAX else "branch")
            out.append(Opening(math.atan2(cy, cx), math.hypot(cx, cy), width, depth, kind, wi))
    return out


def _overlap(prev: tuple[float | None, float | None, float, float, float], lo: float | None, hi: float | None,
             a_in: float, b_in: float) -> bool:
    """Whether a gap ``[lo, hi]`` (inner ``[a_in, b_in]``) overlaps the previous gap on the same wall."""
    p_hi = prev[1] if prev[1] is not None else prev[3]
    this_lo = lo if lo is not None else a_in
    return this_lo < p_hi - 1e-9 or (prev[1] is None and lo is None)


def _crossings(line: tuple[float, float, float], others: list[tuple[float, float, float]], a: float,
               b: float) -> tuple[float | None, float | None]:
    """Where the ``others`` lines cross ``line`` (normal, distance) below ``a`` and above ``b`` along it
    (the nearest each side; None where none does within the sonar's range)."""
    nx, ny, d = line
    lo: float | None = None
    hi: float | None = None
    for mx, my, dj in others:
        den = -ny * mx + nx * my  # m . direction
        if abs(den) < math.sin(math.radians(30.0)):
            continue
        t = (dj - d * (nx * mx + ny * my)) / den
        if t < a and (lo is None or t > lo) and a - t < SONAR_MAX_RANGE:
            lo = t
        if t > b and (hi is None or t < hi) and t - b < SONAR_MAX_RANGE:
            hi = t
    return lo, hi


def _all_evidence(pos: FloatArray, head: FloatArray, rng: FloatArray, lines: list[tuple[float, float, float]],
                  centres: list[tuple[float, float]]) -> tuple[_Evidence | None, NDArray[np.bool_]]:
    """:func:`_evidence` for ``lines``, each wall taken to lie behind the lines its returns' centre is
    beyond (seen through their openings)."""
    if not lines:
        return None, np.zeros((0, 0), dtype=bool)
    la, ca = np.array(lines), np.array(centres)
    behind = (ca @ la[:, :2].T > la[None, :, 2] + TAU) & ~np.eye(len(lines), dtype=bool)
    return _evidence(pos, head, rng, la, behind), behind


def perceive(sonar: FloatArray, memory: ScanMemory | None = None) -> Structure:
    """The :class:`Structure` read from the ring ``sonar`` (16 ranges, m) and the rings kept in
    ``memory`` (push before perceiving: a newest kept ring equal to ``sonar`` is not counted twice)."""
    r0 = _ring(sonar)
    rings: list[tuple[FloatArray, FloatArray, FloatArray]] = memory.rings() if memory is not None else []
    if rings and np.array_equal(rings[-1][2], r0):
        rings = rings[:-1]
    rings.append((SONAR_POSES[:, :2], SONAR_POSES[:, 2], r0))
    pos_all = np.concatenate([p for p, _, _ in rings])
    head_all = np.concatenate([h for _, h, _ in rings])
    rng_all = np.concatenate([r for _, _, r in rings])
    echo = rng_all < _NO_ECHO
    pos, head, rng = pos_all[echo], head_all[echo], rng_all[echo]
    ids = np.tile(np.arange(N_SONARS), len(rings))[echo]

    found = _walls(pos, head, rng, ids) if rng.shape[0] >= MIN_SUPPORT else []
    walls: list[Wall] = []
    lines: list[tuple[float, float, float]] = []
    centres: list[tuple[float, float]] = []
    spans: list[tuple[float, float]] = []
    for phi, rho, mask, rms, first, last in found:
        sgn = 1.0 if rho >= 0.0 else -1.0
        nx, ny = -math.sin(phi) * sgn, math.cos(phi) * sgn
        dist = abs(rho)
        angle = _line_angle(phi)
        flip = math.cos(angle - phi) < 0.0  # positions along angle's direction, not phi's
        extent = (-last, -first) if flip else (first, last)
        normal = math.atan2(ny, nx)
        walls.append(Wall(angle, dist, normal, 1 if math.sin(normal) >= 0.0 else -1, int(mask.sum()), extent, rms))
        px = pos[mask, 0] + rng[mask] * np.cos(head[mask])
        py = pos[mask, 1] + rng[mask] * np.sin(head[mask])
        lines.append((nx, ny, dist))
        centres.append((float(px.mean()), float(py.mean())))
        tp = -ny * px + nx * py
        spans.append((float(tp.min()), float(tp.max())))

    evidence, behind = _all_evidence(pos_all, head_all, rng_all, lines, centres)
    if evidence is not None:
        # a line that readings pass through over more of its own extent than they meet it is no wall
        wall_c, free_c = _cells(evidence.free, evidence.occ)
        centre_t = np.arange(_NCELLS) * _CELL - _HALF_SPAN + _CELL / 2.0
        inside = [(centre_t >= lo) & (centre_t <= hi) for lo, hi in spans]
        keep = [int(free_c[i][m].sum()) <= 2 * int(wall_c[i][m].sum()) for i, m in enumerate(inside)]
        if not all(keep):
            found = [f for f, k in zip(found, keep, strict=True) if k]
            walls = [f for f, k in zip(walls, keep, strict=True) if k]
            lines = [f for f, k in zip(lines, keep, strict=True) if k]
            centres = [f for f, k in zip(centres, keep, strict=True) if k]
            evidence, behind = _all_evidence(pos_all, head_all, rng_all, lines, centres)

    axis = width = offset = None
    hallway: tuple[int, int] | None = None
    best = 0
    for i in range(len(walls)):
        for j in range(i + 1, len(walls)):
            a, b = walls[i], walls[j]
            dang = abs(_line_angle(a.angle - b.angle))
            opposite = math.cos(a.normal - b.normal) < -math.cos(PARALLEL_TOL)
            if dang < PARALLEL_TOL and opposite and MIN_WIDTH <= a.distance + b.distance <= MAX_WIDTH:
                if a.support + b.support > best:
                    best = a.support + b.support
                    hallway = (i, j)
    if hallway is not None:
        i, j = hallway
        phi0 = found[i][0]
        # left of the axis direction: the wall whose normal is +90 deg from the axis
        ax0 = _line_angle(phi0)
        left_i = i if math.sin(walls[i].normal - ax0) > 0.0 else j
        right_i = j if left_i == i else i
        phi, dl, dr = _pair_fit(pos, head, rng, ax0, found[left_i][2], found[right_i][2])
        if dl > 0.0 and dr > 0.0:
            axis, width, offset = _line_angle(phi), dl + dr, (dr - dl) / 2.0
            hallway = (left_i, right_i)
        else:
            hallway = None

    end: float | None = None
    if axis is not None:
        ux, uy = math.cos(axis), math.sin(axis)
        for wi, (nx, ny, d) in enumerate(lines):
            if hallway is not None and wi in hallway:
                continue
            c = nx * ux + ny * uy
            if c > math.cos(math.radians(20.0)):
                e = d / c
                end = e if end is None or e < end else end

    ahead = SONAR_MAX_RANGE
    for w, (nx, _, d) in zip(walls, lines, strict=True):
        if nx > 0.05:  # the heading ray meets the line at (d / nx, 0)
            x = d / nx
            if w.extent[0] - 0.5 <= math.cos(w.angle) * x <= w.extent[1] + 0.5:
                ahead = min(ahead, x)
    front = r0[[3, 4]]
    front = front[front < _NO_ECHO]
    if front.size:
        ahead = min(ahead, float(np.min(front * math.cos(math.radians(10.0)) + 0.166)))

    openings = _openings(evidence, lines, behind) if evidence is not None else []
    return Structure(tuple(walls), axis, width, offset, tuple(openings), ahead, end, hallway)

