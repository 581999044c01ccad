"""The simulated world: maps as data, the Pioneer 2-DX, the MuJoCo office, path floor, pictures.

Submodules: :mod:`~episodic_air.world.maps` (TOML maps and the ``MAPS`` registry),
:mod:`~episodic_air.world.office_map` (:class:`OfficeMap`: rooms, doors, hallways, walls),
:mod:`~episodic_air.world.pioneer` (geometry and limits), :mod:`~episodic_air.world.mjcf` (model
generation), :mod:`~episodic_air.world.simulation` (:class:`OfficeSimulation`),
:mod:`~episodic_air.world.raycast` (independent numpy sonar), :mod:`~episodic_air.world.shortest_path`
and :mod:`~episodic_air.world.render` (matplotlib, imported on demand); :mod:`~episodic_air.world.noisy`
(the runs' noisy office and seeded start poses), :mod:`~episodic_air.world.map_info` (where things are).
The names below are loaded from their submodule on first use.
"""

from __future__ import annotations

_HOMES = {
    "MAPS": "maps", "Door": "maps", "Hallway": "maps", "MapError": "maps", "Obstacle": "maps", "OfficeMap": "maps",
    "Room": "maps", "load_map": "maps", "register_map": "maps", "ShortestPath": "shortest_path",
    "shortest_path": "shortest_path", "shortest_path_between": "shortest_path", "GroundTruth": "simulation",
    "OfficeSimulation": "simulation", "start_pose": "simulation",
}

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing
if TYPE_CHECKING:
    from typing import Any

    from episodic_air.world.maps import MAPS, Door, Hallway, MapError, Obstacle, OfficeMap, Room, load_map, register_map
    from episodic_air.world.shortest_path import ShortestPath, shortest_path, shortest_path_between
    from episodic_air.world.simulation import GroundTruth, OfficeSimulation, start_pose

__all__ = [
    "MAPS",
    "Door",
    "GroundTruth",
    "Hallway",
    "MapError",
    "Obstacle",
    "OfficeMap",
    "OfficeSimulation",
    "Room",
    "ShortestPath",
    "load_map",
    "register_map",
    "shortest_path",
    "shortest_path_between",
    "start_pose",
]


def __getattr__(name: str) -> Any:
    """The names above, from their submodule on first use: ``import episodic_air.world.maps`` loads no
    MuJoCo (start-up time of the commands that only read a map)."""
    if name in _HOMES:
        from importlib import import_module  # here, not at the top: only a name's first use needs it

        return getattr(import_module(f"episodic_air.world.{_HOMES[name]}"), name)
    raise AttributeError(f"module 'episodic_air.world' has no attribute {name!r}")
