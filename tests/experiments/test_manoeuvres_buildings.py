"""The manoeuvre experiment on generated buildings: every start names its building and geometry, by class."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from episodic_air.evaluation.stats import wilson_ci95
from episodic_air.experiments.manoeuvres import (
    GEOMETRY_BANDS,
    class_rows,
    door_geometry,
    geometry_class,
    main,
    measure_buildings,
)
from episodic_air.world.maps import load_map


@pytest.mark.parametrize("quantity, value, band", [
    ("hallway_width_m", 1.6, "1.6-2.2 m"), ("hallway_width_m", 2.2, "2.2-2.8 m"), ("hallway_width_m", 3.5, "2.8-3.5 m"),
    ("hallway_width_m", 3.6, "> 3.5 m"), ("hallway_width_m", 1.5, "< 1.6 m"), ("door_width_m", 1.0, "1.0-1.2 m"),
    ("door_width_m", 0.8, "0.8-1.0 m"), ("room_width_m", 7.0, "5.5-7 m"), ("door_offset_m", 0.0, "centred"),
    ("door_offset_m", 0.25, "off-centre"), ("door_offset_m", 2.0, "off-centre"),
])
def test_geometry_classes_are_the_stated_bands(quantity: str, value: float, band: str) -> None:
    assert geometry_class(quantity, value) == band
    assert band in [b[0] for b in GEOMETRY_BANDS[quantity]] or band[0] in "<>"


def test_door_geometry_of_the_office() -> None:
    # Room 8: x 30-34, door centred at x = 32, 1 m wide, onto the 2 m main hallway; Room 9 opens onto the branch
    office = load_map("office")
    assert door_geometry(office, 8) == {"door_width_m": 1.0, "door_offset_m": 0.0, "room_width_m": 4.0,
                                        "hallway_width_m": 2.0}
    r = office.rooms[9]
    g = door_geometry(office, 9)
    along_x = r.door.orientation == "horizontal"
    mid = (r.xmin + r.xmax) / 2 if along_x else (r.ymin + r.ymax) / 2
    assert g["door_offset_m"] == pytest.approx(abs(r.door.center[0 if along_x else 1] - mid))
    assert g["hallway_width_m"] == 2.0


def test_class_rows_count_each_band_with_its_wilson_interval() -> None:
    records = [
        {"scenario": "take_door", "ok": True, "heading_error_deg": 2.0, "hallway_width_m": 2.0, "door_width_m": 0.9},
        {"scenario": "take_door", "ok": False, "heading_error_deg": 90.0, "hallway_width_m": 3.0, "door_width_m": 0.9},
        {"scenario": "take_door", "ok": True, "heading_error_deg": 4.0, "hallway_width_m": 3.1, "door_width_m": 1.3},
        {"scenario": "take_hallway", "ok": True, "heading_error_deg": 1.0, "junction": "L"},
    ]
    rows = {(r["scenario"], r["class"], r["band"]): r for r in class_rows(records)}
    wide = rows[("take_door", "hallway_width_m", "2.8-3.5 m")]
    assert (wide["trials"], wide["success"]) == (2, 1)
    assert wide["ci95"] == [round(v, 3) for v in wilson_ci95(1, 2)]
    assert (rows[("take_door", "door_width_m", "0.8-1.0 m")]["success"],
            rows[("take_door", "door_width_m", "0.8-1.0 m")]["trials"]) == (1, 2)
    assert rows[("take_hallway", "junction", "L")]["trials"] == 1
    assert sum(r["trials"] for k, r in rows.items() if k[:2] == ("take_door", "hallway_width_m")) == 3


def test_starts_on_buildings_name_their_building_and_one_seed_replays_them() -> None:
    res = measure_buildings(3, 1, 1, seed=0)
    assert res["trials"] and all(r["building"] == 3 for r in res["trials"])
    assert all(math.isfinite(r["heading_error_deg"]) for r in res["trials"])
    assert {r["scenario"] for r in res["rows"]} <= {r["scenario"] for r in res["trials"]}
    for row in res["rows"]:
        mine = [r for r in res["trials"] if r["scenario"] == row["scenario"]]
        assert (row["trials"], row["success"]) == (len(mine), sum(r["ok"] for r in mine))
    assert measure_buildings(3, 1, 1, seed=0)["trials"] == res["trials"]
    other = measure_buildings(4, 1, 1, seed=0)["trials"]
    assert all(r["building"] == 4 for r in other) and other != res["trials"]


@pytest.mark.parametrize("argv", [["--buildings", "0"], ["--first-building", "3"]])
def test_bad_building_options_exit_2_and_write_nothing(tmp_path: Path, argv: list[str]) -> None:
    out = tmp_path / "m.json"
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--out", str(out)])
    assert exc.value.code == 2 and not out.exists()
