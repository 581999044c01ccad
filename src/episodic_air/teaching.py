"""Teaching a route: demonstrations by the ground-truth operator in the noisy office.

Every demonstration ``k`` of route key ``r`` has its own streams (``seeds.demonstration(k, r)``: its
noise, its start), so that one more demonstration or another route changes none of the others. A
demonstration starts at the start room's centre facing its door (the CLI's and ``evaluate``'s
routes), or (``from_arrival``) where a robot that has just arrived in the start room stands
(:func:`arrival_pose`: the next leg of an errand). ``evaluate``'s trials, ``errands`` and the
experiments teach through here.
"""

from __future__ import annotations

import math

import numpy as np

from episodic_air.agent_config import behavior_table
from episodic_air.behavior.subsystem import default_library
from episodic_air.controller import Demonstration
from episodic_air.demonstration import demonstrate_leg
from episodic_air.episodes import RunRecord
from episodic_air.memory import EpisodicMemory
from episodic_air.routes import Route
from episodic_air.seeding import Seeds
from episodic_air.task import DEFAULT_GOAL_DEPTH_M, DEFAULT_TIME_LIMIT_S
from episodic_air.world.maps import OfficeMap
from episodic_air.world.noisy import noisy_simulation
from episodic_air.world.pioneer import OBS_DIM
from episodic_air.world.simulation import Pose, start_pose

__all__ = ["arrival_pose", "record_demonstration_runs", "record_demonstrations"]


def arrival_pose(office: OfficeMap, room: int, rng: np.random.Generator, depth_m: float = DEFAULT_GOAL_DEPTH_M,
                 jitter_xy: float = 0.3, jitter_yaw_deg: float = 15.0) -> Pose:
    """Where a robot that has just arrived in ``room`` stands: ``depth_m`` + 0.1..0.4 m inside its door,
    facing into the room, +-``jitter_xy`` m across the door and +-``jitter_yaw_deg``: the start of a
    demonstration of a leg that continues from an arrival."""
    door = office.door_of(room)
    x, y = door.inside(depth_m + float(rng.uniform(0.1, 0.4)))
    nx, ny = door.normal
    across = float(rng.uniform(-jitter_xy, jitter_xy))
    yaw = math.atan2(-ny, -nx) + math.radians(float(rng.uniform(-jitter_yaw_deg, jitter_yaw_deg)))
    return (x + across * -ny, y + across * nx, math.atan2(math.sin(yaw), math.cos(yaw)))


def record_demonstrations(office: OfficeMap, route: Route, seeds: Seeds, n: int, route_key: int = 0,
                          time_limit_s: float = DEFAULT_TIME_LIMIT_S, first: int = 0, from_arrival: bool = False
                          ) -> list[Demonstration]:
    """Demonstrations ``first..n-1`` of ``route`` (see the module doc), as the learners are taught them."""
    runs = record_demonstration_runs(office, route, seeds, n, route_key, time_limit_s, first, from_arrival)
    return [rec.demonstration for rec in runs if rec.demonstration is not None]


def record_demonstration_runs(office: OfficeMap, route: Route, seeds: Seeds, n: int, route_key: int = 0,
                              time_limit_s: float = DEFAULT_TIME_LIMIT_S, first: int = 0, from_arrival: bool = False
                              ) -> list[RunRecord]:
    """:func:`record_demonstrations` with each run's record kept (its poses: where each event was taught)."""
    # The operator alone drives each run; every learner is taught from the record afterwards.
    ids, by_id = behavior_table(EpisodicMemory(OBS_DIM), default_library())
    where = arrival_pose if from_arrival else start_pose
    out = []
    for k in range(first, n):
        s = seeds.demonstration(k, route_key)
        start = where(office, route.start_room, s.rng("start"))
        rec = demonstrate_leg(noisy_simulation(office, s), route, office, start, ids, by_id, time_limit_s)
        assert rec.demonstration is not None
        out.append(rec)
    return out
