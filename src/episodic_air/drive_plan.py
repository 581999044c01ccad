"""What ``demo``, ``train`` and ``run`` will drive, checked before any file is touched.

:func:`plan_drive` turns the command's choices (a route file, or a map with start and goal rooms;
an optional start pose) into a :class:`DrivePlan`, and raises a one-line ``ValueError`` naming the
option for every problem, before any file or folder is created; :func:`check_memory_file` and
:func:`open_run_memory` check the memory file a drive writes or reads. :mod:`episodic_air.drives`
then drives the plan. Light on purpose (no simulator, no numba, no matplotlib): a command refuses
bad input before any of them is loaded.

Poses are in the map's frame: metres, x to the right (east) and y up (north) of the map's drawing,
yaw in degrees counter-clockwise from +x on the command line (radians inside).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

from episodic_air.behavior.subsystem import default_library
from episodic_air.config import AIRConfig
from episodic_air.errand_plan import RouteLedger
from episodic_air.memory import EpisodicMemory, MemoryFileError
from episodic_air.planner import check_room, plan_route
from episodic_air.robot import OBS_DIM
from episodic_air.routes import Route, check_on_map, load_route
from episodic_air.world.maps import MAPS, OfficeMap, load_map

if TYPE_CHECKING:  # pragma: no cover
    from episodic_air.world.simulation import Pose

__all__ = ["DrivePlan", "check_memory_file", "open_run_memory", "parse_pose", "plan_drive"]


@dataclass(frozen=True)
class DrivePlan:
    """What a command drives, checked before any file is opened or created.

    ``route`` is ``None`` only for ``run --start`` without ``--from``; ``pose`` is the ``--start`` pose
    (radians)."""

    route: Route | None
    office: OfficeMap
    config: AIRConfig
    goal_room: int
    pose: Pose | None

    @cached_property
    def floor_m(self) -> float:
        """The shortest path from the start (room centre or ``--start`` pose) to the goal room (m); a
        ``ValueError`` if the ``--start`` pose has none. Found when first asked for (:func:`plan_drive` asks
        at once for a ``--start`` pose), so that the checks of the memory and the config come before scipy."""
        # Imported here, not at the top: scipy's graph search takes long to load, and no other check needs it.
        from episodic_air.world.shortest_path import shortest_path, shortest_path_from

        if self.pose is not None:
            return shortest_path_from(self.office, (self.pose[0], self.pose[1]), self.goal_room).length
        assert self.route is not None  # without --start, --from (or --route) is required
        return shortest_path(self.office, self.route.start_room, self.route.goal_room).length


def parse_pose(text: str, option: str = "--start") -> Pose:
    """``"X,Y,YAW_DEG"`` (m, m, degrees) -> ``(x, y, yaw_rad)``; anything else is a one-line ValueError."""
    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise ValueError(f"{option}: expected X,Y,YAW_DEG (m, m, degrees), got {text!r}")
    return (values[0], values[1], math.radians(values[2]))


def plan_drive(config: AIRConfig, *, route: str | None = None, map_name: str | None = None,
               from_room: int | None = None, to_room: int | None = None, start: str | None = None) -> DrivePlan:
    """The route (a file, or planned from ``map_name``/``from_room``/``to_room``), map and start pose,
    all checked before any file is opened or created; every problem is a one-line ``ValueError``."""
    planned = map_name is not None or from_room is not None or to_room is not None
    if route is not None and planned:
        raise ValueError("--route names its own map and rooms: give either --route or --map/--from/--to")
    the_route: Route | None
    if planned:
        if to_room is None:
            raise ValueError("--to: the goal room is required with --map/--from")
        if from_room is None and start is None:
            raise ValueError("--from: the start room is required (or, for run, --start X,Y,YAW_DEG)")
        name = map_name or "office"
        if name not in MAPS and not Path(name).is_file():
            raise ValueError(f"--map: {name!r} is neither a shipped map ({', '.join(MAPS.names())}) nor a map file")
        office = load_map(name)
        if from_room is None:
            the_route = None
            check_room(office, to_room)
        else:
            the_route = plan_route(office, from_room, to_room)
    else:
        the_route = load_route(route or "room8_to_room2", default_library())
        office = load_map(the_route.map)
        check_on_map(the_route, office)
    goal_room = to_room if the_route is None else the_route.goal_room
    assert goal_room is not None
    if start is None:
        return DrivePlan(the_route, office, config, goal_room, None)
    pose = parse_pose(start)
    x, y = pose[0], pose[1]
    if office.room_at(x, y) is None and not office.in_hallway(x, y):
        raise ValueError(f"--start: ({x:g}, {y:g}) is not on the floor of map '{office.name}' "
                         f"(see 'episodic-air map {office.name}')")
    if office.rooms[goal_room].contains(x, y, 1.0):
        raise ValueError(f"--start: ({x:g}, {y:g}) is already in the goal room {goal_room}")
    plan = DrivePlan(the_route, office, config, goal_room, pose)
    try:
        plan.floor_m  # noqa: B018 - found now: a pose with no path to the goal room is refused here
    except ValueError as exc:
        raise ValueError(f"--start: ({x:g}, {y:g}): {exc}") from None
    return plan


def check_memory_file(path: Path, *, create: bool) -> list[str]:
    """Check the memory file a command will write, before anything is written: an existing file must be a
    memory of the Pioneer's 32 readings (opened read-only), a new one (``create``) needs its folder. Returns
    the behavior specs it registers, in id order. Every problem is a one-line :class:`MemoryFileError`."""
    if not path.exists():
        if not create:
            raise MemoryFileError(f"{path}: no such memory file (record one with 'episodic-air train')")
        if not path.parent.is_dir():
            raise MemoryFileError(f"{path}: cannot create a memory file (no directory {path.parent})")
        RouteLedger(path)  # a stray ledger beside it must be one
        return []
    with EpisodicMemory.open(path, readonly=True, snapshot=True) as disk:
        if disk.m != OBS_DIM:
            raise MemoryFileError(f"{path}: stores m = {disk.m} readings, the Pioneer gives {OBS_DIM}")
        specs = [disk.behavior_spec(i) for i in range(len(disk.behaviors_table()))]
    RouteLedger(path)
    return specs


def open_run_memory(path: Path) -> EpisodicMemory:
    """A copy in RAM of the memory file that ``run`` drives with (read-only: the file is not touched), or a
    one-line :class:`MemoryFileError` (no such file, not a memory, not the Pioneer's 32 readings)."""
    if not path.exists():
        raise MemoryFileError(f"{path}: no such memory file (record one with 'episodic-air train')")
    ram = EpisodicMemory.copy_in_ram(path)
    if ram.m != OBS_DIM:
        raise MemoryFileError(f"{path}: stores m = {ram.m} readings, the Pioneer gives {OBS_DIM}")
    from episodic_air.logs.importer import refuse_opaque  # a log's labels that name no schema cannot be driven

    refuse_opaque([ram.behavior_spec(i) for i in range(len(ram.behaviors_table()))], str(path))
    return ram
