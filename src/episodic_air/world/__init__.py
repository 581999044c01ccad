"""The simulated world: maps as data, the Pioneer 2-DX, the MuJoCo office, path floor, pictures.

Submodules: :mod:`~episodic_air.world.maps` (TOML maps and the ``MAPS`` registry),
:mod:`~episodic_air.world.office_map` (:class:`OfficeMap`: rooms, doors, hallways, walls),
:mod:`~episodic_air.world.pioneer` (geometry and limits), :mod:`~episodic_air.world.mjcf` (model
generation), :mod:`~episodic_air.world.simulation` (:class:`OfficeSimulation`),
:mod:`~episodic_air.world.raycast` (independent numpy sonar), :mod:`~episodic_air.world.shortest_path`
and :mod:`~episodic_air.world.render` (matplotlib, imported on demand).
"""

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
