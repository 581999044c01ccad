"""Each condition of a trial as a plan of legs, driven by the one loop of :func:`~episodic_air.episodes.drive_legs`.

A :class:`TrialPlan` holds the condition's world (:class:`~episodic_air.evaluation.conditions.Trial`),
its legs in order, what is taught right before each leg, the noise stream each leg restarts from
and how the rows and bags name each leg. Every condition but the errand ones is one leg, the trial's
main route, in the simulation's own noise stream; ``errands`` (and ``errands-speed``) is the plan's
legs, each from where the last one ended with a noise stream of its own (as the ``errands`` command
drives them), a leg taught right before it the first time its route comes up.
"""

from __future__ import annotations

from dataclasses import dataclass

from episodic_air.controller import Demonstration
from episodic_air.errand_plan import errand_noise_seeds, errand_route
from episodic_air.evaluation.conditions import Trial, make_trial
from episodic_air.evaluation.spec import ERRAND_CONDITIONS, ERRANDS, KIDNAPPED, EvaluationSpec
from episodic_air.routes import Route
from episodic_air.seeding import Seeds
from episodic_air.task import room_goal_name
from episodic_air.teaching import record_demonstrations
from episodic_air.world.maps import OfficeMap

__all__ = ["TrialPlan", "errands_plan", "main_route_plan", "trial_plans"]


@dataclass(frozen=True)
class TrialPlan:
    """One condition of one trial: its world and its legs (see the module doc)."""

    trial: Trial
    legs: tuple[Route, ...]
    lessons: tuple[list[Demonstration], ...]
    """What is taught right before each leg (a leg whose route was taught before: nothing)."""
    noise_seeds: tuple[int | None, ...]
    """The seed each leg's noise stream restarts from (``None``: the simulation's stream goes on)."""
    from_rooms: tuple[int | None, ...]
    """The room each leg's row says it started from (``None``: not a room, a kidnapped start)."""
    record_names: tuple[str, ...]
    """Each leg's bag under ``<controller>/<condition>/`` (``evaluate --record``)."""

    @property
    def routes(self) -> dict[str, Route]:
        """The demonstrator's route to each goal of the plan (``room<N>`` -> route)."""
        return {room_goal_name(leg.goal_room): leg for leg in self.legs}


def main_route_plan(office: OfficeMap, route: Route, seed: int, condition: str,
                    taught: list[Demonstration]) -> TrialPlan:
    """``condition`` on the trial's main route: one leg, taught ``taught`` before it."""
    trial = make_trial(office, route.start_room, route.goal_room, seed, condition)
    return TrialPlan(trial, (route,), (taught,), (None,), (None if condition == KIDNAPPED else route.start_room,),
                     (f"seed{seed}",))


def errands_plan(office: OfficeMap, route: Route, seeds: Seeds, spec: EvaluationSpec,
                 taught: list[Demonstration], condition: str = ERRANDS) -> TrialPlan:
    """An errand condition (``errands``, ``errands-speed``): the legs of ``spec.errands_plan``; a leg
    equal to the main route (the first only) is taught ``taught``, every other route's demonstrations are
    recorded here (route key: the leg's number), in the nominal world whatever the condition."""
    plan = spec.errands_plan
    recorded: dict[tuple[int, int], list[Demonstration]] = {(route.start_room, route.goal_room): taught}
    driven: set[tuple[int, int]] = set()
    legs: list[Route] = []
    lessons: list[list[Demonstration]] = []
    for i, (a, b) in enumerate(zip(plan, plan[1:], strict=False)):
        main = i == 0 and (a, b) == (route.start_room, route.goal_room)
        legs.append(route if main else errand_route(office, a, b, from_arrival=i > 0))
        if (a, b) not in recorded:
            recorded[(a, b)] = record_demonstrations(office, legs[-1], seeds, spec.demos, i + 1, spec.time_limit_s,
                                                     from_arrival=i > 0)
        lessons.append([] if (a, b) in driven else recorded[(a, b)])
        driven.add((a, b))
    trial = make_trial(office, plan[0], plan[1], seeds.seed, condition)
    return TrialPlan(trial, tuple(legs), tuple(lessons), tuple(errand_noise_seeds(seeds, len(legs))),
                     tuple(leg.start_room for leg in legs),
                     tuple(f"seed{seeds.seed}_leg{i + 1}" for i in range(len(legs))))


def trial_plans(office: OfficeMap, route: Route, seed: int, spec: EvaluationSpec) -> dict[str, TrialPlan]:
    """The plan of every condition of ``spec`` for trial ``seed``: the main route's demonstrations recorded
    once (route key 0), shared by every condition."""
    seeds = Seeds(seed)
    taught = record_demonstrations(office, route, seeds, spec.demos, 0, spec.time_limit_s)
    return {cond: errands_plan(office, route, seeds, spec, taught, cond) if cond in ERRAND_CONDITIONS
            else main_route_plan(office, route, seed, cond, taught) for cond in spec.conditions}
