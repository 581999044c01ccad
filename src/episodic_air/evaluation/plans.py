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
from episodic_air.episodes import RunRecord
from episodic_air.errand_plan import errand_noise_seeds, errand_route
from episodic_air.evaluation.conditions import Trial, make_trial
from episodic_air.evaluation.spec import ERRAND_CONDITIONS, ERRANDS, KIDNAPPED, EvaluationSpec
from episodic_air.routes import Route
from episodic_air.seeding import Seeds
from episodic_air.task import room_goal_name
from episodic_air.teaching import record_demonstration_runs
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
    taught_runs: tuple[list[RunRecord], ...] = ()
    """The operator's runs behind ``lessons`` (each leg's demonstrations as driven: the ceiling's rows)."""

    @property
    def routes(self) -> dict[str, Route]:
        """The demonstrator's route to each goal of the plan (``room<N>`` -> route)."""
        return {room_goal_name(leg.goal_room): leg for leg in self.legs}


def _taught(runs: list[RunRecord]) -> list[Demonstration]:
    return [rec.demonstration for rec in runs if rec.demonstration is not None]


def main_route_plan(office: OfficeMap, route: Route, seed: int, condition: str,
                    taught: list[Demonstration], runs: list[RunRecord] | None = None) -> TrialPlan:
    """``condition`` on the trial's main route: one leg, taught ``taught`` before it (``runs``: the
    operator's runs those demonstrations come from, when kept)."""
    trial = make_trial(office, route.start_room, route.goal_room, seed, condition)
    return TrialPlan(trial, (route,), (taught,), (None,), (None if condition == KIDNAPPED else route.start_room,),
                     (f"seed{seed}",), (runs or [],))


def errands_plan(office: OfficeMap, route: Route, seeds: Seeds, spec: EvaluationSpec,
                 taught: list[Demonstration], condition: str = ERRANDS, plan: tuple[int, ...] | None = None,
                 taught_runs: list[RunRecord] | None = None) -> TrialPlan:
    """An errand condition (``errands``, ``errands-speed``): the legs of ``plan`` (default
    ``spec.errands_plan``); a leg equal to the main route (the first only) is taught ``taught`` (the
    demonstrations of ``taught_runs``, when kept), every other route's demonstrations are recorded here
    (route key: the leg's number), in the nominal world whatever the condition."""
    plan = spec.errands_plan if plan is None else plan
    main_pair = (route.start_room, route.goal_room)
    recorded: dict[tuple[int, int], list[Demonstration]] = {main_pair: taught}
    runs: dict[tuple[int, int], list[RunRecord]] = {main_pair: taught_runs or []}
    driven: set[tuple[int, int]] = set()
    legs: list[Route] = []
    lessons: list[list[Demonstration]] = []
    lesson_runs: list[list[RunRecord]] = []
    for i, (a, b) in enumerate(zip(plan, plan[1:], strict=False)):
        main = i == 0 and (a, b) == main_pair
        legs.append(route if main else errand_route(office, a, b, from_arrival=i > 0))
        if (a, b) not in recorded:
            runs[(a, b)] = record_demonstration_runs(office, legs[-1], seeds, spec.demos, i + 1, spec.time_limit_s,
                                                     from_arrival=i > 0)
            recorded[(a, b)] = _taught(runs[(a, b)])
        lessons.append([] if (a, b) in driven else recorded[(a, b)])
        lesson_runs.append([] if (a, b) in driven else runs[(a, b)])
        driven.add((a, b))
    trial = make_trial(office, plan[0], plan[1], seeds.seed, condition)
    return TrialPlan(trial, tuple(legs), tuple(lessons), tuple(errand_noise_seeds(seeds, len(legs))),
                     tuple(leg.start_room for leg in legs),
                     tuple(f"seed{seeds.seed}_leg{i + 1}" for i in range(len(legs))), tuple(lesson_runs))


def trial_plans(office: OfficeMap, route: Route, seed: int, spec: EvaluationSpec,
                errands: tuple[int, ...] | None = None) -> dict[str, TrialPlan]:
    """The plan of every condition of ``spec`` for trial ``seed``: the main route's demonstrations recorded
    once (route key 0), shared by every condition; ``errands``: the errand plan (default ``spec.errands_plan``)."""
    seeds = Seeds(seed)
    runs = record_demonstration_runs(office, route, seeds, spec.demos, 0, spec.time_limit_s)
    taught = _taught(runs)
    return {cond: errands_plan(office, route, seeds, spec, taught, cond, errands, runs) if cond in ERRAND_CONDITIONS
            else main_route_plan(office, route, seed, cond, taught, runs) for cond in spec.conditions}
