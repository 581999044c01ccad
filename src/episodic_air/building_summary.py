"""The generated buildings' distribution as drawn: ``python -m episodic_air.building_summary --out
docs/buildings.json`` summarises building seeds 0..N-1 (each with the topology its seed draws)."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.buildings import DISTRIBUTION, TOPOLOGIES, drawn_topology, generate_with_draws
from episodic_air.planner import straight_across
from episodic_air.world.building_facts import building_facts
from episodic_air.world.maps import OfficeMap, map_from_dict

__all__ = ["main", "summarise"]


def _r(v: float) -> float:
    return round(float(v), 4) + 0.0


def _hallway_of(m: OfficeMap, room: int) -> int:
    probe = m.door_of(room).outside(0.05)
    return next(k for k, h in enumerate(m.hallways) if h.contains(*probe))


def _span(values: list[float]) -> dict[str, float]:
    return {"min": _r(min(values)), "mean": _r(float(np.mean(values))), "max": _r(max(values))}


def summarise(seeds: range) -> dict[str, Any]:
    """The distribution as drawn over ``seeds`` (each with its drawn topology): topology counts, draws per
    building, rooms per building, hallway and door widths, room sizes, straight-across pairs, boxes."""
    facts, draws = [], []
    straight = offset = 0
    for seed in seeds:
        table, n = generate_with_draws(seed, drawn_topology(seed))
        m = map_from_dict(table, source=f"building {seed}")
        facts.append(building_facts(m))
        draws.append(n)
        for a in m.rooms:
            for b in m.rooms:
                if a < b and m.door_of(a).orientation == m.door_of(b).orientation:
                    if straight_across(m, a, b):
                        straight += 1
                    elif _hallway_of(m, a) == _hallway_of(m, b) and m.door_of(a).normal != m.door_of(b).normal:
                        offset += 1
    sizes = np.array([s for f in facts for s in f["room_sizes_m"]])
    return {
        "distribution": DISTRIBUTION,
        "seeds": [seeds.start, seeds.stop - 1],
        "buildings": len(facts),
        "topologies": {t: sum(f["topology"] == t for f in facts) for t in TOPOLOGIES},
        "draws_per_building": {**_span([float(d) for d in draws]), "redrawn": sum(d > 1 for d in draws)},
        "rooms_per_building": _span([float(f["rooms"]) for f in facts]),
        "hallway_width_m": _span([w for f in facts for w in f["hallway_widths_m"]]),
        "hallway_length_m": _span([v for f in facts for v in f["hallway_lengths_m"]]),
        "door_width_m": _span([w for f in facts for w in f["door_widths_m"]]),
        "door_offset_abs_m": _span([abs(r["door_offset_m"]) for f in facts for r in f["by_room"].values()]),
        "room_width_m": _span(sizes[:, 0].tolist()),
        "room_depth_m": _span(sizes[:, 1].tolist()),
        "door_pairs_across_a_hallway": {"straight_across": straight, "offset": offset},
        "buildings_with_boxes": sum(f["obstacles"] > 0 for f in facts),
        "boxes": sum(f["obstacles"] for f in facts),
    }


def main(argv: list[str] | None = None) -> int:
    """``python -m episodic_air.building_summary --out docs/buildings.json``: :func:`summarise`, seeds 0..N-1."""
    p = argparse.ArgumentParser(description="Summarise the generated buildings of seeds 0..N-1 into a JSON file.")
    p.add_argument("--out", required=True, help="JSON file to write (e.g. docs/buildings.json)")
    p.add_argument("--buildings", type=int, default=600, help="how many seeds, from 0 (default 600)")
    a = p.parse_args(argv)
    t0 = time.process_time()
    summary = summarise(range(a.buildings))
    result = {"command": "python -m episodic_air.building_summary --out " + a.out
              + ("" if a.buildings == 600 else f" --buildings {a.buildings}"), **summary,
              "cpu_s": round(time.process_time() - t0, 1)}
    Path(a.out).write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    print(json.dumps({k: result[k] for k in ("buildings", "topologies", "draws_per_building")}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
