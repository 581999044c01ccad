"""The conditions of a trial: start, sonar noise, the `perturbed` world, faults, kidnapping, errands.

Every controller of a trial sees the same world: the same start pose (+-0.3 m, +-15 deg in the start
room), the same sonar noise (the runs' noise of :func:`~episodic_air.world.noisy.noisy_simulation`), and
-- under ``perturbed`` -- the same unseen box in the hallway (between two doors the route passes,
off-centre by a share of the hallway's width, so that the schemata alone can pass it) and the same speed
factor in [0.7, 1.3] on the robot's drive. ``kidnapped`` starts the robot at a random pose on the hallway
part of the demonstrated route, facing along it. Both are placed from the map's geometry (the planner's
hallway route, the doors' hallway points, the hallways' widths), on any map. ``errands`` drives a plan of
several legs in the nominal world, each leg from where the last one ended; ``errands-speed`` drives it
with the speed factor that ``perturbed`` draws for the plan's first leg (for the default plan, the
trial's own) and no box. Demonstrations are always recorded in the nominal world. Each random draw has
its own stream (:class:`~episodic_air.seeding.Seeds`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from episodic_air.evaluation.spec import (
    CONDITIONS,
    ERRAND_CONDITIONS,
    ERRANDS,
    ERRANDS_SPEED,
    KIDNAPPED,
    SPEED_CONDITIONS,
)
from episodic_air.seeding import Seeds
from episodic_air.world.faults import FAULTS, FaultySimulation, make_fault
from episodic_air.world.maps import Obstacle, OfficeMap
from episodic_air.world.noisy import noisy_simulation
from episodic_air.world.simulation import OfficeSimulation, Pose, start_pose

__all__ = ["ALL_CONDITIONS", "FAULT_CONDITIONS", "Trial", "box_stretches", "make_trial"]

FAULT_CONDITIONS = tuple(f"fault-{name}" for name in FAULTS)
"""The nominal world seen through one faulty sensor each (``evaluate --faults``)."""
ALL_CONDITIONS = CONDITIONS + FAULT_CONDITIONS + SPEED_CONDITIONS + ERRAND_CONDITIONS
"""Every condition a trial knows (the named ones: :mod:`episodic_air.evaluation.spec`)."""


@dataclass(frozen=True)
class Trial:
    """Everything random about one trial, drawn from its seed."""

    seed: int
    condition: str
    pose: Pose
    speed_scale: float
    obstacles: tuple[Obstacle, ...]
    fault: str | None = None

    def simulation(self, office_map: OfficeMap) -> OfficeSimulation | FaultySimulation:
        seeds = Seeds(self.seed)
        sim = noisy_simulation(office_map, seeds, speed_scale=self.speed_scale, extra_obstacles=self.obstacles)
        if self.fault is None:
            return sim
        return FaultySimulation(sim, [make_fault(self.fault)], seeds.rng("fault"))


def box_stretches(office_map: OfficeMap, start_room: int, goal_room: int) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """Where ``perturbed`` may put its box on the route ``start_room -> goal_room``: each stretch of the
    hallway route (:func:`~episodic_air.planner.hallway_route`) cut at the hallway points of the doors it
    passes, in route order and, along each stretch, by increasing coordinate; ``(a, b, hallway width)``.
    An end at a junction the route turns at is drawn back by half the crossing hallway's width and
    0.5 m (the box stays out of the turn's mouth); a piece shorter than 1 m after that is left out."""
    from episodic_air.planner import hallway_route

    poly = hallway_route(office_map, start_room, goal_room)
    doors = [office_map.hallway_point(n) for n in office_map.rooms]
    out: list[tuple[np.ndarray, np.ndarray, float]] = []
    for k in range(len(poly) - 1):
        p, q = poly[k], poly[k + 1]
        axis = 0 if abs(q[0] - p[0]) > 1e-9 else 1
        lo, hi = sorted((float(p[axis]), float(q[axis])))
        cross = float(p[1 - axis])
        mid = (p + q) / 2.0
        width = min((h.width for h in office_map.hallways if h.contains(float(mid[0]), float(mid[1]))), default=2.0)
        cuts = sorted({lo, hi, *(d[axis] for d in doors if abs(d[1 - axis] - cross) < 1e-6 and lo < d[axis] < hi)})
        # a polyline corner (not the route's first or last point) is a junction the route turns at
        turn_at = {float(poly[j][axis]): j for j in (k, k + 1) if 0 < j < len(poly) - 1}
        for c0, c1 in zip(cuts, cuts[1:], strict=False):
            trimmed = c0 in turn_at or c1 in turn_at
            c0 += _mouth(office_map, poly, turn_at.get(c0))
            c1 -= _mouth(office_map, poly, turn_at.get(c1))
            if trimmed and c1 - c0 < 1.0:
                continue
            a, b = np.array(p, dtype=float), np.array(p, dtype=float)
            a[axis], b[axis], a[1 - axis], b[1 - axis] = c0, c1, cross, cross
            out.append((a, b, float(width)))
    return out


def _mouth(office_map: OfficeMap, poly: np.ndarray, j: int | None) -> float:
    """How far a box keeps from the junction at corner ``j`` of ``poly`` (0 for no junction)."""
    if j is None:
        return 0.0
    x, y = float(poly[j][0]), float(poly[j][1])
    return max((h.width for h in office_map.hallways if h.contains(x, y)), default=2.0) / 2.0 + 0.5


def _hallway_box(office_map: OfficeMap, start_room: int, goal_room: int, rng: np.random.Generator) -> Obstacle | None:
    """A 0.4 m box between two doors passed on the route (:func:`box_stretches`), within a quarter of the
    way from half-way, 0.3 hallway widths off the hallway's centre line (0.6 m in a 2 m hallway);
    ``None`` when the route has no such stretch."""
    stretches = box_stretches(office_map, start_room, goal_room)
    if not stretches:
        return None
    k = int(rng.integers(0, len(stretches)))
    a, b, width = stretches[k]
    axis = 0 if abs(b[0] - a[0]) > 1e-9 else 1
    along = (a[axis] + b[axis]) / 2.0 + float(rng.uniform(-0.25, 0.25)) * (b[axis] - a[axis]) / 2.0
    side = float(rng.choice([-1.0, 1.0]))
    centre = [0.0, 0.0]
    centre[axis], centre[1 - axis] = float(along), float(a[1 - axis] + side * 0.3 * width)
    return Obstacle(center=(centre[0], centre[1]), size=(0.4, 0.4), yaw=float(rng.uniform(0, np.pi / 2)))


def make_trial(office_map: OfficeMap, start_room: int, goal_room: int, seed: int, condition: str) -> Trial:
    """Draw the trial of ``seed`` under ``condition`` for the route ``start_room -> goal_room``.

    The start pose does not depend on the condition (but under ``kidnapped``); ``errands`` starts in
    ``start_room`` too (the plan's first room), and ``errands-speed`` at the speed factor that
    ``perturbed`` draws for the route ``start_room -> goal_room`` (the plan's first leg), without its box.
    """
    if condition not in ALL_CONDITIONS:
        raise ValueError(f"condition: expected one of {', '.join(ALL_CONDITIONS)}, got {condition!r}")
    seeds = Seeds(seed)
    pose = start_pose(office_map, start_room, seeds.rng("start"))
    if condition in ("nominal", ERRANDS):
        return Trial(seed, condition, pose, 1.0, ())
    if condition == KIDNAPPED:
        from episodic_air.planner import hallway_route
        from episodic_air.world.route_poses import kidnapped_pose

        return Trial(seed, condition, kidnapped_pose(hallway_route(office_map, start_room, goal_room),
                                                     seeds.rng("kidnap")), 1.0, ())
    if condition in FAULT_CONDITIONS:
        return Trial(seed, condition, pose, 1.0, (), condition.removeprefix("fault-"))
    if condition in SPEED_CONDITIONS:
        return Trial(seed, condition, pose, float(condition.removeprefix("speed-")), ())
    rng = seeds.rng("perturbation")
    box = _hallway_box(office_map, start_room, goal_room, rng)  # drawn first under both: the same speed factor
    speed = float(rng.uniform(0.7, 1.3))
    return Trial(seed, condition, pose, speed, () if condition == ERRANDS_SPEED or box is None else (box,))
