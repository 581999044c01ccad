"""The conditions of a trial: start perturbation, sonar noise, and the `perturbed` world.

Every controller of a trial sees the same world: the same start pose (+-0.3 m, +-15 deg), the same
sonar noise seed (sigma 0.05 m plus 2 % dropouts), and -- under ``perturbed`` -- the same unseen
box in the hallway (between two doors, off-centre, so that the schemata alone can pass it) and the
same speed factor in [0.7, 1.3] on the robot's drive. Demonstrations are always recorded in the
nominal world.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from episodic_air.world.faults import FAULTS, FaultySimulation, make_fault
from episodic_air.world.maps import Obstacle, OfficeMap
from episodic_air.world.simulation import OfficeSimulation, start_pose

__all__ = [
    "ALL_CONDITIONS", "CONDITIONS", "FAULT_CONDITIONS", "NOISE_DROPOUT", "NOISE_SIGMA", "SPEED_CONDITIONS", "Trial",
    "make_trial",
]

CONDITIONS = ("nominal", "perturbed")
FAULT_CONDITIONS = tuple(f"fault-{name}" for name in FAULTS)
"""The nominal world seen through one faulty sensor each (``evaluate --faults``)."""
SPEED_CONDITIONS = tuple(f"speed-{s:.1f}" for s in (0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3))
"""The nominal world with the robot's drive scaled by one fixed factor each (``evaluate --speeds``):
the speed part of ``perturbed`` alone, factor by factor; ``speed-1.0`` is the nominal trial itself."""
ALL_CONDITIONS = CONDITIONS + FAULT_CONDITIONS + SPEED_CONDITIONS
NOISE_SIGMA = 0.05  # m
NOISE_DROPOUT = 0.02


@dataclass(frozen=True)
class Trial:
    """Everything random about one trial, drawn from its seed."""

    seed: int
    condition: str
    pose: tuple[float, float, float]
    speed_scale: float
    obstacles: tuple[Obstacle, ...]
    fault: str | None = None

    def simulation(self, office_map: OfficeMap) -> OfficeSimulation | FaultySimulation:
        sim = OfficeSimulation(
            office_map,
            seed=self.seed,
            sonar_noise_sigma=NOISE_SIGMA,
            dropout_prob=NOISE_DROPOUT,
            speed_scale=self.speed_scale,
            extra_obstacles=self.obstacles,
        )
        if self.fault is None:
            return sim
        return FaultySimulation(sim, [make_fault(self.fault)], np.random.default_rng([self.seed, 2]))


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
    """Draw the trial of ``seed`` under ``condition``; the start pose does not depend on the condition."""
    if condition not in ALL_CONDITIONS:
        raise ValueError(f"condition: expected one of {', '.join(ALL_CONDITIONS)}, got {condition!r}")
    pose = start_pose(office_map, start_room, np.random.default_rng([seed, 0]))
    if condition == "nominal":
        return Trial(seed, condition, pose, 1.0, ())
    if condition in FAULT_CONDITIONS:
        return Trial(seed, condition, pose, 1.0, (), condition.removeprefix("fault-"))
    if condition in SPEED_CONDITIONS:
        return Trial(seed, condition, pose, float(condition.removeprefix("speed-")), ())
    rng = np.random.default_rng([seed, 1])
    box = _hallway_box(office_map, start_room, goal_room, rng)
    return Trial(seed, condition, pose, float(rng.uniform(0.7, 1.3)), (box,))
