"""The Ray runner on a private local 2-CPU instance: same results as in-process (``make test-ray``)."""

from __future__ import annotations

import os

import pytest

from episodic_air.experiments.common import derive_seed
from episodic_air.experiments.fig2 import PassTask, corridor_pass
from episodic_air.experiments.runner import InProcessRunner, RayRunner

pytestmark = pytest.mark.skipif(os.environ.get("EPISODIC_AIR_TEST_RAY") != "1",
                                reason="Ray tests run with make test-ray (EPISODIC_AIR_TEST_RAY=1)")


def test_ray_and_in_process_give_identical_results() -> None:
    pytest.importorskip("ray")
    tasks = [PassTask("default", True, derive_seed(5, k), time_limit_s=8.0) for k in range(3)]
    runner = RayRunner("local", num_cpus=2)
    try:
        got = runner.map(corridor_pass, tasks)
    finally:
        runner.shutdown()
    assert got == InProcessRunner().map(corridor_pass, tasks)


def test_evaluate_on_ray_equals_the_process_pool() -> None:
    """`evaluate --ray-address local` gives the same trial rows as the in-process runner, seed for seed."""
    pytest.importorskip("ray")
    from episodic_air.evaluation.spec import EvaluationSpec
    from episodic_air.evaluation.trial import trial_rows

    spec = EvaluationSpec(("air", "switching", "replay"), ("nominal", "perturbed"), demos=1,
                          route="tiny_room1_to_room2", time_limit_s=60.0)
    tasks = [(s, spec) for s in (0, 1)]
    runner = RayRunner("local", num_cpus=2)
    try:
        got = runner.map(trial_rows, tasks)
    finally:
        runner.shutdown()
    expected = InProcessRunner().map(trial_rows, tasks)
    timing = ("matching_us_median", "act_us_median")  # wall times: the only fields a runner may change
    strip = [[{k: v for k, v in r.items() if k not in timing} for r in rows] for rows in got]
    assert strip == [[{k: v for k, v in r.items() if k not in timing} for r in rows] for rows in expected]
    assert got[0] != got[1]  # two seeds, two trials
