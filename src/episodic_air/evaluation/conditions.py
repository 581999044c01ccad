"""The conditions of a trial: start, sonar noise, the `perturbed` world, faults, kidnapping, errands.

Every controller of a trial sees the same world: the same start pose (+-0.3 m, +-15 deg in the start
room), the same sonar noise (the runs' noise of :func:`~episodic_air.world.noisy.noisy_simulation`),
and -- under ``perturbed`` -- the same unseen box in the hallway (between two doors, off-centre, so
that the schemata alone can pass it) and the same speed factor in [0.7, 1.3] on the robot's drive.
``kidnapped`` starts the robot at a random pose on the hallway part of the demonstrated route,
facing along it. ``errands`` drives a plan of several legs in the nominal world, each leg from
where the last one ended; ``errands-speed`` drives it with the speed factor that ``perturbed``
draws for the plan's first leg (for the default plan, the trial's own) and no box. Demonstrations
are always recorded in the nominal world. Each random draw has its own stream
(:class:`~episodic_air.seeding.Seeds`).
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

__all__ = ["ALL_CONDITIONS", "FAULT_CONDITIONS", "Trial", "make_trial"]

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


def _hallway_box(office_map: OfficeMap, start_room: int, goal_room: int, rng: np.random.Generator) -> Obstacle:
    """A 0.4 m box between two doors passed on the route, 0.6 m off the hallway's centre line."""
    a, b = office_map.hallway_point(start_room), office_map.hallway_point(goal_room)
    lo, hi = sorted((a[0], b[0]))
    # Doors passed on the way: rooms whose door meets the same stretch of hallway between start and goal.
    passed = sorted(
        p for p in (office_map.hallway_point(n) for n in office_map.rooms) if lo < p[0] < hi and abs(p[1] - a[1]) < 1e-6
    )
    points = [a, *passed, b] if a[0] < b[0] else [b, *passed, a]
    k = int(rng.integers(0, len(points) - 1))
    (x0, y0), (x1, _) = points[k], points[k + 1]
    x = (x0 + x1) / 2.0 + float(rng.uniform(-0.25, 0.25)) * (x1 - x0) / 2.0
    side = float(rng.choice([-1.0, 1.0]))
    return Obstacle(center=(float(x), y0 + side * 0.6), size=(0.4, 0.4), yaw=float(rng.uniform(0, np.pi / 2)))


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
    return Trial(seed, condition, pose, speed, () if condition == ERRANDS_SPEED else (box,))
