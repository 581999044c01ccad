"""Where things are on a map: its rooms, doors and hallways with their coordinates, and a drawing with its frame.

The frame is the map's own: x and y in metres, x to the east (to the right in every drawing), y to
the north (up); a heading (yaw) is counter-clockwise from east, in degrees on the command line.
``episodic-air map MAP`` prints :func:`describe_map` and draws :func:`map_png`, so that a start pose
(``run --start X,Y,YAW_DEG``) can be chosen on the floor.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from episodic_air.world.office_map import OfficeMap

__all__ = ["describe_map", "format_map", "map_png"]

_FACING = {(0, 1): "north", (0, -1): "south", (1, 0): "east", (-1, 0): "west"}


def _r(v: float) -> float:
    return round(float(v), 3)


def describe_map(office_map: OfficeMap) -> dict[str, Any]:
    """The map as plain data: bounds, each room's rectangle, centre and door (its centre, the direction it
    opens towards, and the yaw in degrees of a robot at the room's centre facing it), each hallway."""
    x0, y0, x1, y1 = office_map.bounds
    rooms = {}
    for n in sorted(office_map.rooms):
        r = office_map.rooms[n]
        d = r.door
        cx, cy = r.center
        facing = _FACING.get((round(d.normal[0]), round(d.normal[1])), f"({d.normal[0]:g}, {d.normal[1]:g})")
        rooms[str(n)] = {"x": [_r(r.xmin), _r(r.xmax)], "y": [_r(r.ymin), _r(r.ymax)], "centre": [_r(cx), _r(cy)],
                         "door": {"centre": [_r(d.center[0]), _r(d.center[1])], "width_m": _r(d.width),
                                  "opens": facing,
                                  "yaw_deg_from_centre": _r(math.degrees(math.atan2(d.center[1] - cy,
                                                                                    d.center[0] - cx)))}}
    halls = {h.name: {"x": [_r(h.xmin), _r(h.xmax)], "y": [_r(h.ymin), _r(h.ymax)], "width_m": _r(h.width)}
             for h in office_map.hallways}
    return {"map": office_map.name, "source": Path(office_map.source).name,
            "frame": "metres; x east (right), y north (up); yaw degrees counter-clockwise from east",
            "bounds": {"x": [_r(x0), _r(x1)], "y": [_r(y0), _r(y1)]}, "rooms": rooms, "hallways": halls}


def format_map(info: dict[str, Any]) -> str:
    """:func:`describe_map` as the text ``episodic-air map`` prints."""
    b = info["bounds"]
    lines = [f"map {info['map']} ({info['source']}): x {b['x'][0]:g} .. {b['x'][1]:g} m, "
             f"y {b['y'][0]:g} .. {b['y'][1]:g} m",
             f"frame: {info['frame']}", "", "rooms (x range, y range, centre; door centre, opens towards, "
             "yaw from the centre to the door):"]
    for n, r in info["rooms"].items():
        d = r["door"]
        lines.append(f"  room {n:>3s}: x {r['x'][0]:g} .. {r['x'][1]:g}, y {r['y'][0]:g} .. {r['y'][1]:g}, "
                     f"centre ({r['centre'][0]:g}, {r['centre'][1]:g}); door ({d['centre'][0]:g}, "
                     f"{d['centre'][1]:g}) opens {d['opens']}, yaw {d['yaw_deg_from_centre']:g} deg")
    lines += ["", "hallways (x range, y range, width):"]
    for name, h in info["hallways"].items():
        lines.append(f"  {name}: x {h['x'][0]:g} .. {h['x'][1]:g}, y {h['y'][0]:g} .. {h['y'][1]:g}, "
                     f"{h['width_m']:g} m wide")
    return "\n".join(lines)


def map_png(path: str | Path, office_map: OfficeMap) -> Path:
    """The map with its frame: axes in metres (x east, y north) on a 1 m grid, each room's number, each
    door's centre, each hallway's name, and the compass of the frame."""
    # Imported here, not at the top: describing a map needs no matplotlib.
    from episodic_air.world.render import draw_map, new_figure

    fig, ax = new_figure(office_map, 12.0, 110)
    ax.set_axis_on()
    ax.set_position((0.06, 0.15, 0.92, 0.74))
    draw_map(ax, office_map)
    x0, y0, x1, y1 = office_map.bounds
    ax.set_xticks(range(math.floor(x0), math.ceil(x1) + 1, 1 if x1 - x0 <= 16 else 2))
    ax.set_yticks(range(math.floor(y0), math.ceil(y1) + 1, 1 if y1 - y0 <= 16 else 2))
    ax.grid(True, color="#cccccc", linewidth=0.5, zorder=-1)
    ax.tick_params(labelsize=7)
    ax.set_xlabel("x (m, east)")
    ax.set_ylabel("y (m, north)")
    for d in office_map.doors.values():
        ax.plot(*d.center, "o", color="#2e7d32", markersize=3, zorder=4)
        ax.annotate(f"({d.center[0]:g}, {d.center[1]:g})", d.center, xytext=(3, 3), textcoords="offset points",
                    fontsize=6, color="#2e7d32", zorder=4)
    for h in office_map.hallways:
        (a, b) = h.centerline
        ax.text((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, h.name, fontsize=7, color="#4a6a9a", ha="center",
                va="center", rotation=0 if abs(b[0] - a[0]) >= abs(b[1] - a[1]) else 90, zorder=2)
    ax.annotate("", xy=(x1 + 0.35, y1 + 0.45), xytext=(x1 - 0.45, y1 + 0.45),
                arrowprops={"arrowstyle": "->", "color": "black"}, annotation_clip=False)
    ax.annotate("", xy=(x1 - 0.45, y1 + 1.25), xytext=(x1 - 0.45, y1 + 0.45),
                arrowprops={"arrowstyle": "->", "color": "black"}, annotation_clip=False)
    ax.text(x1 + 0.4, y1 + 0.45, "x", fontsize=8, va="center", clip_on=False)
    ax.text(x1 - 0.45, y1 + 1.3, "y", fontsize=8, ha="center", va="bottom", clip_on=False)
    ax.set_title(f"map '{office_map.name}': metres, x east, y north; yaw counter-clockwise from east")
    out = Path(path)
    fig.savefig(out)
    return out
