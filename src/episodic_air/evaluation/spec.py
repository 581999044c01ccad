"""What one evaluation runs, in one picklable spec: controllers, conditions, seeds, route and settings.

``episodic-air evaluate`` builds an :class:`EvaluationSpec` from its options
(:func:`episodic_air.commands.evaluate.spec_from_args`), :func:`~episodic_air.evaluation.evaluate.evaluate`
runs it, and every trial carries it to its worker process or Ray task
(:func:`~episodic_air.evaluation.trial.run_trial`). Light on purpose (``typing`` only):
the command line reads its defaults and the conditions' names here before anything is loaded.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    from episodic_air.config import AIRConfig
    from episodic_air.routes import Route
    from episodic_air.world.maps import OfficeMap

__all__ = ["CONDITIONS", "DEFAULT_CONTROLLERS", "DEFAULT_ROUTE", "ERRANDS", "ERRANDS_SPEED", "ERRANDS_PLAN",
           "ERRAND_CONDITIONS", "KIDNAPPED", "REPORTED_FIRST_BUILDING", "SECONDS_PER_BUILDING_LEG", "SECONDS_PER_LEG",
           "SPEED_CONDITIONS", "EvaluationSpec", "TrialWorld", "estimate_minutes"]

KIDNAPPED = "kidnapped"
ERRANDS = "errands"
ERRANDS_SPEED = "errands-speed"
"""The errand plan with the robot's drive scaled on every leg by the trial's ``perturbed`` speed factor
(the demonstrations stay nominal), so that no leg runs at its demonstrations' pace. No box: the main
route's box can stand in the mouth of the side hallway an errand leg turns into or out of, where
the ground-truth switcher fails too."""
ERRAND_CONDITIONS = (ERRANDS, ERRANDS_SPEED)
"""The conditions that drive the errand plan (success per leg)."""
CONDITIONS = ("nominal", "perturbed", KIDNAPPED)
"""The conditions ``evaluate`` runs by default (``--faults``, ``--speeds``, ``--errands`` add more)."""
SPEED_CONDITIONS = tuple(f"speed-{s:.1f}" for s in (0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3))
"""The nominal world with the robot's drive scaled by one fixed factor each (``evaluate --speeds``):
the speed part of ``perturbed`` alone, factor by factor; ``speed-1.0`` is the nominal trial itself."""
ERRANDS_PLAN = (8, 2, 9, 5, 8)
"""The office errand of ``evaluate``'s ``errands`` condition: four legs, one through the junction
into Room 9 and one back out of it."""
DEFAULT_ROUTE = "room8_to_room2"
"""The main route of a trial unless another is named or planned."""
DEFAULT_CONTROLLERS = ("air", "switching")
"""The controllers ``evaluate`` runs unless others are named: AIR and the schemata alone (minutes, not hours)."""
REPORTED_FIRST_BUILDING = 10000
"""The first generated building of reported figures (``--first-building``'s default); seeds below are for
tuning. :data:`episodic_air.buildings.FIRST_REPORTED_SEED` is the home of the rule; this copy lets
the command line's defaults load no numpy (``tests/evaluation/test_buildings.py`` checks the two agree)."""


SECONDS_PER_LEG = 0.5
"""Approximate CPU seconds one driven leg costs on one core on a shipped map (a demonstration or a controller's
leg, time-outs included): measured at 0.4 s with ``air`` and ``switching`` on the office (68 legs, 28 s);
the peers that train a model cost more."""
SECONDS_PER_BUILDING_LEG = 1.5
"""The same on generated buildings, where more legs fail and run to the time limit: measured at 1.5 s
(``evaluate --buildings 3 --first-building 0 --demos 2 --errands``: 68 legs, 104 s)."""


def estimate_minutes(spec: EvaluationSpec, workers: int) -> float:
    """About how many minutes ``spec`` runs on ``workers`` processes: :data:`SECONDS_PER_LEG` (on generated
    buildings :data:`SECONDS_PER_BUILDING_LEG`) times the legs driven -- per trial, ``demos``
    demonstrations of the main route and of each further errand leg, and every controller's legs under
    every condition (an errand: its plan's legs; on generated buildings 3.5, the mean of 3 and 4)."""
    errand_legs = 3.5 if spec.first_building is not None else float(len(spec.errands_plan) - 1)
    legs = sum(errand_legs if c in ERRAND_CONDITIONS else 1.0 for c in spec.conditions)
    demos = spec.demos * (1.0 + (errand_legs - 1.0 if spec.drives_errands else 0.0))
    cost = SECONDS_PER_LEG if spec.first_building is None else SECONDS_PER_BUILDING_LEG
    per_trial = cost * (demos + legs * (len(spec.controllers) + len(spec.variants)))
    return spec.trials * per_trial / max(1, workers) / 60.0


class TrialWorld(NamedTuple):
    """Where one trial drives: the map, the main route and the errand plan (and, on a generated
    building, its seed)."""

    office: OfficeMap
    route: Route
    errands_plan: tuple[int, ...]
    building: int | None = None


class EvaluationSpec(NamedTuple):
    """Every controller under every condition on trials ``first_seed .. first_seed + trials - 1``.

    A named tuple, not a dataclass: ``dataclasses`` loads ``inspect``, some 20 ms of every
    ``--help``, and the command line builds its defaults from this class."""

    controllers: tuple[str, ...]
    """Registered controllers by name (:data:`~episodic_air.evaluation.controllers.CONTROLLERS`), in order."""
    conditions: tuple[str, ...] = CONDITIONS
    trials: int = 20
    first_seed: int = 0
    demos: int = 5
    """Demonstrations of each route per trial."""
    route: str = DEFAULT_ROUTE
    """A shipped route name or a route TOML: the trial's main route (unless ``planned``)."""
    planned: tuple[str, int, int] | None = None
    """(map, start room, goal room): the main route planned from the map instead of ``route``."""
    config: AIRConfig | None = None
    """The configuration of the ``air`` and ``air-full`` controllers (``None``: the default)."""
    variants: tuple[tuple[str, AIRConfig], ...] = ()
    """Extra AIR controllers by name and configuration (the ablation's steps), run after ``controllers``."""
    errands_plan: tuple[int, ...] = ERRANDS_PLAN
    """The rooms of the ``errands`` condition, in order (each consecutive pair a leg)."""
    record: str | None = None
    """A folder: every leg is also written there as a ROS 2 bag (``evaluate --record``)."""
    time_limit_s: float = 300.0
    """Simulated seconds each leg may take (the leg's default, :data:`~episodic_air.task.DEFAULT_TIME_LIMIT_S`)."""
    first_building: int | None = None
    """Set: trial ``first_seed + i`` drives generated building ``first_building + i``, its own room pair and
    errand plan drawn from the building's seed (:meth:`trial_world`); ``None``: every trial on one map."""

    @property
    def drives_errands(self) -> bool:
        """Does a condition of this spec drive the errand plan (:data:`ERRAND_CONDITIONS`)?"""
        return any(c in ERRAND_CONDITIONS for c in self.conditions)

    @property
    def seeds(self) -> range:
        """The trial seeds, in order."""
        return range(self.first_seed, self.first_seed + self.trials)

    def building_of(self, seed: int) -> int | None:
        """The generated building trial ``seed`` drives (``None``: the spec's one map)."""
        return None if self.first_building is None else self.first_building + seed - self.first_seed

    @property
    def buildings(self) -> range | None:
        """The building seeds of the trials, in order (``None``: one map for every trial)."""
        return None if self.first_building is None else range(self.first_building, self.first_building + self.trials)

    def trial_world(self, seed: int) -> TrialWorld:
        """Where trial ``seed`` drives: on a generated building, the building of :meth:`building_of`, a room
        pair with at least 3 m of hallway between the doors and an errand plan that starts with that pair
        and visits 4-5 rooms, each drawn from the building seed's own stream
        (:mod:`episodic_air.evaluation.building_trials`); else :meth:`main_route` and ``errands_plan``."""
        building = self.building_of(seed)
        if building is None:
            office, route = self.main_route()
            return TrialWorld(office, route, self.errands_plan)
        from episodic_air.evaluation.building_trials import building as building_map
        from episodic_air.evaluation.building_trials import building_rng, errand_plan, room_pairs_with_hallway
        from episodic_air.planner import plan_route

        office = building_map(building)
        a, b = room_pairs_with_hallway(office, building_rng(building, "pairs"), 1)[0]
        plan = errand_plan(office, building_rng(building, "errands"), starts=(a, b))
        return TrialWorld(office, plan_route(office, a, b), plan, building)

    def main_route(self) -> tuple[OfficeMap, Route]:
        """The map and the trial's main route (a route file, or planned from the map); a bad route or
        map raises the loader's one-line error. (On generated buildings each trial has its own:
        :meth:`trial_world`.)"""
        # Imported here: the command line imports this module before anything is loaded.
        from episodic_air.planner import plan_route
        from episodic_air.routes import load_route
        from episodic_air.world.maps import load_map

        if self.planned is not None:
            office = load_map(self.planned[0])
            return office, plan_route(office, self.planned[1], self.planned[2])
        route = load_route(self.route)
        return load_map(route.map), route
