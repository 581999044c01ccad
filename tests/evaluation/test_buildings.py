"""`evaluate` on generated buildings: each trial its own building, pair and errand plan, named in its rows."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from episodic_air.cli import build_parser, main
from episodic_air.commands.evaluate import estimate_line, spec_from_args
from episodic_air.evaluation.building_trials import building, building_rng, errand_plan, room_pairs_with_hallway
from episodic_air.evaluation.conditions import box_stretches, make_trial
from episodic_air.evaluation.evaluate import evaluate
from episodic_air.evaluation.spec import (
    REPORTED_FIRST_BUILDING,
    SECONDS_PER_BUILDING_LEG,
    SECONDS_PER_LEG,
    EvaluationSpec,
)
from episodic_air.evaluation.trial import run_trial
from episodic_air.planner import hallway_route
from episodic_air.world.maps import load_map

TIMING = ("act_us_median", "matching_us_median")  # wall-clock fields: the only ones a rerun may change


def _spec(*argv: str) -> EvaluationSpec:
    return spec_from_args(build_parser().parse_args(["evaluate", *argv]))


@pytest.mark.parametrize("argv, message", [
    (["--buildings", "0"], "--buildings: expected an integer >= 1"),
    (["--buildings", "2", "--map", "office", "--from", "1", "--to", "2"], "give either --buildings or --map"),
    (["--buildings", "2", "--route", "room8_to_room2"], "give either --buildings or --route"),
    (["--buildings", "2", "--trials", "3"], "--trials: with --buildings N each trial is one building"),
    (["--buildings", "2", "--errands", "--errands-plan", "1,2"], "--errands-plan: with --buildings"),
    (["--first-building", "3"], "--first-building: only with --buildings"),
])
def test_bad_building_options_are_refused_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                      argv: list[str], message: str) -> None:
    out = tmp_path / "eval"
    code = main(["evaluate", "--workers", "1", "--out", str(out), *argv])
    err = capsys.readouterr().err.strip()
    assert code == 2 and message in err and len(err.splitlines()) == 1, err
    assert not out.exists()


def test_building_options_land_in_the_spec() -> None:
    spec = _spec("--buildings", "3", "--first-building", "7")
    assert (spec.trials, spec.first_building, spec.buildings) == (3, 7, range(7, 10))
    assert [spec.building_of(s) for s in spec.seeds] == [7, 8, 9]
    assert _spec("--buildings", "2").first_building == REPORTED_FIRST_BUILDING == 10000
    from episodic_air.buildings import FIRST_REPORTED_SEED

    assert FIRST_REPORTED_SEED == REPORTED_FIRST_BUILDING  # the light copy agrees with the rule's home
    assert _spec().first_building is None and _spec().buildings is None
    assert _spec().controllers == ("air", "switching")


def test_the_estimate_counts_every_leg() -> None:
    # office: 20 trials x (5 demonstrations + 3 conditions x 2 controllers) legs, on 2 workers
    spec = _spec()
    minutes = 20 * (5 + 3 * 2) * SECONDS_PER_LEG / 2 / 60
    assert estimate_line(spec, 2) == f"evaluate: 20 trials x 2 controllers x 3 conditions, about {minutes:.1f} min " \
                                     "on 2 workers"
    # errands 8,2,9,5,8: 4 legs, 3 of them taught besides the main route; 1 controller, 1 worker
    spec = _spec("--trials", "6", "--controllers", "air", "--conditions", "nominal", "--errands")
    minutes = 6 * (5 * 4 + (1 + 4) * 1) * SECONDS_PER_LEG / 60
    assert f"about {minutes:.1f} min on 1 worker" in estimate_line(spec, 1)
    # 200 buildings, errands of 3.5 legs on average: 5 x 3.5 demonstrations, (3 + 3.5) legs x 2 controllers
    spec = _spec("--buildings", "200", "--errands")
    minutes = 200 * (5 * 3.5 + 6.5 * 2) * SECONDS_PER_BUILDING_LEG / 2 / 60
    assert estimate_line(spec, 2) == (f"evaluate: 200 trials x 2 controllers x 4 conditions, about {minutes:.0f} min "
                                      "on 2 workers")


def test_two_building_seeds_give_two_maps_pairs_and_plans_and_one_seed_the_same() -> None:
    spec = EvaluationSpec(("switching",), trials=2, first_building=3)
    a, b = spec.trial_world(0), spec.trial_world(1)
    assert (a.building, b.building) == (3, 4) and a.office.name == "building-3" != b.office.name
    assert not (a.office.walls.shape == b.office.walls.shape and np.array_equal(a.office.walls, b.office.walls))
    assert ((a.route.start_room, a.route.goal_room, a.errands_plan)
            != (b.route.start_room, b.route.goal_room, b.errands_plan))
    again = spec.trial_world(0)
    assert (again.route, again.errands_plan) == (a.route, a.errands_plan)
    assert np.array_equal(again.office.walls, a.office.walls)
    # the plan starts with the trial's pair and visits 4-5 rooms, never one twice in a row
    for w in (a, b):
        assert w.errands_plan[:2] == (w.route.start_room, w.route.goal_room) and 4 <= len(w.errands_plan) <= 5
        assert all(x != y for x, y in zip(w.errands_plan, w.errands_plan[1:], strict=False))


def test_drawn_pairs_have_hallway_to_be_kidnapped_onto() -> None:
    office = building(11)
    for a, b in room_pairs_with_hallway(office, building_rng(11, "pairs"), 20):
        poly = hallway_route(office, a, b)
        assert float(np.abs(np.diff(poly, axis=0)).sum()) >= 3.0
    plans = {errand_plan(office, building_rng(s, "errands")) for s in range(6)}
    assert len(plans) > 1


def test_the_box_stands_between_the_doors_of_the_office_route_as_before() -> None:
    office = load_map("office")
    # Room 8 -> Room 2: the main hallway's centre line from x = 6 to 32, cut at the doors passed (10 ... 28)
    cuts = [(float(a[0]), float(b[0])) for a, b, _ in box_stretches(office, 8, 2)]
    assert cuts == [(6.0, 10.0), (10.0, 14.0), (14.0, 20.0), (20.0, 24.0), (24.0, 28.0), (28.0, 32.0)]
    for seed in range(10):
        (box,) = make_trial(office, 8, 2, seed, "perturbed").obstacles
        assert abs(abs(box.center[1]) - 0.6) < 1e-12 and 6.0 < box.center[0] < 32.0


@pytest.mark.parametrize("seed", [3, 11, 12])
def test_perturbed_and_kidnapped_are_placed_on_the_hallway_of_a_generated_route(seed: int) -> None:
    office = building(seed)
    for a, b in room_pairs_with_hallway(office, building_rng(seed, "pairs"), 6):
        for trial_seed in range(3):
            t = make_trial(office, a, b, trial_seed, "perturbed")
            for box in t.obstacles:
                assert office.in_hallway(*box.center)
                poly = hallway_route(office, a, b)
                # 0.3 hallway widths off the route's centre line, nearest segment
                d = min(_dist_to_segment(np.array(box.center), p, q) for p, q in zip(poly, poly[1:], strict=False))
                width = min(h.width for h in office.hallways if h.contains(*box.center))
                assert d == pytest.approx(0.3 * width, abs=1e-9)
            k = make_trial(office, a, b, trial_seed, "kidnapped")
            assert office.in_hallway(k.pose[0], k.pose[1])


def _dist_to_segment(x: np.ndarray, p: np.ndarray, q: np.ndarray) -> float:
    t = float(np.clip(np.dot(x - p, q - p) / max(np.dot(q - p, q - p), 1e-12), 0.0, 1.0))
    return float(math.dist(x, p + t * (q - p)))


SMALL = EvaluationSpec(("switching",), ("nominal",), trials=1, demos=1, first_building=5, time_limit_s=30.0)


def test_rows_name_their_building_and_one_seed_reproduces_them() -> None:
    spec = SMALL
    rows = run_trial(0, spec)
    assert [r["controller"] for r in rows] == ["operator", "switching"]
    world = spec.trial_world(0)
    for r in rows:
        assert (r["building"], r["map"], r["goal_room"]) == (5, "building-5", world.route.goal_room)
        assert r["route_facts"]["hallway_m"] >= 3.0 and r["topology"] is not None
    assert rows[0]["demonstration"] == 0

    def fixed(rs: list[dict]) -> list[dict]:
        return [{k: v for k, v in r.items() if k not in TIMING} for r in rs]

    assert fixed(run_trial(0, spec)) == fixed(rows)
    other = run_trial(0, spec._replace(first_building=6))
    assert other[0]["building"] == 6 and fixed(other) != fixed(rows)


def test_the_evaluation_json_names_the_buildings_with_counts_and_intervals(tmp_path: Path) -> None:
    spec = SMALL
    rows = run_trial(0, spec)
    res = evaluate(spec, tmp_path, workers=1, progress=False)
    data = json.loads((tmp_path / "evaluation.json").read_text())
    assert data == json.loads(json.dumps(res))
    assert data["settings"]["buildings"]["first"] == 5 and set(data["buildings"]) == {"5"}
    assert data["buildings"]["5"]["name"] == "building-5"
    block = data["conditions"]["nominal"]["controllers"]
    assert set(block) == {"operator", "switching"}
    for r in block.values():
        assert r["trials"] == 1 and r["successes"] in (0, 1) and len(r["success_ci95"]) == 2
        assert set(r["by_topology"]) == {str(rows[0]["topology"])}


def test_a_building_trial_is_driven_again_from_its_map_file(tmp_path: Path) -> None:
    """What a row's ``redraw`` says: the building's map file and ``--map/--from/--to`` drive the same trial."""
    from episodic_air.buildings import write_building

    spec = SMALL._replace(conditions=("nominal", "errands"))
    rows = [r for r in run_trial(0, spec) if r["controller"] == "switching"]
    world = spec.trial_world(0)
    path = write_building(5, tmp_path / "building-5.toml")
    assert f"--map building-5.toml --from {world.route.start_room} --to {world.route.goal_room} --first-seed 0" \
           in rows[0]["redraw"]
    again = run_trial(0, spec._replace(first_building=None, planned=(str(path), world.route.start_room,
                                                                     world.route.goal_room),
                                       errands_plan=world.errands_plan))
    keep = ("condition", "leg", "start_room", "goal_room", "success", "path_length_m", "time_s", "start_pose")
    assert [{k: r[k] for k in keep} for r in again] == [{k: r[k] for k in keep} for r in rows]


def test_route_facts_of_an_office_route_by_hand() -> None:
    from episodic_air.evaluation.building_trials import route_facts

    office = load_map("office")
    # Room 1's door (x = 2) to the branch at x = 17 along the main hallway, then north to Room 9's door (y = 7)
    facts = route_facts(office, 1, 9)
    assert facts["hallway_m"] == pytest.approx(15.0 + 7.0) and facts["junctions"] == ["T"]
    assert facts["hallway_widths_m"] == [2.0, 2.0] and not facts["across"]
    assert facts["start"] == {"door_width_m": 1.0, "door_offset_m": 0.0, "room_width_m": 4.0, "room_depth_m": 4.0}


def test_a_peer_that_refuses_the_demonstrations_fails_each_leg_saying_why(monkeypatch: pytest.MonkeyPatch) -> None:
    """A peer's refusal (here: demonstrations cut to their first tick, one behavior shown) is a failed row
    per leg naming the reason, not an aborted evaluation; the other controllers still drive."""
    import dataclasses

    from episodic_air.evaluation import controllers as ctl_mod
    from episodic_air.evaluation import trial as trial_mod

    real = ctl_mod.CONTROLLERS["pfoe-1pct"]

    def first_tick_only(ctx: ctl_mod.TrialContext) -> object:
        cut = [[dataclasses.replace(d, observations=d.observations[:1], behaviors=d.behaviors[:1],
                                    switched=None if d.switched is None else d.switched[:1]) for d in lesson]
               for lesson in ctx.lessons]
        return real(dataclasses.replace(ctx, lessons=cut))

    spec = SMALL._replace(controllers=("switching", "pfoe-1pct"))
    monkeypatch.setattr(trial_mod, "builders", lambda s: [("switching", ctl_mod.CONTROLLERS["switching"]),
                                                          ("pfoe-1pct", first_tick_only)])
    rows = run_trial(0, spec)
    refused = [r for r in rows if r["controller"] == "pfoe-1pct"]
    assert len(refused) == 1 and not refused[0]["success"] and "single behavior" in refused[0]["refused"]
    assert refused[0]["shortest_path_m"] > 0 and refused[0]["building"] == 5
    assert any(r["controller"] == "switching" for r in rows)
