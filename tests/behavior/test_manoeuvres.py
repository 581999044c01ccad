"""Manoeuvres and their perceptual triggers: hand-built readings, then each manoeuvre in the simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from episodic_air.behavior.perception import front_range, gap, openings, side_open
from episodic_air.experiments.manoeuvres import measure_map
from episodic_air.robot import SONAR_ANGLES


def test_openings_of_a_hand_built_ring() -> None:
    r = np.full(16, 1.0)
    r[[3, 4]] = 4.0  # the two forward sonars see 3 m farther than everything else
    (o,) = openings(r)
    assert o.sonars == (3, 4) or set(o.sonars) == {3, 4}
    assert o.heading == pytest.approx(0.0, abs=1e-12)  # symmetric: straight ahead
    assert o.depth == pytest.approx(3.0)
    r = np.full(16, 1.0)
    r[11] = 2.5  # one rear sonar, 1.5 m deeper: an opening at its heading
    (o,) = openings(r)
    assert o.heading == pytest.approx(math.atan2(math.sin(SONAR_ANGLES[11]), math.cos(SONAR_ANGLES[11])))
    r[11] = 1.9  # 0.9 m deeper only: not an opening at depth 1 m
    assert openings(r) == []
    assert openings(np.full(16, 5.0)) == []  # open all round: nothing to measure against


def test_gap_side_open_and_front_range_by_hand() -> None:
    r = np.full(16, 3.0)
    r[[1, 0, 15, 14]] = [0.9, 0.4, 0.5, 0.8]  # nearest left 0.4
    r[[6, 7, 8, 9]] = [0.7, 0.35, 0.6, 1.0]  # nearest right 0.35
    assert gap(r) == pytest.approx(0.75)
    assert not side_open(r, "left", wall=0.4)
    r[[0, 15]] = [2.0, 1.6]
    assert side_open(r, "left", wall=0.5) and not side_open(r, "left", wall=0.7)  # 1.6 >= 0.5 + 1 but < 0.7 + 1
    r[3], r[4] = 5.0, 1.2  # a dropout on one forward sonar does not open the wall
    assert front_range(r) == 1.2


@pytest.mark.parametrize("map_name", ["office", "two_halls"])
def test_each_manoeuvre_from_a_spread_of_poses(map_name: str) -> None:
    rows = {r["scenario"]: r for r in measure_map(map_name, 8, seed=11)}
    # the floors sit below the rates measured on 20 starts (docs/manoeuvres.json), at 8 starts each
    # exit+turn-box: 5/6 and 8/8 here; 2/6 and 6/8 before the turn's parallel-wall trigger
    for scenario, least in (("exit+turn", 5), ("exit+turn-box", 4), ("exit-from-arrival", 5), ("take_door", 6),
                            ("take_hallway", 6)):
        row = rows[scenario]
        assert row["trials"] >= 6 and row["success"] >= min(least, row["trials"]), row
        lo, hi = row["ci95"]
        assert lo <= row["rate"] <= hi
    assert rows["take_door"]["heading_error_deg_median"] < 20.0
    other = {r["scenario"]: r for r in measure_map(map_name, 8, seed=12)}

    def errors(table: dict[str, dict[str, object]]) -> list[object]:
        keys = ("heading_error_deg_median", "heading_error_deg_max")
        return [table[s][k] for s in ("exit+turn", "take_door") for k in keys]

    assert errors(other) != errors(rows)  # another seed, other starts
