"""The route planner: a demonstrator's legs written from the map itself.

A hand-written route file (``data/routes/room8_to_room2.toml``) lists the behaviors an operator
switches between and the ground-truth condition that ends each one. :func:`plan_route` writes the
same legs for any two rooms of any map:

1. **The hallway graph.** Its nodes are the *hallway points* of the doors (where the line out of a
   door meets the centre line of the hallway it opens onto, :meth:`OfficeMap.hallway_point`) and the
   *junctions*: two perpendicular hallways that overlap or touch meet where their centre lines cross.
   Edges join consecutive nodes along each hallway's centre line; their weight is the distance.
   Dijkstra gives the shortest hallway route, :func:`hallway_route` (a polyline).
2. **The legs**, the rule of the shipped Room 8 -> Room 2 file generalised. The turns and the door
   are manoeuvres (:mod:`episodic_air.behavior.manoeuvres`) that end on their own sonar trigger,
   so the operator switches on ``done`` and times only the follows:

   * ``exit_room`` until done (through the door, the hallway's far wall ahead);
   * a turn onto the first stretch of hallway (``turn_left`` or ``turn_right``: the sign of the
     turn from the door's outward normal to the direction of travel), until done;
   * at each junction where the route changes hallway: ``follow_hallway`` until
     :func:`opening_lead` before the mouth of the hallway turned into, then ``take_hallway_left`` or
     ``take_hallway_right`` until done (the manoeuvre follows on to the mouth and turns onto it);
   * ``follow_hallway`` until :func:`opening_lead` before the goal door (``x_below = 8.0`` for the
     door at x = 6 m approached westward, Room 3's door 4 m before it), then ``take_door_left`` or
     ``take_door_right`` (the side the goal door is on) until in the goal room: the manoeuvre
     follows on to the door, turns in and passes it.

   When the goal door is *straight across* from the start door (:func:`straight_across`: the two
   doors are in opposite walls of the same hallway and their openings overlap along it by at least
   the robot's width, :data:`~episodic_air.robot.BODY_WIDTH`, so that a robot crossing
   perpendicular to the hallway passes through both), the robot crosses straight over:
   ``exit_room`` until done, then ``enter_room``.

The routes the legs cannot express (``RouteError``) are a U-turn (a stretch of hallway that reverses
the one before) and a first stretch along the door's own normal (a door whose hallway point lies on
a junction's centre line, so that the robot would leave it straight into the side hallway, or a door
in a hallway's end wall). Neither arises from the shortest route between two doors that each open
onto one hallway, in its long walls and clear of the other hallways' mouths, on maps whose hallways
meet at right angles; :mod:`episodic_air.buildings` generates only such maps.

Only the existing conditions of :mod:`episodic_air.routes` are used; the behaviors are those
of :func:`~episodic_air.behavior.subsystem.default_library`.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from episodic_air.robot import BODY_WIDTH
from episodic_air.routes import Leg, Route, RouteError
from episodic_air.world.office_map import Hallway, OfficeMap

__all__ = [
    "OPENING_LEAD_MAX_M",
    "check_room",
    "check_rooms",
    "door_overlap",
    "hallway_route",
    "junctions",
    "opening_lead",
    "plan_route",
    "side_openings",
    "straight_across",
]

OPENING_LEAD_MAX_M = 2.0  # m: the most before an opening's centre that the manoeuvre taking it is started

_EPS = 1e-6
_HEADINGS = {(1, 0): 0.0, (0, 1): 90.0, (-1, 0): 180.0, (0, -1): -90.0}


def _horizontal(h: Hallway) -> bool:
    return h.xmax - h.xmin >= h.ymax - h.ymin


def _touch(a: Hallway, b: Hallway) -> bool:
    return (a.xmin <= b.xmax + _EPS and b.xmin <= a.xmax + _EPS
            and a.ymin <= b.ymax + _EPS and b.ymin <= a.ymax + _EPS)


def junctions(office_map: OfficeMap) -> list[tuple[int, int, tuple[float, float]]]:
    """The corridor junctions ``(i, j, centre)``: hallways ``i < j`` that overlap or touch.

    Two perpendicular hallways meet where their centre lines cross (the horizontal one's centre y,
    the vertical one's centre x). Two parallel hallways on the same centre line (end to end) meet at
    the middle of their shared stretch; parallel hallways on different centre lines are not joined
    (the behaviors cannot side-step from one to the other)."""
    out = []
    hs = office_map.hallways
    for i in range(len(hs)):
        for j in range(i + 1, len(hs)):
            a, b = hs[i], hs[j]
            if not _touch(a, b):
                continue
            if _horizontal(a) != _horizontal(b):
                hor, ver = (a, b) if _horizontal(a) else (b, a)
                out.append((i, j, ((ver.xmin + ver.xmax) / 2.0, (hor.ymin + hor.ymax) / 2.0)))
                continue
            ca, cb = a.centerline, b.centerline
            same = abs(ca[0, 1] - cb[0, 1]) < _EPS if _horizontal(a) else abs(ca[0, 0] - cb[0, 0]) < _EPS
            if same:
                if _horizontal(a):
                    out.append((i, j, ((max(a.xmin, b.xmin) + min(a.xmax, b.xmax)) / 2.0, float(ca[0, 1]))))
                else:
                    out.append((i, j, (float(ca[0, 0]), (max(a.ymin, b.ymin) + min(a.ymax, b.ymax)) / 2.0)))
    return out


def _door_hallway(office_map: OfficeMap, room: int) -> int:
    """Index of the hallway ``room``'s door opens onto."""
    probe = office_map.door_of(room).outside(0.05)
    for k, h in enumerate(office_map.hallways):
        if h.contains(*probe):
            return k
    raise RouteError(f"map '{office_map.name}': the door of room {room} opens onto no hallway")


def check_room(office_map: OfficeMap, room: int) -> None:
    """``RouteError`` naming the room and listing the known ones when ``room`` is not on the map."""
    if room not in office_map.rooms:
        known = ", ".join(str(n) for n in sorted(office_map.rooms))
        raise RouteError(f"room {room} is not on map '{office_map.name}' (rooms: {known})")


def check_rooms(office_map: OfficeMap, start_room: int, goal_room: int) -> None:
    """``RouteError`` naming the problem when a room is not on the map or the two are the same."""
    for n in (start_room, goal_room):
        check_room(office_map, n)
    if start_room == goal_room:
        raise RouteError(f"start and goal are the same room ({start_room}): nothing to demonstrate")


def hallway_route(office_map: OfficeMap, start_room: int, goal_room: int) -> np.ndarray:
    """The shortest hallway route from ``start_room``'s door to ``goal_room``'s door, ``(N, 2)`` m.

    The polyline starts at the start door's hallway point (on the centre line of the hallway the door
    opens onto), runs through the centre of each junction where the route changes hallway and ends
    at the goal door's hallway point; every stretch is axis-aligned (``N = 1`` when the two doors face
    each other across the hallway). It is the shortest such route in
    the hallway graph of the module docstring (Dijkstra). Raises :class:`RouteError` for an unknown
    room, ``start_room == goal_room``, or rooms no hallway route joins."""
    check_rooms(office_map, start_room, goal_room)
    hs = office_map.hallways
    h_start, h_goal = _door_hallway(office_map, start_room), _door_hallway(office_map, goal_room)
    # nodes: 0 = start point, 1 = goal point, then the junctions; each node lies on one or two hallways
    points: list[tuple[float, float]] = [office_map.hallway_point(start_room), office_map.hallway_point(goal_room)]
    on: list[set[int]] = [{h_start}, {h_goal}]
    for i, j, c in junctions(office_map):
        points.append(c)
        on.append({i, j})
    edges: dict[int, list[tuple[float, int]]] = {k: [] for k in range(len(points))}
    for k, h in enumerate(hs):
        axis = 0 if _horizontal(h) else 1
        members = sorted((points[n][axis], n) for n in range(len(points)) if k in on[n])
        for (pa, a), (pb, b) in zip(members, members[1:], strict=False):
            edges[a].append((pb - pa, b))
            edges[b].append((pb - pa, a))
    dist = {0: 0.0}
    prev: dict[int, int] = {}
    queue = [(0.0, 0)]
    while queue:
        d, n = heapq.heappop(queue)
        if n == 1:
            break
        if d > dist.get(n, math.inf):
            continue
        for w, m in edges[n]:
            if d + w < dist.get(m, math.inf) - 1e-12:
                dist[m], prev[m] = d + w, n
                heapq.heappush(queue, (d + w, m))
    if 1 not in dist:
        raise RouteError(f"map '{office_map.name}': no hallway route from room {start_room} to room {goal_room}")
    path = [1]
    while path[-1] != 0:
        path.append(prev[path[-1]])
    poly = [points[n] for n in reversed(path)]
    # keep only the corners: drop repeated points and points where the route goes straight on
    out: list[tuple[float, float]] = [poly[0]]
    for p in poly[1:]:
        if math.dist(p, out[-1]) < _EPS:
            continue
        if len(out) >= 2 and abs(_cross(out[-2], out[-1], p)) < _EPS:
            out[-1] = p
        else:
            out.append(p)
    return np.array(out, dtype=float)


def _cross(a: tuple[float, float], b: tuple[float, float], c: tuple[float, float]) -> float:
    return (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])


def _direction(a: np.ndarray, b: np.ndarray) -> tuple[int, int]:
    d = b - a
    if abs(d[0]) > _EPS and abs(d[1]) > _EPS:  # pragma: no cover - junction centres keep stretches axis-aligned
        raise RouteError(f"hallway stretch {a.tolist()} -> {b.tolist()} is not axis-aligned")
    return (int(np.sign(d[0])), int(np.sign(d[1])))


def _side(before: tuple[int, int], after: tuple[int, int], where: str) -> str:
    """``left`` or ``right``: the turn from travel direction ``before`` to ``after`` (unit axis vectors)."""
    cross = before[0] * after[1] - before[1] * after[0]
    if cross == 0:
        if before == after:  # out of a door facing a hallway's mouth, or a door in a hallway's end wall
            raise RouteError(f"{where}: the route goes straight on where it must turn (no behavior for it)")
        raise RouteError(f"{where}: the route turns back on itself (no behavior for a U-turn)")
    return "left" if cross > 0 else "right"


def _turn(before: tuple[int, int], after: tuple[int, int], where: str) -> Leg:
    """The turn manoeuvre from travel direction ``before`` to ``after``, until it is done."""
    return Leg(f"turn_{_side(before, after, where)}", (("done", True),))


def _follow_until(coord: float, direction: tuple[int, int]) -> Leg:
    """``follow_hallway`` until the robot passes ``coord`` along ``direction``."""
    dx, dy = direction
    key = ("x_above" if dx > 0 else "x_below") if dx else ("y_above" if dy > 0 else "y_below")
    return Leg("follow_hallway", ((key, round(float(coord), 9)),))


def _stretch_hallway(office_map: OfficeMap, a: np.ndarray, b: np.ndarray) -> Hallway:
    """The hallway a stretch of the route runs along (the one along its axis holding its middle)."""
    mid = (a + b) / 2.0
    along_x = abs(b[0] - a[0]) > _EPS
    for h in office_map.hallways:
        if _horizontal(h) == along_x and h.contains(float(mid[0]), float(mid[1])):
            return h
    for h in office_map.hallways:  # a stretch across a hallway (a door facing the goal's)
        if h.contains(float(mid[0]), float(mid[1])):
            return h
    raise RouteError(f"map '{office_map.name}': no hallway holds the stretch {a.tolist()} -> {b.tolist()}")


def side_openings(office_map: OfficeMap, hallway: Hallway, travel: tuple[int, int],
                  side: str) -> list[tuple[float, float]]:
    """The openings in ``hallway``'s wall on ``side`` of ``travel``: ``(lo, hi)`` along the travel
    axis, for each door in that wall and each hallway that leaves through it."""
    axis = 0 if travel[0] else 1
    normal = (-travel[1], travel[0]) if side == "left" else (travel[1], -travel[0])
    lo_h, hi_h = (hallway.xmin, hallway.xmax) if axis == 0 else (hallway.ymin, hallway.ymax)
    across = (hallway.ymin, hallway.ymax) if axis == 0 else (hallway.xmin, hallway.xmax)
    outward = normal[1 - axis] > 0  # the wall on that side is the hallway's upper (larger) one
    wall = across[1] if outward else across[0]
    out = []
    for door in office_map.doors.values():
        c = door.center
        if abs(c[1 - axis] - wall) < _EPS and lo_h - _EPS <= c[axis] <= hi_h + _EPS:
            out.append((c[axis] - door.width / 2.0, c[axis] + door.width / 2.0))
    for g in office_map.hallways:
        if g == hallway or not _touch(g, hallway):
            continue
        g_across = (g.ymin, g.ymax) if axis == 0 else (g.xmin, g.xmax)
        g_along = (g.xmin, g.xmax) if axis == 0 else (g.ymin, g.ymax)
        if (g_across[1] > wall + _EPS) if outward else (g_across[0] < wall - _EPS):
            out.append((max(g_along[0], lo_h), min(g_along[1], hi_h)))
    return out


def opening_lead(office_map: OfficeMap, start: np.ndarray, target: tuple[float, float],
                 hallway: Hallway, travel: tuple[int, int], side: str) -> float:
    """Where (the coordinate along ``travel``) a manoeuvre that takes the first opening on ``side``
    is started, on the stretch of ``hallway`` from ``start`` to the opening ``target`` (``(lo, hi)``
    along the travel axis: the goal door, or the mouth of the hallway turned into).

    Halfway between the opening's near edge and the far edge of the last opening on the same side
    before it (or the stretch's start), and at most :data:`OPENING_LEAD_MAX_M` before the opening's
    centre: the manoeuvre takes the first side opening it comes to, so it must start after the one
    before (``x_below = 8.0`` for Room 2's door approached westward, Room 3's door 4 m before it)."""
    axis = 0 if travel[0] else 1
    sign = travel[axis]

    def along(v: float) -> float:  # distance along the travel direction from the stretch's start
        return (v - float(start[axis])) * sign

    near = min(along(target[0]), along(target[1]))
    centre = (along(target[0]) + along(target[1])) / 2.0
    prev = 0.0
    for lo, hi in side_openings(office_map, hallway, travel, side):
        far = max(along(lo), along(hi))
        if prev < far < near - _EPS:
            prev = far
    at = max((prev + near) / 2.0, centre - OPENING_LEAD_MAX_M)
    return float(start[axis]) + sign * at


def door_overlap(office_map: OfficeMap, room_a: int, room_b: int) -> float:
    """How far (m) the openings of the doors of ``room_a`` and ``room_b`` overlap along the wall line:
    ``min(hi_a, hi_b) - max(lo_a, lo_b)`` of the two openings ``[centre - width/2, centre + width/2]``
    along the door walls' direction (negative: the gap between them; ``-inf`` when the walls are not
    parallel)."""
    a, b = office_map.door_of(room_a), office_map.door_of(room_b)
    if a.orientation != b.orientation:
        return -math.inf
    axis = 0 if a.orientation == "horizontal" else 1
    lo_a, hi_a = a.center[axis] - a.width / 2.0, a.center[axis] + a.width / 2.0
    lo_b, hi_b = b.center[axis] - b.width / 2.0, b.center[axis] + b.width / 2.0
    return min(hi_a, hi_b) - max(lo_a, lo_b)


def straight_across(office_map: OfficeMap, start_room: int, goal_room: int) -> bool:
    """True when ``goal_room``'s door is straight across the hallway from ``start_room``'s.

    The two doors open onto the same hallway from its opposite walls (outward normals opposite) and
    their openings overlap along the hallway by at least the robot's width
    (:func:`door_overlap` ``>=`` :data:`~episodic_air.robot.BODY_WIDTH`): a robot that leaves the
    start door perpendicular to the hallway, anywhere in the shared stretch, passes the goal door."""
    a, b = office_map.door_of(start_room), office_map.door_of(goal_room)
    if _door_hallway(office_map, start_room) != _door_hallway(office_map, goal_room):
        return False
    if abs(a.normal[0] + b.normal[0]) > _EPS or abs(a.normal[1] + b.normal[1]) > _EPS:
        return False
    return door_overlap(office_map, start_room, goal_room) >= BODY_WIDTH - _EPS


def plan_route(office_map: OfficeMap, start_room: int, goal_room: int, *, goal_depth: float = 1.0) -> Route:
    """The demonstrator's route from ``start_room`` to ``goal_room``, written from the map.

    The legs follow the rule of the module docstring along :func:`hallway_route`; for Room 8 ->
    Room 2 on the ``office`` map they are the legs of the shipped ``room8_to_room2`` route file.
    Raises :class:`RouteError` (one line, naming the problem) for an unknown room, ``start_room ==
    goal_room`` or rooms that no hallway route joins."""
    poly = hallway_route(office_map, start_room, goal_room)
    start_door, goal_door = office_map.door_of(start_room), office_map.door_of(goal_room)
    out_dir = (int(round(start_door.normal[0])), int(round(start_door.normal[1])))
    in_dir = (-int(round(goal_door.normal[0])), -int(round(goal_door.normal[1])))
    where = f"map '{office_map.name}', room {start_room} -> room {goal_room}"
    legs = [Leg("exit_room", (("done", True),))]
    if straight_across(office_map, start_room, goal_room):
        legs.append(Leg("enter_room", (("in_room", goal_room),)))  # straight across the hallway
    else:
        heading = out_dir
        for k in range(len(poly) - 1):
            travel = _direction(poly[k], poly[k + 1])
            if k == 0:
                legs.append(_turn(heading, travel, where))  # out of the door, onto the hallway
            else:  # a junction: the side hallway's manoeuvre, started before its mouth
                side = _side(heading, travel, where)
                here = _stretch_hallway(office_map, poly[k - 1], poly[k])
                nxt = _stretch_hallway(office_map, poly[k], poly[k + 1])
                mouth = (nxt.xmin, nxt.xmax) if heading[0] else (nxt.ymin, nxt.ymax)
                lead = opening_lead(office_map, poly[k - 1], mouth, here, heading, side)
                legs += [_follow_until(lead, heading), Leg(f"take_hallway_{side}", (("done", True),))]
            heading = travel
        side = _side(heading, in_dir, where)
        axis = 0 if heading[0] else 1
        centre = goal_door.center[axis]
        start = poly[-2] if len(poly) >= 2 else poly[0]
        here = _stretch_hallway(office_map, start, poly[-1])
        target = (centre - goal_door.width / 2.0, centre + goal_door.width / 2.0)
        legs.append(_follow_until(opening_lead(office_map, start, target, here, heading, side), heading))
        legs.append(Leg(f"take_door_{side}", (("in_room", goal_room),)))
    name = f"{office_map.name}_room{start_room}_to_room{goal_room}"
    return Route(name, office_map.name, start_room, goal_room, tuple(legs), float(goal_depth))
