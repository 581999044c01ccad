"""The building generator: 300 generated maps against the stated distribution, checked from the map itself."""

from __future__ import annotations

import itertools
import tomllib
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from episodic_air.building_summary import summarise
from episodic_air.buildings import (
    MOUTH_CLEARANCE_M,
    TOPOLOGIES,
    building_facts,
    building_map,
    building_problems,
    drawn_topology,
    generate_building,
    write_building,
)
from episodic_air.planner import junctions, plan_route, straight_across
from episodic_air.robot import BODY_WIDTH
from episodic_air.routes import Leg
from episodic_air.world.building_facts import TOPOLOGY_JUNCTIONS
from episodic_air.world.maps import OfficeMap, load_map, map_from_dict

SEEDS = range(50)  # per topology: 300 buildings
ARMS = {"straight": [], "L": [2], "T": [3], "plus": [4], "U": [2, 2], "H": [3, 3]}
"""The arms at each junction (2 a corner, 3 a T, 4 a crossing) the topology has."""


@cache
def built(topology: str) -> tuple[tuple[dict[str, Any], OfficeMap], ...]:
    out = []
    for seed in SEEDS:
        table = generate_building(seed, topology)
        out.append((table, map_from_dict(table, source=f"building {seed}")))
    return tuple(out)


def _floor(m: OfficeMap, x: float, y: float) -> bool:
    return any(h.contains(x, y) for h in m.hallways)


def _arms(m: OfficeMap, centre: tuple[float, float]) -> int:
    """Hallway floor counted by probing the four directions from a junction's centre, past its square."""
    reach = max(h.width for h in m.hallways) / 2.0 + 0.3
    return sum(_floor(m, centre[0] + dx * reach, centre[1] + dy * reach)
               for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)))


def _door_hallway(m: OfficeMap, room: int) -> int:
    probe = m.door_of(room).outside(0.05)
    return next(k for k, h in enumerate(m.hallways) if h.contains(*probe))


@pytest.mark.parametrize("topology", TOPOLOGIES)
def test_every_building_is_valid_and_within_the_distribution(topology: str) -> None:
    for _, m in built(topology):
        assert sorted(m.rooms) == list(range(1, len(m.rooms) + 1)) and len(m.rooms) >= 5
        assert sorted(_arms(m, c) for _, _, c in junctions(m)) == ARMS[topology], m.name
        lengths = sorted(max(h.xmax - h.xmin, h.ymax - h.ymin) for h in m.hallways)
        assert 14.0 - 1e-9 <= lengths[-1] <= 36.0 + 1e-9 and lengths[0] >= 8.0 - 1e-9
        for h in m.hallways:
            assert 1.6 - 1e-9 <= h.width <= 3.5 + 1e-9
        rects = [(r.xmin, r.xmax, r.ymin, r.ymax) for r in m.rooms.values()]
        rects += [(h.xmin, h.xmax, h.ymin, h.ymax) for h in m.hallways]
        for n, r in m.rooms.items():  # a naive pairwise test: no room overlaps a room or a hallway
            for o in rects:
                if o != (r.xmin, r.xmax, r.ymin, r.ymax):
                    assert not (r.xmin < o[1] - 1e-9 and o[0] < r.xmax - 1e-9
                                and r.ymin < o[3] - 1e-9 and o[2] < r.ymax - 1e-9), (m.name, n)
        for n, r in m.rooms.items():
            d = r.door
            along, across = (r.xmax - r.xmin, r.ymax - r.ymin) if d.orientation == "horizontal" else (
                r.ymax - r.ymin, r.xmax - r.xmin)
            assert 3.0 - 1e-9 <= along <= 7.0 + 1e-9 and 3.0 - 1e-9 <= across <= 6.0 + 1e-9, (m.name, n)
            assert 0.8 - 1e-9 <= d.width <= 1.5 + 1e-9
            _check_door_clear_of_mouths(m, n)


def _check_door_clear_of_mouths(m: OfficeMap, n: int) -> None:
    """Just outside the door and just before the far wall, along its opening and MOUTH_CLEARANCE_M (less
    5 cm) either side, no hallway but the door's own (past a dead end: none); just past the hallway's far
    wall, no hallway floor (no mouth faces the door)."""
    d, k = m.door_of(n), _door_hallway(m, n)
    h = m.hallways[k]
    across = h.width
    reach = d.width / 2 + MOUTH_CLEARANCE_M - 0.05
    for s in np.linspace(-reach, reach, 15):
        for depth in (0.05, across - 0.05):
            base = d.outside(depth)
            p = (base[0] + s, base[1]) if d.orientation == "horizontal" else (base[0], base[1] + s)
            assert [j for j, g in enumerate(m.hallways) if g.contains(*p) and j != k] == [], (m.name, n, p)
        base = d.outside(across + 0.03)
        p = (base[0] + s, base[1]) if d.orientation == "horizontal" else (base[0], base[1] + s)
        assert not _floor(m, *p), (m.name, n, p)


@pytest.mark.parametrize("topology", TOPOLOGIES)
def test_every_ordered_room_pair_is_planned_and_facing_doors_are_crossed_straight(topology: str) -> None:
    exit_room = Leg("exit_room", (("done", True),))
    for _, m in built(topology):
        for a, b in itertools.permutations(m.rooms, 2):
            legs = plan_route(m, a, b).legs
            da, db = m.door_of(a), m.door_of(b)
            opposite = (_door_hallway(m, a) == _door_hallway(m, b)
                        and np.allclose(np.add(da.normal, db.normal), 0.0))
            crossed = legs == (exit_room, Leg("enter_room", (("in_room", b),)))
            if opposite:
                axis = 0 if da.orientation == "horizontal" else 1
                overlap = (min(da.center[axis] + da.width / 2, db.center[axis] + db.width / 2)
                           - max(da.center[axis] - da.width / 2, db.center[axis] - db.width / 2))
                # straight across, or clearly offset: nothing in between
                assert overlap >= BODY_WIDTH or overlap <= -MOUTH_CLEARANCE_M + 1e-9, (m.name, a, b, overlap)
                assert crossed == (overlap >= BODY_WIDTH), (m.name, a, b)
            else:
                assert not crossed
                assert legs[0] == exit_room and legs[-1].behavior.startswith("take_door_")


def test_the_distribution_is_spread_over_its_ranges() -> None:
    maps = [m for t in TOPOLOGIES for _, m in built(t)]
    widths = [h.width for m in maps for h in m.hallways]
    doors = [d.width for m in maps for d in m.doors.values()]
    facts = [building_facts(m) for m in maps]
    offsets = [abs(r["door_offset_m"]) for f in facts for r in f["by_room"].values()]
    assert min(widths) < 1.8 and max(widths) > 3.3
    assert min(doors) < 0.9 and max(doors) > 1.4
    assert max(offsets) > 2.0 and min(offsets) < 0.1  # doors anywhere on the wall, some near the centre
    sizes = np.array([s for f in facts for s in f["room_sizes_m"]])
    assert sizes[:, 0].min() < 3.3 and sizes[:, 0].max() > 6.7 and sizes[:, 1].min() < 3.3 and sizes[:, 1].max() > 5.7
    assert 0.2 < np.mean([f["obstacles"] > 0 for f in facts]) < 0.8  # boxes in some buildings
    facing = sum(straight_across(m, a, b) for m in maps for a, b in itertools.combinations(m.rooms, 2))
    assert facing > 50  # doors straight across occur (and offset ones: the rest)


def test_topology_drawn_from_the_seed_is_the_one_asked_for_with_the_same_seed() -> None:
    drawn = {}
    for seed in range(22):  # seeds 0-21 draw all six (L first at 21)
        table = generate_building(seed)
        topology = building_facts(table)["topology"]  # read from the geometry
        drawn[seed] = topology
        if seed in (0, 21):
            assert table == generate_building(seed, topology)
    assert sorted(set(drawn.values())) == sorted(TOPOLOGIES)


def test_same_seed_same_table_another_seed_another() -> None:
    for topology in TOPOLOGIES:
        a, b, c = generate_building(7, topology), generate_building(7, topology), generate_building(8, topology)
        assert a == b and a != c
        assert a["hallways"] != c["hallways"]
    m = building_map(7, "H")
    assert m.name == "building-7" and m.source == "building 7"


def test_written_toml_loads_back_equal(tmp_path: Path) -> None:
    for seed, topology in ((3, None), (4, "U"), (5, "plus")):
        path = write_building(seed, tmp_path / f"b{seed}.toml", topology)
        assert tomllib.loads(path.read_text(encoding="utf-8")) == generate_building(seed, topology)
        loaded, direct = load_map(path), building_map(seed, topology)
        np.testing.assert_array_equal(loaded.walls, direct.walls)
        assert loaded.rooms == direct.rooms and loaded.hallways == direct.hallways


def test_bad_seed_and_topology_are_refused() -> None:
    for seed in (-1, 1.5, True, "3"):
        with pytest.raises(ValueError, match="seed: expected a non-negative integer"):
            generate_building(seed)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"topology: expected one of straight, L, T, plus, U, H, got 'Y'"):
        building_map(1, "Y")


def _t_table(room_x: float, door_x: float) -> dict[str, Any]:
    """A T: main x 0-20 (2 m wide), a branch x 9-11 north; Room 1 (4 x 4 m from ``room_x``) south of the main
    hallway with its door at ``door_x``, Room 2 on the branch's east wall, Rooms 3-5 north of the main hallway."""
    return {"name": "t", "hallways": [{"name": "main", "x": [0.0, 20.0], "y": [-1.0, 1.0]},
                                      {"name": "branch", "x": [9.0, 11.0], "y": [1.0, 11.0]}],
            "rooms": [{"number": 1, "x": [room_x, room_x + 4.0], "y": [-5.0, -1.0],
                       "door": {"center": [door_x, -1.0], "width": 1.0}},
                      {"number": 2, "x": [11.0, 15.0], "y": [5.0, 9.0],
                       "door": {"center": [11.0, 7.0], "width": 1.0}},
                      *({"number": n, "x": [x, x + 4.0], "y": [1.0, 5.0], "door": {"center": [x + 2.0, 1.0],
                                                                                "width": 1.0}}
                        for n, x in ((3, 0.0), (4, 12.0), (5, 16.0)))]}


def test_building_problems_rejects_a_door_facing_a_mouth_and_facts_name_the_geometry() -> None:
    # Room 1's door faces the branch's mouth across the main hallway: the route leaves the door straight
    # into the branch (no turn onto the hallway), which the legs cannot say.
    assert any("goes straight on where it must turn" in p for p in building_problems(_t_table(8.0, 10.0), "T"))
    ok = _t_table(4.0, 5.0)
    assert any("do not make a L" in p for p in building_problems(ok, "L"))
    few = {**ok, "rooms": ok["rooms"][:4]}
    assert building_problems(few, "T") == ["4 rooms, fewer than 5"]
    assert building_problems(ok, "T") == []
    facts = building_facts(ok)
    assert facts["topology"] == "T" and facts["junctions"] == ["T"]
    assert facts["hallway_widths_m"] == [2.0, 2.0] and facts["hallway_lengths_m"] == [20.0, 10.0]
    assert facts["door_widths_m"] == [1.0] * 5 and facts["room_sizes_m"] == [[4.0, 4.0]] * 5
    assert facts["by_room"]["1"]["door_offset_m"] == pytest.approx(-1.0)  # 5 against the wall's middle 6
    assert facts["by_room"]["2"]["door_offset_m"] == 0.0
    assert building_facts(load_map("office"))["topology"] == "T"
    assert building_facts(load_map("tiny"))["topology"] == "straight"


def test_topology_names_and_their_junctions_agree() -> None:
    assert tuple(TOPOLOGY_JUNCTIONS) == TOPOLOGIES
    assert {t: sorted(k) for t, (_, k) in TOPOLOGY_JUNCTIONS.items()} == {
        t: sorted({2: "corner", 3: "T", 4: "crossing"}[a] for a in arms) for t, arms in ARMS.items()}


def test_summary_counts_what_it_drew() -> None:
    got = summarise(range(6))
    assert got["buildings"] == 6 and sum(got["topologies"].values()) == 6
    assert got["topologies"] == {t: sum(drawn_topology(s) == t for s in range(6)) for t in TOPOLOGIES}
    rooms = [len(generate_building(s)["rooms"]) for s in range(6)]
    assert got["rooms_per_building"] == {"min": min(rooms), "mean": round(float(np.mean(rooms)), 4), "max": max(rooms)}
    assert got["draws_per_building"]["min"] >= 1 and got["distribution"]["hallway_width_m"] == [1.6, 3.5]
