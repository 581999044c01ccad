"""Every condition of a trial is a plan of legs: the main route's one leg, or the errand's legs."""

from __future__ import annotations

import pytest

from episodic_air.evaluation.conditions import make_trial
from episodic_air.evaluation.plans import trial_plans
from episodic_air.evaluation.spec import EvaluationSpec
from episodic_air.evaluation.trial import run_trial
from episodic_air.seeding import Seeds

SPEC = EvaluationSpec(("switching",), ("nominal", "kidnapped", "errands"), demos=1, route="tiny_room1_to_room2",
                      errands_plan=(1, 2, 1, 2), time_limit_s=90.0)


def test_the_plans_of_a_trial() -> None:
    office, route = SPEC.main_route()
    plans = trial_plans(office, route, 3, SPEC)
    nominal, kidnapped, errands = plans["nominal"], plans["kidnapped"], plans["errands"]
    for plan, start in ((nominal, 1), (kidnapped, None)):  # the main route, in the simulation's own noise stream
        assert plan.legs == (route,) and plan.noise_seeds == (None,) and plan.from_rooms == (start,)
        assert plan.record_names == ("seed3",) and plan.routes == {"room2": route}
    assert nominal.lessons[0] is kidnapped.lessons[0] and len(nominal.lessons[0]) == 1  # recorded once, shared
    assert nominal.trial == make_trial(office, 1, 2, 3, "nominal")
    assert kidnapped.trial.pose != nominal.trial.pose
    # The errand: each leg from where the last ended, its own noise stream, a route taught the first time only.
    assert [(leg.start_room, leg.goal_room) for leg in errands.legs] == [(1, 2), (2, 1), (1, 2)]
    assert errands.legs[0] is route and errands.lessons[0] is nominal.lessons[0]
    assert [d.goal for d in errands.lessons[1]] == ["room1"] and errands.lessons[2] == []
    assert errands.noise_seeds == tuple(Seeds(3).int_seed("noise", i) for i in range(3))
    assert errands.from_rooms == (1, 2, 1) and errands.record_names == ("seed3_leg1", "seed3_leg2", "seed3_leg3")
    assert errands.trial.pose == nominal.trial.pose


def test_a_trial_drives_every_plan_through_one_loop() -> None:
    rows = run_trial(3, SPEC)
    assert [(r["condition"], r["leg"], r["start_room"], r["goal_room"]) for r in rows] == [
        ("nominal", 0, 1, 2), ("kidnapped", 0, None, 2), ("errands", 0, 1, 2), ("errands", 1, 2, 1),
        ("errands", 2, 1, 2)]
    # the main route and the errand's legs arrive; kidnapped, the ground-truth switcher starts its
    # route's exit_room on the hallway (a short one here: the room scan's walls do not tell it from
    # a room) and may not: only that its row was driven is checked
    assert all(r["success"] for r in rows if r["condition"] != "kidnapped")
    assert [r["time_s"] > 0 for r in rows if r["condition"] == "kidnapped"] == [True]
    office, route = SPEC.main_route()
    for before, leg in zip(rows[2:], rows[3:], strict=False):  # each leg starts where the last one arrived
        x, y, _ = leg["start_pose"]
        assert office.rooms[before["goal_room"]].contains(x, y, margin=route.goal_depth)
    assert rows[2]["start_pose"] == pytest.approx(rows[0]["start_pose"])  # the errand starts where nominal does


def test_errands_at_speed_are_the_errand_at_the_perturbed_trials_speed_without_its_box() -> None:
    spec = SPEC._replace(conditions=("perturbed", "errands", "errands-speed"))
    assert spec.drives_errands and not SPEC._replace(conditions=("nominal", "perturbed")).drives_errands
    office, route = spec.main_route()
    speeds = []
    for seed in (3, 4):
        plans = trial_plans(office, route, seed, spec)
        perturbed, errands, at_speed = plans["perturbed"], plans["errands"], plans["errands-speed"]
        assert perturbed.trial.obstacles and not at_speed.trial.obstacles  # the box left out
        assert at_speed.trial.speed_scale == perturbed.trial.speed_scale != 1.0 == errands.trial.speed_scale
        assert 0.7 <= at_speed.trial.speed_scale <= 1.3
        assert at_speed.trial.pose == errands.trial.pose
        # The same legs, noise streams and lessons (recorded in the nominal world) as the nominal errand.
        assert at_speed.legs == errands.legs and at_speed.noise_seeds == errands.noise_seeds
        assert [[d.goal for d in lesson] for lesson in at_speed.lessons] == [
            [d.goal for d in lesson] for lesson in errands.lessons]
        speeds.append(at_speed.trial.speed_scale)
    assert speeds[0] != speeds[1]  # another seed, another speed
