"""Figure 2's corridor pass: the operator's demonstration reaches the goal, and the sampler fed its
readings gives the clock's events in the default and fewer, place-bound ones in ``salient``."""

from __future__ import annotations

import numpy as np

from episodic_air.experiments.fig2 import PassTask, corridor_pass


def test_the_corridor_pass_reaches_and_the_default_samples_by_its_clock() -> None:
    default = corridor_pass(PassTask("default", True, 7))
    assert default["reached"] and 500 < len(default["x"]) < 1500  # a 30 m route at the operator's pace
    ticks = np.asarray(default["event_ticks"])
    assert np.all(np.diff(ticks) == 5)  # min gap = heartbeat = 5 ticks: a clock
    assert ticks.size == len(default["x"]) // 5 or abs(ticks.size - len(default["x"]) / 5) <= 1
    salient = corridor_pass(PassTask("salient", True, 7))
    assert salient["x"] == default["x"]  # the same run (same seed), another sampler
    assert salient["reached"] and 10 < len(salient["event_ticks"]) < ticks.size / 3
    assert "heartbeat" not in salient["event_reasons"]
    other = corridor_pass(PassTask("salient", True, 8))
    assert other["x"] != salient["x"]  # another seed, another run
