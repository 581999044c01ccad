"""One spec of an evaluation: what `episodic-air evaluate`'s options build is what a trial's worker receives."""

from __future__ import annotations

import pickle
from pathlib import Path

import pytest

from episodic_air.cli import build_parser
from episodic_air.commands.evaluate import CONTROLLER_NAMES, FAULT_NAMES, spec_from_args
from episodic_air.config import load_air_config
from episodic_air.evaluation.spec import CONDITIONS, DEFAULT_CONTROLLERS, ERRANDS, ERRANDS_PLAN, EvaluationSpec
from episodic_air.task import DEFAULT_TIME_LIMIT_S


def _spec(*argv: str) -> EvaluationSpec:
    return spec_from_args(build_parser().parse_args(["evaluate", *argv]))


def test_no_options_are_the_specs_defaults() -> None:
    spec = _spec()
    assert spec == EvaluationSpec(DEFAULT_CONTROLLERS) and set(DEFAULT_CONTROLLERS) <= set(CONTROLLER_NAMES)
    assert (spec.trials, spec.first_seed, spec.demos, spec.route) == (20, 0, 5, "room8_to_room2")
    assert spec.conditions == CONDITIONS and spec.errands_plan == ERRANDS_PLAN and spec.seeds == range(0, 20)
    assert spec.time_limit_s == DEFAULT_TIME_LIMIT_S  # a leg's own limit


def test_every_option_lands_in_its_field(tmp_path: Path) -> None:
    spec = _spec("--trials", "3", "--first-seed", "7", "--demos", "2", "--controllers", "switching,air",
                 "--conditions", "kidnapped", "--faults", "--speeds", "--errands", "--errands-plan", "8,2,8",
                 "--config", "paper", "--variant", "v=salient", "--record", str(tmp_path / "bags"),
                 "--map", "office", "--from", "8", "--to", "5")
    speeds = tuple(f"speed-{s:.1f}" for s in (0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3))
    assert spec == EvaluationSpec(
        ("switching", "air"), ("kidnapped", *FAULT_NAMES, *speeds, ERRANDS), trials=3, first_seed=7, demos=2,
        planned=("office", 8, 5), config=load_air_config("paper"), variants=(("v", load_air_config("salient")),),
        errands_plan=(8, 2, 8), record=str(tmp_path / "bags"))
    assert spec.seeds == range(7, 10)
    office, route = spec.main_route()
    assert office.name == "office" and (route.start_room, route.goal_room) == (8, 5)


def test_the_spec_crosses_to_a_worker_unchanged() -> None:
    """A process pool pickles the spec, Ray cloudpickles it: both give back an equal spec."""
    cloudpickle = pytest.importorskip("cloudpickle")
    spec = _spec("--trials", "2", "--controllers", "air", "--config", "salient", "--variant", "p=paper",
                 "--route", "tiny_room1_to_room2", "--errands", "--errands-plan", "1,2,1")
    assert pickle.loads(pickle.dumps(spec)) == spec
    assert cloudpickle.loads(cloudpickle.dumps(spec)) == spec
    assert pickle.loads(pickle.dumps(spec)) != EvaluationSpec(("air",))  # the comparison sees the options
