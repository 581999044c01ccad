"""The doorway ahead: where its gap lies across the robot's line, fitted to the forward half of the ring.

A room's scan (:class:`~episodic_air.behavior.door_scan.DoorScan`) places a door from the middle of the
room, 2-4 m off, and may be a few tenths of a metre off along its wall; the robot is 0.5 m wide, so a
0.8 m door leaves 0.15 m either side, and a robot that reaches the door's line that far off its
centre sits on a jamb. From 0.4-1.6 m before the door's wall, the eight forward sonars see the wall
beside the door on both sides and look through the gap: :func:`fit_doorway` fits where the gap is
from a few rings read there (one ring alone leaves the gap's place uncertain by about a cone's
footprint; rings from spread places and headings pin it down).

Model (Eq D1). In a door's frame -- ``u`` out through the door, ``v`` along its wall to the left facing
out, the origin where the caller believes the door's centre on the wall's face is -- each ring was
read with the axle at ``(u_k, v_k)`` and the hull turned ``phi_k`` from ``u``; the wall's face is the
line ``u = D`` with a gap ``v in [c - w/2, c + w/2]`` :data:`JAMB_DEPTH_M` deep. Each ray ``j`` of a
sonar's cone (the simulator's :data:`~episodic_air.robot.SONAR_RAYS` rays over its 15 deg), from
``o`` (the sonar's place on the hull, moved to the ring's pose) at angle ``a_j``,
meets the line at ``t_j = (D - o_u) / cos a_j``, at ``v_j = o_v + t_j sin a_j``; the cone returns
its nearest hit::

    r_hat = min { t_j : v_j outside the gap }        (no such ray: the cone looks through)    (Eq D1)

where a ray inside the gap's mouth that leaves it by a side meets that jamb's face instead, at the
``t`` where it crosses the edge.

Fit (Eq D2). Over a grid of ``(c, w, D)``, coarse then fine about the coarse best, the cost of the
rings is the sum over their forward sonars of
``min((r - r_hat)^2 / sigma^2, CAP)`` for a sonar the model has hit the wall (a nearer echo, a side
wall or a box, costs at most ``CAP``), and ``CAP`` for one the model looks through that reads
nearer than ``r_hat_through + THROUGH_M`` (its nearest ray's crossing) or for one it has hit that reads
farther than ``r_hat + THROUGH_M``; a face nearer than :data:`CLEARANCE_M` to a forward sonar is not
tried. The fit is the set of grid points within :data:`COST_SLACK` of
the least cost; its centre ``c`` and width ``w`` are that set's means and the spread of ``c`` in it
says how well the rings pin the gap down. ``None`` when no sonar looks through, or the set spreads
wider than :data:`MAX_SPREAD_M` (one side's wall unseen).

Sensors only: the ring, the sonars' places on the hull and the heading against the wall.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from episodic_air.robot import SONAR_BEAM_WIDTH, SONAR_MAX_RANGE, SONAR_POSES, SONAR_RAYS

__all__ = ["DoorwayFit", "fit_doorway"]

FloatArray = NDArray[np.float64]

FORWARD_SONARS = (0, 1, 2, 3, 4, 5, 6, 7)
"""The front half of the ring (+90 .. -90 deg)."""
SIGMA_M = 0.06
"""The spread of a reading about the model's range (the sonar noise, 0.05 m, and the wall's grain)."""
CAP = 9.0
"""The most one sonar costs (a squared error of 3 sigma): an echo the model does not explain."""
THROUGH_M = 0.5
"""A reading this much beyond the wall's line looks through it."""
COST_SLACK = 2.0
"""Grid points within this of the least cost fit the ring as well (the fit's set)."""
MAX_SPREAD_M = 0.12
"""The fit's centres spreading wider than this (max - min, m): the ring does not pin the gap down."""
CENTRES_M = np.round(np.arange(-0.8, 0.8001, 0.02), 4)
"""The gap centres tried (m, along the wall, + left)."""
WIDTHS_M = np.round(np.arange(0.7, 1.7001, 0.05), 4)
"""The gap widths tried (m): a generated building's doors are 0.8-1.5 m."""
DEPTH_STEPS_M = np.round(np.arange(-0.3, 0.3001, 0.03), 4)
"""The wall's face places tried about the caller's guess (m, along the normal)."""
CLEARANCE_M = 0.2
"""The wall's face lies at least this far ahead of every forward sonar (m): nearer, a sonar's cone is
wider than the gap and the model's through-readings say nothing."""
JAMB_DEPTH_M = 0.1
"""How deep the gap is (m, the wall's thickness at the jamb: the simulator's walls; a real door's frame
is about as deep): a ray through the gap's mouth that leaves it by a side meets the jamb's face."""
FINE_CENTRE_M, FINE_WIDTH_M, FINE_DEPTH_M = 0.08, 0.15, 0.09
"""The fine grid's half-spans about the coarse best (m; two coarse steps and a fine one)."""
_GRAZING_COS = math.cos(math.radians(80.0))
_RAY_OFFSETS = np.linspace(-SONAR_BEAM_WIDTH / 2.0, SONAR_BEAM_WIDTH / 2.0, SONAR_RAYS)


@dataclass(frozen=True)
class DoorwayFit:
    """The gap ahead (Eq D2), in the caller's door frame (:func:`fit_doorway`): its ``centre`` (m, ``v`` of
    the gap's centre), ``width`` (m), ``distance`` (m, ``u`` of the wall's face), ``spread`` (m, of the
    centres that fit as well) and the least ``cost``."""

    centre: float
    width: float
    distance: float
    spread: float
    cost: float


def fit_doorway(rings: Sequence[tuple[FloatArray, float, float, float]]) -> DoorwayFit | None:
    """Fit the gap ahead (Eq D1-D2) to ``rings``: each ``(sonar, phi, u, v)``, 16 ranges (m) read with
    the hull turned ``phi`` (rad, + left) from the door's normal and the axle at ``(u, v)`` (m) in a door
    frame whose origin is the caller's guess of the door's centre on its wall's face (``u`` out through
    the door, ``v`` to the left facing out; e.g. the commands' account of the moves between rings).
    The fit's ``centre`` and ``distance`` are in that frame: the gap's centre is at ``v = centre`` and the
    wall's face at ``u = distance``. None when the rings do not pin the gap down (see the module doc)."""
    idx = np.array(FORWARD_SONARS)
    pos = SONAR_POSES[idx, :2]
    ou_l, ov_l, ang_l, r_l = [], [], [], []
    for sonar, phi, u, v in rings:
        c, s = math.cos(phi), math.sin(phi)
        ou_l.append(u + c * pos[:, 0] - s * pos[:, 1])
        ov_l.append(v + s * pos[:, 0] + c * pos[:, 1])
        ang_l.append(SONAR_POSES[idx, 2][:, None] + phi + _RAY_OFFSETS[None, :])
        r_l.append(np.asarray(sonar, dtype=np.float64)[idx])
    if not r_l:
        return None
    ou, ov, ang, r = np.concatenate(ou_l), np.concatenate(ov_l), np.concatenate(ang_l), np.concatenate(r_l)
    obs = (ou, ov, np.cos(ang), np.sin(ang), r)
    # coarse to fine: every other grid point first, then the full grid about the coarse best
    coarse = _costs(obs, CENTRES_M[::2], WIDTHS_M[::2], DEPTH_STEPS_M[::2])
    if coarse is None or not np.isfinite(coarse.min()):
        return None
    d0, c0, w0 = (int(i) for i in np.unravel_index(int(np.argmin(coarse)), coarse.shape))
    centres = _around(CENTRES_M, float(CENTRES_M[::2][c0]), FINE_CENTRE_M)
    widths = _around(WIDTHS_M, float(WIDTHS_M[::2][w0]), FINE_WIDTH_M)
    depths = _around(DEPTH_STEPS_M, float(DEPTH_STEPS_M[::2][d0]), FINE_DEPTH_M)
    cost = _costs(obs, centres, widths, depths)
    if cost is None or not np.isfinite(cost.min()):
        return None
    best = float(cost.min())
    near = cost <= best + COST_SLACK
    di, ci, wi = np.nonzero(near)
    spread = float(centres[ci].max() - centres[ci].min())
    if spread > MAX_SPREAD_M:
        return None
    return DoorwayFit(float(centres[ci].mean()), float(widths[wi].mean()), float(depths[di].mean()), spread, best)


def _around(grid: FloatArray, value: float, half: float) -> FloatArray:
    """The points of ``grid`` within ``half`` of ``value``."""
    out: FloatArray = grid[np.abs(grid - value) <= half + 1e-9]
    return out


def _costs(obs: tuple[FloatArray, ...], centres: FloatArray, widths: FloatArray,
           depths: FloatArray) -> FloatArray | None:
    """Eq D2's cost of every ``(depth, centre, width)`` of the grid, ``(nd, nc, nw)``; None when no
    sonar looks through where any gap of the grid would be."""
    ou, ov, cos_a, sin_a, r = obs
    facing = cos_a > _GRAZING_COS  # rays that meet the wall's line ahead
    # (nd, k, rays): where each ray meets the line u = D
    with np.errstate(divide="ignore"):
        t = np.where(facing[None], (depths[:, None, None] - ou[None, :, None]) / np.where(facing, cos_a, 1.0)[None],
                     np.inf)
    t = np.where(t > 0.0, t, np.inf)
    v = ov[None, :, None] + t * sin_a[None]
    v_back = v + JAMB_DEPTH_M * np.where(facing, sin_a / np.where(facing, cos_a, 1.0), 0.0)[None]  # at u = D + depth
    lo = centres[:, None] - widths[None, :] / 2.0  # (nc, nw)
    hi = centres[:, None] + widths[None, :] / 2.0
    lo5, hi5 = lo[None, :, :, None, None], hi[None, :, :, None, None]
    # (nd, nc, nw, k, rays): does the ray pass the gap's mouth, and its far end?
    inside = (v[:, None, None] >= lo5) & (v[:, None, None] <= hi5)
    clear = inside & (v_back[:, None, None] >= lo5) & (v_back[:, None, None] <= hi5)
    # a ray through the mouth that leaves by a side meets that jamb's face: where it crosses the edge
    edge = np.where(v_back[:, None, None] > hi5, hi5, lo5)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_side = (edge - ov[None, None, None, :, None]) / sin_a[None, None, None]
    hit_t = np.where(clear, np.inf, np.where(inside, t_side, t[:, None, None]))
    r_hat = np.minimum(hit_t.min(axis=-1), SONAR_MAX_RANGE)  # (nd, nc, nw, k): Eq D1
    nearest = t.min(axis=-1)[:, None, None, :]  # the cone's nearest crossing of the line
    through = ~np.isfinite(hit_t.min(axis=-1)) & np.isfinite(nearest)
    rr = r[None, None, None, :]
    if not (through & (rr >= nearest + THROUGH_M)).any():
        return None
    hit_cost = np.minimum((rr - r_hat) ** 2 / SIGMA_M**2, CAP)
    hit_cost = np.where(rr > r_hat + THROUGH_M, CAP, hit_cost)
    through_cost = np.where(rr < nearest + THROUGH_M, CAP, 0.0)
    unseen = ~np.isfinite(nearest)  # every ray grazes or points away: the sonar says nothing of the wall
    cost: FloatArray = np.where(unseen, 0.0, np.where(through, through_cost, hit_cost)).sum(axis=-1)  # Eq D2
    # a face nearer than CLEARANCE_M to a forward sonar of any ring is not in view as the model has it
    cost[depths < float(ou.max()) + CLEARANCE_M] = np.inf
    return cost
