"""What names a map's geometry: its junctions by kind, its topology, and the facts a trial row records.

A junction of two perpendicular hallways (touching or overlapping) is a *corner*, a *T* or a
*crossing* by how many arms (2, 3, 4) of the two hallways leave the square where they meet. The
topology (:data:`TOPOLOGY_JUNCTIONS`) follows from the junction kinds and the number of hallways.
"""

from __future__ import annotations

from typing import Any

from episodic_air.world.maps import OfficeMap, map_from_dict

__all__ = ["TOPOLOGY_JUNCTIONS", "building_facts", "junction_kinds", "topology_of"]

TOPOLOGY_JUNCTIONS: dict[str, tuple[int, tuple[str, ...]]] = {
    "straight": (1, ()), "L": (2, ("corner",)), "T": (2, ("T",)), "plus": (2, ("crossing",)),
    "U": (3, ("corner", "corner")), "H": (3, ("T", "T")),
}
"""Each topology's hallway count and junction kinds."""

_EPS = 1e-6


def _r(v: float) -> float:
    return round(float(v), 4) + 0.0


def _horizontal(r: Any) -> bool:
    return bool(r.xmax - r.xmin >= r.ymax - r.ymin)


def junction_kinds(office_map: OfficeMap) -> list[tuple[str, tuple[float, float]]]:
    """Each junction of perpendicular hallways that touch or overlap: ``("corner" | "T" | "crossing", centre)``,
    by how many arms (2, 3, 4) of the two hallways leave the square where they meet."""
    out = []
    hs = office_map.hallways
    for i in range(len(hs)):
        for j in range(i + 1, len(hs)):
            a, b = hs[i], hs[j]
            if _horizontal(a) == _horizontal(b):
                continue
            hor, ver = (a, b) if _horizontal(a) else (b, a)
            if not (hor.xmin <= ver.xmax + _EPS and ver.xmin <= hor.xmax + _EPS
                    and hor.ymin <= ver.ymax + _EPS and ver.ymin <= hor.ymax + _EPS):
                continue
            arms = ((hor.xmin < ver.xmin - _EPS) + (hor.xmax > ver.xmax + _EPS)
                    + (ver.ymin < hor.ymin - _EPS) + (ver.ymax > hor.ymax + _EPS))
            kind = {2: "corner", 3: "T", 4: "crossing"}.get(arms, f"{arms} arms")
            out.append((kind, ((ver.xmin + ver.xmax) / 2.0, (hor.ymin + hor.ymax) / 2.0)))
    return out


def topology_of(office_map: OfficeMap) -> str | None:
    """The :data:`TOPOLOGY_JUNCTIONS` name that the map's hallways and junction kinds make, or ``None``."""
    kinds = sorted(k for k, _ in junction_kinds(office_map))
    for name, (halls, want) in TOPOLOGY_JUNCTIONS.items():
        if sorted(want) == kinds and len(office_map.hallways) == halls:
            return name
    return None


def building_facts(office_map_or_table: OfficeMap | dict[str, Any]) -> dict[str, Any]:
    """What a trial row needs to name a building's geometry (JSON-ready): its topology, junctions,
    hallway widths and lengths, each room's door width and offset, and room sizes (width along its
    door wall, depth across), by room number."""
    m = office_map_or_table
    if isinstance(m, dict):
        m = map_from_dict(m, source=str(m.get("name", "<table>")))
    rooms = {}
    for n, r in m.rooms.items():
        d = r.door
        along_x = d.orientation == "horizontal"
        width, depth = (r.xmax - r.xmin, r.ymax - r.ymin) if along_x else (r.ymax - r.ymin, r.xmax - r.xmin)
        mid = (r.xmin + r.xmax) / 2.0 if along_x else (r.ymin + r.ymax) / 2.0
        rooms[str(n)] = {"width_m": _r(width), "depth_m": _r(depth), "door_width_m": _r(d.width),
                         "door_offset_m": _r(d.center[0 if along_x else 1] - mid)}
    return {
        "name": m.name,
        "topology": topology_of(m),
        "junctions": [k for k, _ in junction_kinds(m)],
        "hallway_widths_m": [_r(h.width) for h in m.hallways],
        "hallway_lengths_m": [_r(max(h.xmax - h.xmin, h.ymax - h.ymin)) for h in m.hallways],
        "rooms": len(m.rooms),
        "door_widths_m": [rooms[str(n)]["door_width_m"] for n in m.rooms],
        "room_sizes_m": [[rooms[str(n)]["width_m"], rooms[str(n)]["depth_m"]] for n in m.rooms],
        "by_room": rooms,
        "obstacles": len(m.obstacles),
    }
