"""Manoeuvres: behaviors that end on their own perceptual trigger (the reactive half of Figure 1).

A plain behavior (a set of motor schemata, Eq 4) runs until the episodic layer picks another at an
event, so a turn timed by events is off by about one event (some 30 deg of turn, 0.15 m of travel).
A *manoeuvre* is a short sequence of schema sets, each ended by what the sonars see
(:mod:`episodic_air.behavior.perception`) -- a perceptual trigger, as behavioral assemblages are
sequenced in the motor-schema tradition. It reports :class:`~episodic_air.behavior.status.Status`:
``RUNNING`` until its last trigger fires (``DONE``) or a phase runs out of time (``FAILED``). Once
done or failed it *holds*: it keeps running its hold schemata (what a plain behavior of the same
name would do) until the controller picks something else. Sensors only: no map, pose or coordinates.

Turns are right angles in the building's frame (:class:`~episodic_air.behavior.heading.HeadingTracker`:
the heading against the walls, from the sonar ring and the commanded turns), so that no threshold
is fixed to one hallway's width. Registered kinds (``kind`` of :class:`Manoeuvre`):

* ``ThroughDoor`` -- *out of a room* (``target = "deepest"``): a whole turn in place scans the room
  for its door (:class:`~episodic_air.behavior.door_scan.DoorScan`), the robot turns to it, passes
  it along its normal and stops in the hallway's middle (:class:`_PassOut`); with no door found, or
  the scan showing a hallway's walls (:func:`_in_hallway`), it turns to the deepest opening on the
  ring and passes it (:class:`_Pass`); in a room whose scan shows its walls but no door, it scans
  again near the far walls, then follows the walls until one shows (:class:`_WallSearch`).
  ``"ahead"``: the opening nearest ahead, centred, then passed (crossing a hallway into the room
  opposite).
* ``TurnOntoHallway`` -- a right angle toward ``side`` from the frame direction nearest the heading
  (out of a door onto the hallway's axis); holds by following the hallway.
* ``TakeSideDoor`` -- follow the hallway until an opening on ``side`` is level with the robot (both
  side sonars far beyond the tracked wall), a right angle from the axis followed, pass the door.
* ``TakeSideHallway`` -- follow the hallway until an opening on ``side`` is level with no wall across
  the axis close ahead, or until the hallway ends ahead in a T or an L with that side open, then a
  right angle from the axis followed; holds by following the new hallway.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from episodic_air.behavior.behavior import Behavior
from episodic_air.behavior.door_scan import Door, DoorScan
from episodic_air.behavior.doorway import fit_doorway
from episodic_air.behavior.heading import HeadingTracker, wrap
from episodic_air.behavior.perception import (
    FRONT,
    FRONT_SECTOR,
    LEFT_PAIR,
    RIGHT_PAIR,
    front_range,
    gap,
    openings,
    side_open,
    side_range,
    side_wall,
)
from episodic_air.behavior.schemata import Schema, SchemaError, make_schema
from episodic_air.behavior.status import Status
from episodic_air.registry import Registry
from episodic_air.robot import ROBOT_RADIUS, SONAR_MAX_RANGE, SONAR_POSES

__all__ = [
    "MANOEUVRES",
    "Manoeuvre",
    "ManoeuvreRun",
    "TakeSideDoor",
    "TakeSideHallway",
    "ThroughDoor",
    "TurnOntoHallway",
    "make_manoeuvre",
]

FloatArray = NDArray[np.float64]

# The schema sets the phases blend (those of the plain behaviors of the default library).
_AVOID = ("AvoidObstacle", {"gain": 1.0, "influence": 0.6, "safety": 0.3})
_CENTRE = ("AvoidObstacle", {"gain": 0.3, "influence": 2.0, "safety": 0.3, "sector": "diagonal"})
_FORWARD = ("MoveForward", {"gain": 1.0})
_PASS_FRONT = ("EnterOpening", {"gain": 1.2, "side": "front", "depth": 1.0})
ROTATE_FORWARD_GAIN = 0.0
"""Forward pull while rotating toward something: none, a turn in place (pushed off anything close)."""
DOORWAY_WIDTH_M = 1.2
"""The nearest echoes left and right closer together than this: the robot is in a doorway."""
ALONG_HALLWAY_M = 3.5
"""Both side sonars of one side farther than this: out in a hallway, seen along its axis (a room
less deep than this, seen from inside, never shows it)."""
ACROSS_SONARS = (2, 5)
"""The +-30 deg sonars: they read the wall across a hallway beside a door in it."""
ACROSS_WALL_M = 1.4
"""...nearer than this: the far side of a hallway (2 m wide or less) is ahead."""
BEYOND_WALL_M = 1.6
"""Through a doorway, a wall nearer than this ahead is the far side of the hallway beyond it."""
OPENING_DEPTH_M = 1.0
"""How much farther than the wall beside it an opening must read."""
SEARCH_TICKS = 50
"""A whole turn in place at the blend's rate (some 7 deg a tick): a doorway not seen by then is
searched for again at half the rate (:class:`ThroughDoor`)."""
ALIGN_TOL_RAD = math.radians(12.0)
"""An opening this close to straight ahead is centred."""
THROUGH_FRONT_M = 2.0
"""The forward sonars read farther than this: the robot looks through the doorway it passes (:class:`_Pass`)."""
INSIDE_M = 1.0
"""Into a room: the robot's centre this far past the doorway is in the room (a task's arrival is 1 m
inside its walls, :class:`~episodic_air.task.Task`)..."""
OPENED_M = 0.3
"""...with the sides reading this much wider than in the doorway."""
CLEAR_TICKS = 8
"""Both side pairs read clear of a doorway's jambs this many ticks in a row (some 0.35 m of travel):
out of the doorway (:class:`ThroughDoor`)."""
SCAN_EXTRA_RAD = math.radians(20.0)
"""A room's scan turns a whole turn and this much more (the first rings' neighbours seen twice)."""
HALLWAY_MAX_M = 3.6
"""Parallel walls on either side at most this far apart and no wall across their axis within the
sonar's range (:func:`_in_hallway`, on the room scan's walls): the robot stands in a hallway, and
``exit_room`` takes the deepest opening rather than the scan's door."""
HALF_HALLWAY_MAX_M = 1.9
"""Driven this far past the door's line, the robot is at or past the middle of any hallway (3.5 m wide
at most) (:class:`_PassOut`)."""
SCAN_MIN_READINGS = 4
"""Readings through a wall that make the scan's door, at least..."""
FAINT_SHARE = 0.2
"""...and at least this share of the readings the narrowest doorway would give at the door's distance
(:meth:`~episodic_air.behavior.door_scan.DoorScan.door_readings`: a door near the robot shows through
dozens of beams; a few there are dropouts or echoes). Fewer than :data:`SCAN_MIN_READINGS` but that
share, farther off than :data:`CONFIRM_FROM_M`: the robot drives that near to it and scans again
once; otherwise, or with no door found, in a room (three walls or more seen) the far walls are
scanned again from near (:data:`NEAR_SCAN_M`) and then the walls are searched (:class:`_WallSearch`);
elsewhere the deepest opening on the ring is taken."""
CONFIRM_FROM_M = 1.3
"""...from this far from the faint door (a 0.8 m door fills a sonar's cone from 3 m)."""
NEAR_WALL_M = 2.0
"""A room's scan that found no door saw the walls this near closely enough: a 15 deg cone is 0.53 m
wide at 2 m and fits a 0.8 m door for some 8 deg of the turn. Each wall farther off is scanned again..."""
NEAR_SCAN_M = 1.5
"""...from this far from it (two neighbouring far walls from one place, this far from both), the nearest
first, before the walls are searched (:class:`_WallSearch`, for a door in a corner, seen from
no place in the room's middle)."""
ALIGN_TURN_RAD = math.radians(4.0)
"""A right-angle turn (:class:`_FrameTurn`) is done this close to its target heading."""
SLOW_TURN_RAD = math.radians(20.0)
"""...and turns at the full rate until this close to it."""
TURN_GAIN = 6.0
"""Within :data:`SLOW_TURN_RAD`, the blend's angle per radian of heading error (with the blend's
k_omega = 0.8 it turns some half the error in a tick of 0.1 s)."""
FINE_TURN_MAG = 0.05
"""The length of that slow vector: a crawl (at most 0.025 m/s) while the heading settles."""
SMOOTHING_TICKS = 3
"""The triggers see the per-sonar median of this many readings (those before the manoeuvre began
included: :meth:`Manoeuvre.start`)."""
WALL_TRACK_M = 0.25
"""A side reading this much farther than the tracked wall still moves it (the robot drifting away)."""
APPROACH_M = 0.7
"""Leaving a room, the robot first drives to the point this far in front of the door on its normal
(:class:`_PassOut`): it then goes through square, not obliquely past a jamb."""
ON_NORMAL_M = 0.15
"""...unless it is this close to the normal already."""
ARRIVED_M = 0.15
"""...and is there when this close to it (by the commands' account)."""
DOOR_LINE_AGREE_M = 0.5
"""Out of the door, a wall behind read this close to where the commands put the door's line is the
door's wall (farther or nearer: the room seen back through the doorway, a jamb)."""
FIT_NEAREST_M = 0.4
"""Leaving a room, the rings kept for the doorway's fit (:func:`~episodic_air.behavior.doorway.fit_doorway`)
are read this far or more before the door's line (nearer, the forward sonars' cones are wider than
the gap)..."""
FIT_FROM_M = 1.6
"""...and no farther than this (m; farther, a cone's footprint on the wall is wider than a jamb's
place needs)..."""
FIT_TURN_RAD = math.radians(3.0)
"""...each turned this much or moved :data:`FIT_MOVE_M` from the last one kept..."""
FIT_MOVE_M = 0.04
"""(m) -- so that the kept rings look at the doorway from spread places and headings..."""
FIT_RINGS = 8
"""...the last this many of them..."""
MIN_FIT_RINGS = 4
"""...and at least this many new since the last fit; the door is placed again whenever this many new
rings are kept, on the approach, when the robot has squared up to it and on the way out..."""
WALLED_FROM_M = 1.2
"""Leaving a room, within this of the door's line (the forward cones, 0.3 m wide there, fit any door),
within :data:`WALLED_ON_NORMAL_M` of its normal (as placed now, or as the scan placed it) and facing
out, both forward sonars reading no farther
than :data:`WALL_AHEAD_M` past that line
(past it: than that) for :data:`WALLED_TICKS` ticks in a row: a wall stands where the door was
placed (a wrong door, or one placed a metre off), and the room is scanned again from there..."""
WALLED_ON_NORMAL_M = 0.3
"""...(m: the forward cones span some 0.35 m at the line, so from within this of the normal one of them
looks through the narrowest door if it is there; from farther off, on the way back onto the normal
from beside the door, they look at the wall beside it)..."""
WALL_AHEAD_M = 0.5
"""...(m: the forward sonars' readings past the door's line that make a wall there)..."""
WALLED_TICKS = 5
"""...(0.5 s)..."""
MAX_WALLED = 2
"""...at most this many times, then the exit fails."""
MAX_DOOR_FITS = 12
"""...at most this many times."""
MAX_DOOR_SHIFT_M = 0.7
"""A fit that moves the door farther than this from where the scan put it is not taken (two gaps seen
as one, a box's edge)."""
FOLLOW_TICKS = 1500
"""The longest a manoeuvre follows the hallway before its opening is level (:class:`TakeSideDoor`,
:class:`TakeSideHallway`): the length of the longest generated hallway (36 m,
:mod:`episodic_air.buildings`) at the follow's speed in the narrowest (about 0.024 m a tick in a 1.65 m
hallway), so that a phase never runs out of time short of an opening the hallway has."""
SEARCH_WALL_M = 0.9
"""Searching a room's walls for a door the scan missed (:class:`_WallSearch`): the robot's centre
this far from the wall followed (the side sonars' cones 0.2 m wide at the wall)..."""
SEARCH_DEEP_TICKS = 5
"""...a door on the right read for at least this many ticks in a row (0.12 m; the smoothed readings
already outvote one dropout)..."""
SEARCH_AHEAD_M = 2.2
"""...a door in a wall ahead looked for where a sonar's axis meets it this near (a 0.8 m gap fits the cones
seen at 30 deg)..."""
SEARCH_SONARS = (2, 3, 4, 5, 6)
"""...by the forward sonars (+30 to -50 deg: the right diagonal ones read the wall followed ahead)..."""
_CORNER_CLEAR_M = 0.3  # ...where they meet the wall ahead this far from its ends (a cone astride a corner)
WALL_GAIN = 1.5
"""...and the heading turned toward the wall by ``atan(WALL_GAIN * error)`` for an error (m) in its distance."""
SEARCH_TICKS_MAX = 1500
"""The search's time: a whole round of a 7 x 6 m room at the follow's speed, with its four corner turns."""
_FRONT_AGREE_M = 0.3  # m, the forward sonars read one wall ahead when this close to each other
_FRONT_SONAR_X = float(SONAR_POSES[FRONT[0], 0])  # m, the forward sonars ahead of the robot's centre
_SIDE_SONAR_X = float(SONAR_POSES[RIGHT_PAIR[0], 0])  # m, the front side sonar ahead of the centre...
_SIDE_SONAR_Y = abs(float(SONAR_POSES[RIGHT_PAIR[0], 1]))  # m, ...and beside it

ACROSS_BOTH_M = 0.5
"""A wall across the hallway ahead is read by both forward sonars, each within this of its distance
(:class:`TakeSideHallway`)."""
END_AHEAD_M = 1.0
"""The forward sonars read a wall nearer than this, with the turn's side open beyond it: the robot
stands in the middle of the hallway that crosses the end of its own (a T, :class:`TakeSideHallway`)."""


def _schemata(*items: tuple[str, dict[str, Any]]) -> tuple[Schema, ...]:
    return tuple(make_schema(name, **params) for name, params in items)


def _sum(schemata: tuple[Schema, ...], sonar: FloatArray, bumpers: FloatArray) -> FloatArray:
    total = np.zeros(2)
    for s in schemata:
        total += s(sonar, bumpers)
    return total


_FOLLOW = _schemata(_FORWARD, _AVOID, _CENTRE)
_PASS = _schemata(_FORWARD, _AVOID, _PASS_FRONT)
_AVOID_ONLY = _schemata(_AVOID)


def _rotate(direction: float, sonar: FloatArray, bumpers: FloatArray) -> FloatArray:
    """Turn toward ``direction`` (+1 left, -1 right) nearly in place, pushed off anything close."""
    return np.array([ROTATE_FORWARD_GAIN, direction]) + _sum(_AVOID_ONLY, sonar, bumpers)


class ManoeuvreRun:
    """One execution of a manoeuvre: the phase it is in and what its triggers have seen."""

    def __init__(self, limits: dict[str, int]) -> None:
        self.phase = next(iter(limits))
        self.ticks = 0  # in the current phase
        self.status = Status.RUNNING
        self._limits = limits
        self._recent: list[FloatArray] = []  # the last SMOOTHING_TICKS sonar readings
        self._own_heading = HeadingTracker()  # when the caller keeps none (a run driven on its own)
        self.heading = self._own_heading

    def prime(self, recent: Sequence[FloatArray]) -> None:
        """Start the triggers' window with the readings of the ticks just before this run (oldest
        first): a dropout on the run's first tick is then outvoted too."""
        self._recent = [np.asarray(r, dtype=np.float64) for r in list(recent)[-(SMOOTHING_TICKS - 1):]]

    def _smoothed(self, sonar: FloatArray) -> FloatArray:
        """The per-sonar median of the last :data:`SMOOTHING_TICKS` readings: what the triggers see, so
        that a dropout (one missed echo, read as the maximum range) opens no wall. Without
        :meth:`prime` the first tick's reading stood alone: a dropout straight ahead of a robot
        inside a room read as a doorway, and ``exit_room`` drove into the room."""
        self._recent = [*self._recent[-(SMOOTHING_TICKS - 1):], np.asarray(sonar, dtype=np.float64)]
        out: FloatArray = np.median(np.stack(self._recent), axis=0)
        return out

    def _go(self, phase: str) -> None:
        self.phase, self.ticks = phase, 0

    def step(self, sonar: FloatArray, bumpers: FloatArray,
             heading: HeadingTracker | None = None) -> tuple[FloatArray, Status]:
        """The motion vector for this tick's readings and the manoeuvre's status after it; ``heading``:
        the robot's heading in the building's frame, advanced to this tick (a fresh tracker if None)."""
        if self.status is not Status.RUNNING:
            return self.hold(sonar, bumpers), self.status
        if heading is None:
            heading = self._own_heading
            heading.advance(sonar)
        self.heading = heading
        self.ticks += 1
        vec = self.advance(sonar, self._smoothed(sonar), bumpers)
        if self.status is Status.RUNNING and self.ticks > self._limits[self.phase]:
            self.status = Status.FAILED  # a phase ran out of time: the controller should choose again
        return vec, self.status

    def advance(self, sonar: FloatArray, seen: FloatArray, bumpers: FloatArray) -> FloatArray:
        """One tick of the current phase: ``sonar`` drives the schemata, ``seen`` (smoothed) the triggers."""
        raise NotImplementedError  # pragma: no cover - each kind defines it

    def hold(self, sonar: FloatArray, bumpers: FloatArray) -> FloatArray:
        """What the manoeuvre does once done or failed, until the controller picks another behavior."""
        return _sum(_PASS, sonar, bumpers)


class _FrameTurn:
    """Turn in place by a right angle toward ``direction`` (+1 left, -1 right) from the frame direction
    nearest the heading at the turn's start (:class:`~episodic_air.behavior.heading.HeadingTracker`):
    from facing out of a door onto the hallway's axis, or from the axis to face a side opening.
    Full rate until within :data:`SLOW_TURN_RAD` of the target, then a proportional turn; done
    once the heading is within :data:`ALIGN_TURN_RAD` of it."""

    def __init__(self, direction: float, target: float | None = None) -> None:
        self.direction = direction
        self.target = target  # a heading given, or the right angle from the first heading measured

    def base_on(self, psi: float) -> None:
        """Turn from the frame direction nearest ``psi`` (the hallway's axis while the robot followed
        it), not from the heading the turn starts at (a follow may curve into an opening first)."""
        self.target = HeadingTracker.snapped(psi) + self.direction * math.pi / 2

    def __call__(self, heading: HeadingTracker, sonar: FloatArray, bumpers: FloatArray) -> tuple[FloatArray, bool]:
        psi = heading.measure()
        if self.target is None:
            self.target = HeadingTracker.snapped(psi) + self.direction * math.pi / 2
        err = wrap(self.target - psi)
        if abs(err) <= ALIGN_TURN_RAD:
            return np.zeros(2), True
        if abs(err) > SLOW_TURN_RAD:
            return _rotate(math.copysign(1.0, err), sonar, bumpers), False
        # a slow vector at the angle that makes the blend turn by about half the error this tick; no
        # push off the walls (the robot is round: turning in place it meets nothing, and near a
        # jamb the push would outweigh so slow a vector and the heading would never settle)
        angle = max(-math.pi / 2, min(math.pi / 2, TURN_GAIN * err))
        vec = FINE_TURN_MAG * np.array([math.cos(angle), math.sin(angle)])
        if np.any(np.asarray(bumpers) > 0):
            vec = vec + _sum(_AVOID_ONLY, sonar, bumpers)
        return vec, False


class _Pass:
    """Drive through the opening ahead, once the forward sonars have looked through it. Out of a room
    (``out_to_hallway``), done when the robot stands in a hallway across it: the +-30 deg sonars read
    its far side near, the sides are not those of the doorway
    (:func:`~episodic_air.behavior.perception.gap`), and either both side sonars of one side read far
    along it, or the robot has come through the doorway (the sides closed in to its width) and both
    side pairs have read clear of its jambs for :data:`CLEAR_TICKS` ticks. Into a room, done once the
    robot is :data:`INSIDE_M` past the doorway (``position``, the commands' account: the place where the
    sides read narrowest, now :data:`OPENED_M` wider), or when the forward sonars all read its far
    wall nearer than :data:`BEYOND_WALL_M`."""

    def __init__(self, out_to_hallway: bool) -> None:
        self.seen_through = False
        self.in_doorway = False  # the sides have closed in to a doorway's width since it was seen through
        self.clear_ticks = 0  # ticks in a row, since, that both side pairs read clear of the jambs
        self.out_to_hallway = out_to_hallway  # passing out of a room: a hallway seen along its axis ends it too
        self._narrowest: tuple[float, FloatArray] | None = None  # into a room: the doorway's gap and place

    def __call__(self, sonar: FloatArray, seen: FloatArray, bumpers: FloatArray,
                 position: FloatArray) -> tuple[FloatArray, bool]:
        ahead = front_range(seen)
        if ahead >= THROUGH_FRONT_M:
            self.seen_through = True
        width = gap(seen)
        if self.seen_through and width < DOORWAY_WIDTH_M:
            self.in_doorway = True
        if self.out_to_hallway:
            # out of a room: a wall across ahead (the hallway's far side, +-30 deg sonars; there may be
            # a door in it) while the hallway runs far along one side (both side sonars of that
            # side), or -- a robot skewed near a hallway's end does not see that -- once it has come
            # through the doorway and both side pairs have read clear of its jambs for a while (a
            # robot skewed in the doorway sees past the jambs at once)
            across = min(float(seen[i]) for i in ACROSS_SONARS) < ACROSS_WALL_M  # one of them: a door may be in it
            along = any(min(float(seen[a]), float(seen[b])) >= ALONG_HALLWAY_M for a, b in (LEFT_PAIR, RIGHT_PAIR))
            clear = all(min(float(seen[a]), float(seen[b])) >= DOORWAY_WIDTH_M for a, b in (LEFT_PAIR, RIGHT_PAIR))
            self.clear_ticks = self.clear_ticks + 1 if self.in_doorway and clear else 0
            out = self.in_doorway and (along or self.clear_ticks >= CLEAR_TICKS)
            done = (self.seen_through and width >= DOORWAY_WIDTH_M and out
                    and (across or self.clear_ticks >= CLEAR_TICKS))
        else:
            # into a room: INSIDE_M past the doorway (where the sides read narrowest, by the commands)
            # with the sides wider again (one of them may run on along a wall that a jamb begins), or
            # the forward sonars all read the room's far wall near
            here = np.asarray(position, dtype=np.float64)
            if self.seen_through and (self._narrowest is None or width < self._narrowest[0]):
                self._narrowest = (width, here.copy())
            inside = (self._narrowest is not None and width >= self._narrowest[0] + OPENED_M
                      and float(np.hypot(*(here - self._narrowest[1]))) >= INSIDE_M)
            done = self.seen_through and (inside or float(np.max(seen[list(FRONT_SECTOR)])) < BEYOND_WALL_M)
        return _sum(_PASS, sonar, bumpers), done


def _steer(tracker: HeadingTracker, heading: float, sonar: FloatArray, bumpers: FloatArray) -> FloatArray:
    """Drive on, turning toward the frame heading ``heading`` (rad), pushed off anything close."""
    angle = max(-math.pi / 4, min(math.pi / 4, TURN_GAIN * wrap(heading - tracker.measure())))
    return np.array([math.cos(angle), math.sin(angle)]) + _sum(_AVOID_ONLY, sonar, bumpers)


def _drive_to(tracker: HeadingTracker, point: FloatArray, sonar: FloatArray,
              bumpers: FloatArray) -> FloatArray | None:
    """Toward ``point`` (the frame, by the commands' account): turn in place while it lies behind,
    else drive on toward it; None once within :data:`ARRIVED_M`."""
    to = point - tracker.position
    if float(np.hypot(*to)) <= ARRIVED_M:
        return None
    err = wrap(math.atan2(to[1], to[0]) - tracker.measure())
    if abs(err) > math.pi / 2:
        return _rotate(math.copysign(1.0, err), sonar, bumpers)
    return _steer(tracker, math.atan2(to[1], to[0]), sonar, bumpers)


class _PassOut:
    """Out of a room through the door its scan found (:class:`~episodic_air.behavior.door_scan.Door`),
    the door's place kept by the commands (:attr:`HeadingTracker.position`):

    1. **approach** -- drive to the point :data:`APPROACH_M` in front of the door on its normal (skipped
       when the robot is that close to the door's line already, or within :data:`ON_NORMAL_M` of
       the normal);
    2. **square** -- turn in place to face along the door's normal (:class:`_FrameTurn`);
    3. **out** -- drive along the normal, steered back onto it, through the doorway; done in the
       hallway's middle: the wall ahead no farther than the door's wall behind (as the sonars read
       it, :meth:`HeadingTracker.wall_across`, when within :data:`DOOR_LINE_AGREE_M` of the door's
       line by the commands; else -- the beams behind looking back into the room through the
       doorway -- as far as the commands put that line), or the robot :data:`HALF_HALLWAY_MAX_M`
       past the door's line.

    From :data:`FIT_FROM_M` before the door's line on, the door is placed again along its wall from the
    rings read on the way (:func:`~episodic_air.behavior.doorway.fit_doorway`: the jambs seen from near)
    whenever :data:`MIN_FIT_RINGS` new ones are kept, so that the approach's point, the squaring and the
    way out follow the door's place as the sonars see it."""

    def __init__(self, heading: HeadingTracker, door: Door) -> None:
        self.heading = heading
        self.normal = door.wall_direction
        self.u = np.array([math.cos(self.normal), math.sin(self.normal)])  # out through the door
        self.v = np.array([-self.u[1], self.u[0]])  # along the door's wall
        self.door = heading.position + door.distance * np.array([math.cos(door.bearing), math.sin(door.bearing)])
        self._scanned = self.door.copy()  # where the scan placed it (the refits move self.door)
        rel = heading.position - self.door
        self.stage = "out"
        if float(rel @ self.u) < -APPROACH_M - 0.1 and abs(float(rel @ self.v)) > ON_NORMAL_M:
            self.stage = "approach"
        elif abs(wrap(self.normal - heading.measure())) > SLOW_TURN_RAD:
            self.stage = "square"
        self._square = _FrameTurn(0.0, target=self.normal)
        self._rings: list[tuple[FloatArray, float, float, float]] = []  # (sonar, phi, u, v) before the door
        self._walled = 0  # ticks in a row that a wall has stood right ahead on the way out
        self.blocked = False  # no doorway where the door was placed: a wall ahead (scan again)
        self._fits = 0
        self._new = 0  # rings kept since the last fit

    def _keep_ring(self, sonar: FloatArray, beyond: float, lateral: float) -> None:
        """Keep this ring for the doorway's fit if the robot stands before the door and has moved or
        turned since the last one kept (a spread of views pins the gap down)."""
        if not -FIT_FROM_M <= beyond <= -FIT_NEAREST_M:
            return
        phi = wrap(self.heading.measure() - self.normal)
        if self._rings:
            _, phi0, u0, v0 = self._rings[-1]
            if abs(wrap(phi - phi0)) < FIT_TURN_RAD and math.hypot(beyond - u0, lateral - v0) < FIT_MOVE_M:
                return
        self._rings = [*self._rings[-(FIT_RINGS - 1):], (np.array(sonar, dtype=np.float64), phi, beyond, lateral)]
        self._new += 1

    def _refit(self) -> bool:
        """Place the door again from the kept rings (:func:`~episodic_air.behavior.doorway.fit_doorway`):
        True if it moved it. The scan placed it from the room's middle; from here the jambs show."""
        if self._fits >= MAX_DOOR_FITS or self._new < MIN_FIT_RINGS:  # (new rings are kept rings)
            return False
        self._fits += 1
        fit = fit_doorway(self._rings)
        self._new = 0
        if fit is None or abs(fit.centre) > MAX_DOOR_SHIFT_M:
            return False
        # along the wall only: how far off the door's line is the commands' to keep (the fit's face is
        # the nearest face, a jamb's, where the commands' line is the wall's as the scan saw it)
        self.door = self.door + fit.centre * self.v
        self._rings = [(r, phi, u, v - fit.centre) for r, phi, u, v in self._rings]  # in the door's new frame
        return True

    def _place(self) -> tuple[float, float]:
        """Where the robot is from the door (by the commands): how far beyond its line, how far along its wall."""
        rel = self.heading.position - self.door
        return float(rel @ self.u), float(rel @ self.v)

    def __call__(self, sonar: FloatArray, seen: FloatArray, bumpers: FloatArray,
                 position: FloatArray) -> tuple[FloatArray, bool]:
        """One tick of the pass (``position``: unused, the door's place is kept by the commands already)."""
        beyond, lateral = self._place()
        self._keep_ring(sonar, beyond, lateral)
        if self.stage == "approach":
            if self._refit():  # the door placed again as the robot nears it: the approach's point moves with it
                beyond, lateral = self._place()
            vec = _drive_to(self.heading, self.door - APPROACH_M * self.u, sonar, bumpers)
            if vec is not None and beyond < -APPROACH_M:
                return vec, False
            self.stage = "square"
        if self.stage == "square":
            vec, squared = self._square(self.heading, sonar, bumpers)
            if not squared:
                return vec, False
            self.stage = "out"
            if self._refit():
                lateral = self._place()[1]
        elif self.stage == "out" and self._refit():
            # on the way out, placed again from the newest views of the doorway
            lateral = self._place()[1]
        if self.stage == "out":
            # near the door's line and facing out, both forward sonars end about where that line is
            # (or short of a hallway's far side, once past it): a wall stands there, not a doorway
            line = max(-beyond - _FRONT_SONAR_X, 0.0)  # the door's line ahead of the forward sonars
            facing = abs(wrap(self.normal - self.heading.measure())) < SLOW_TURN_RAD
            off_normal = min(abs(lateral), abs(float((self.heading.position - self._scanned) @ self.v)))
            walled = (facing and -beyond <= WALLED_FROM_M and off_normal <= WALLED_ON_NORMAL_M
                      and max(float(seen[i]) for i in FRONT) < line + WALL_AHEAD_M)
            self._walled = self._walled + 1 if walled else 0
            if self._walled >= WALLED_TICKS:
                self.blocked = True
                return np.zeros(2), False
        if beyond >= ROBOT_RADIUS:
            behind = self.heading.wall_across(self.normal + math.pi)
            if behind is None or abs(behind - beyond) > DOOR_LINE_AGREE_M:
                # the wall behind not seen where the door's line is (the beams behind look back
                # through the doorway into the room): the door's line is where the commands put it
                behind = beyond
            ahead = self.heading.wall_across(self.normal, nearest=True)  # a door opposite: its jambs
            if beyond >= HALF_HALLWAY_MAX_M or (ahead is not None and ahead <= behind):
                return np.zeros(2), True
        # back onto the normal: aim at a point on it one metre on
        return _steer(self.heading, self.normal - math.atan2(lateral, 1.0), sonar, bumpers), False


def _frame_unit(k: int) -> FloatArray:
    """The unit vector of frame direction ``k`` (a multiple of 90 deg; the commands' frame)."""
    a = k * math.pi / 2
    return np.array([math.cos(a), math.sin(a)])


class _WallSearch:
    """Along the room's walls, the wall on the right, until a door shows (a door the scan did not see:
    a narrow one far off or in a corner, whose gap no 15 deg cone fits from the room's middle).

    The room's walls are the scan's (:meth:`~episodic_air.behavior.door_scan.DoorScan.walls`, from
    ``origin``; kept by the commands). The robot drives to the nearest wall, turns left at it and
    follows the walls at :data:`SEARCH_WALL_M` (centre to wall; the side sonars' cones are 0.2 m wide
    there, so a 0.8 m door shows plainly), turning left at each corner. A door is

    * ahead: a forward sonar reading through the wall ahead or the wall followed, ahead of the robot
      (:meth:`_through_wall`); placed where that sonar's axis meets the wall;
    * beside: the right side sonar reading :data:`OPENING_DEPTH_M` beyond the wall followed for
      :data:`SEARCH_DEEP_TICKS` ticks or more; placed at the middle of that stretch (a stretch open
      from a segment's first tick starts at the corner behind; one that runs into the next corner
      ends there), and the robot turns about and goes back onto the door's normal.

    The door found is passed as the scan's would be (:class:`_PassOut`, whose refits from near place
    it along its wall)."""

    def __init__(self, heading: HeadingTracker, walls: FloatArray, origin: FloatArray) -> None:
        self.heading = heading
        self.walls = np.array(walls, dtype=np.float64)  # inf: a wall the scan did not see
        self.origin = np.array(origin, dtype=np.float64)
        self.k = int(np.argmin(self.walls)) if np.isfinite(self.walls).any() else 0  # the frame direction driven
        self.stage = "to_wall"
        self._turn: _FrameTurn | None = None
        self._segment_start = 0.0  # along the wall followed, where the robot came off the last corner
        self._segment_ticks = 0
        self._wall_m = SEARCH_WALL_M  # the right wall's distance, last read beside a wall
        self._deep_from: float | None = None
        self._deep_ticks = 0
        self._door_at = np.zeros(2)  # a door found on the right (the commands' frame)...
        self._back_to = np.zeros(2)  # ...and the point on its normal the robot goes back to
        self._turned_about = False
        self._through_ticks = 0  # ticks in a row a forward sonar has read through the wall ahead

    def _to_wall(self, k: int) -> float:
        """How far the wall across frame direction ``k`` is from the robot, by the commands (inf: unseen)."""
        return float(self.walls[k % 4] - (self.heading.position - self.origin) @ _frame_unit(k))

    def _door(self, point: FloatArray, wall_k: int, readings: int) -> Door:
        """The door at ``point`` (the commands' frame) in the wall across frame direction ``wall_k``, from
        here, seen through by ``readings`` readings."""
        rel = point - self.heading.position
        return Door(math.atan2(rel[1], rel[0]), wrap(wall_k * math.pi / 2), float(np.hypot(*rel)), readings)

    def _through_wall(self, seen: FloatArray) -> tuple[FloatArray, int] | None:
        """Where a forward sonar (:data:`SEARCH_SONARS`) has read through a wall on this tick and the
        last: :data:`OPENING_DEPTH_M` beyond where its axis meets the nearer of the wall ahead and
        the one followed on the right, within :data:`SEARCH_AHEAD_M` and clear of the corners:
        that point (the commands' frame) and the wall's frame direction; else None. The part of a
        wall between the robot's line and a corner is never beside the robot: the diagonal sonars
        sweep it on the way to the corner."""
        psi = self.heading.measure()
        # the wall ahead where both forward sonars agree on it, else where the commands put the scan's
        # (one of them may look through a door ahead, or read the wall followed obliquely; the ring
        # memory's walls are no good here: the wall followed, seen obliquely, piles up ahead)
        a, b = (float(seen[i]) for i in FRONT)
        agree = abs(a - b) < _FRONT_AGREE_M and max(a, b) < SONAR_MAX_RANGE - 0.1
        ahead = (a + b) / 2 + _FRONT_SONAR_X if agree else self._to_wall(self.k)
        walls: dict[int, float] = {(self.k - 1) % 4: self._wall_m}
        if math.isfinite(ahead):
            walls[self.k % 4] = ahead
        c, s_ = math.cos(psi), math.sin(psi)
        hits: list[tuple[int, FloatArray]] = []
        for i in SEARCH_SONARS:
            x, y, theta = SONAR_POSES[i]
            o = np.array([c * x - s_ * y, s_ * x + c * y])
            axis = np.array([math.cos(psi + theta), math.sin(psi + theta)])
            best: tuple[float, int] | None = None
            for j, d in walls.items():
                cos_j = float(axis @ _frame_unit(j))
                if cos_j > 0.2:
                    r = (d - float(o @ _frame_unit(j))) / cos_j
                    if best is None or r < best[0]:
                        best = (r, j)
            if best is None or best[0] > SEARCH_AHEAD_M or float(seen[i]) <= best[0] + OPENING_DEPTH_M:
                continue
            point = o + best[0] * axis
            if all(float(point @ _frame_unit(j)) < d - _CORNER_CLEAR_M for j, d in walls.items() if j != best[1]):
                hits.append((best[1], point))
        self._through_ticks = self._through_ticks + 1 if hits else 0
        if self._through_ticks < 2:
            return None
        wall = max({j for j, _ in hits}, key=lambda w: sum(1 for j, _ in hits if j == w))
        point = np.mean([p for j, p in hits if j == wall], axis=0)
        return self.heading.position + point, wall

    def _side_run(self) -> bool:
        """The right side sonar has read through the wall followed long enough for a door."""
        return self._deep_from is not None and self._deep_ticks >= SEARCH_DEEP_TICKS

    def _corner(self, along: float, sonar: FloatArray, bumpers: FloatArray) -> FloatArray:
        """Start the left turn at a corner (or at the first wall), from the direction ``along``."""
        self.stage = "turn"
        self._turn = _FrameTurn(0.0, target=along + math.pi / 2)
        return self._turn(self.heading, sonar, bumpers)[0]

    def _side_door(self, s: float) -> None:
        """The door on the right ends at ``s`` (along the wall, the side sonar's place): go back onto its normal."""
        assert self._deep_from is not None
        centre = self.heading.position + ((self._deep_from + s) / 2 - s) * _frame_unit(self.k)
        self._door_at = centre + self._wall_m * _frame_unit(self.k - 1)
        self._back_to = centre
        self.stage = "back"
        self._turn = _FrameTurn(0.0, target=self.k * math.pi / 2 + math.pi)
        self._turned_about = False

    def __call__(self, sonar: FloatArray, seen: FloatArray, bumpers: FloatArray) -> tuple[FloatArray, Door | None]:
        along = self.k * math.pi / 2
        if self.stage == "turn":
            assert self._turn is not None
            vec, done = self._turn(self.heading, sonar, bumpers)
            if not done:
                return vec, None
            self.k = (self.k + 1) % 4
            along = self.k * math.pi / 2
            self.stage = "follow"
            self._segment_start = float(self.heading.position @ _frame_unit(self.k))
            self._segment_ticks = 0
            self._deep_from, self._deep_ticks = None, 0
        if self.stage == "back":
            # back along the wall onto the normal of the door just passed (a turn about, then straight
            # on: a point this near is orbited by a drive toward it); the pass squares up from there
            assert self._turn is not None
            if not self._turned_about:
                vec, self._turned_about = self._turn(self.heading, sonar, bumpers)
                if not self._turned_about:
                    return vec, None
            if float((self.heading.position - self._back_to) @ _frame_unit(self.k)) > 0.0:
                return _steer(self.heading, along + math.pi, sonar, bumpers), None
            return np.zeros(2), self._door(self._door_at, self.k - 1, self._deep_ticks)
        ahead = front_range(seen) + _FRONT_SONAR_X
        if self.stage == "to_wall":
            ahead = min(ahead, self._to_wall(self.k))
        if self.stage == "follow":
            s = float(self.heading.position @ _frame_unit(self.k)) + _SIDE_SONAR_X
            self._segment_ticks += 1
            right = float(seen[RIGHT_PAIR[0]]) + _SIDE_SONAR_Y
            if right > self._wall_m + OPENING_DEPTH_M:
                if self._deep_from is None:
                    # open from the segment's first tick: the door may begin right at the corner behind
                    self._deep_from = (s if self._segment_ticks > 1
                                       else self._segment_start - SEARCH_WALL_M + _SIDE_SONAR_X)
                self._deep_ticks += 1
            else:
                if self._side_run():
                    self._side_door(s)
                    return np.zeros(2), None
                self._deep_from, self._deep_ticks = None, 0
                if right < 2 * SEARCH_WALL_M:
                    self._wall_m = right
            through = self._through_wall(seen) if self._deep_from is None else None
            if through is not None:
                return np.zeros(2), self._door(*through, SEARCH_DEEP_TICKS)
            if ahead <= SEARCH_WALL_M:
                if self._side_run():
                    self._side_door(s)  # the door runs into the corner ahead
                    return np.zeros(2), None
                return self._corner(along, sonar, bumpers), None
            if self._deep_from is not None or right >= 2 * SEARCH_WALL_M:
                return _steer(self.heading, along, sonar, bumpers), None  # past an opening: straight on
            return _steer(self.heading, along - math.atan(WALL_GAIN * (right - SEARCH_WALL_M)), sonar, bumpers), None
        # to the nearest wall
        if ahead <= SEARCH_WALL_M:
            return self._corner(along, sonar, bumpers), None
        toward = _drive_to(self.heading, self.heading.position + _frame_unit(self.k), sonar, bumpers)
        return (toward if toward is not None else np.zeros(2)), None


def _in_hallway(walls: FloatArray) -> bool:
    """The scan's walls (:meth:`~episodic_air.behavior.door_scan.DoorScan.walls`) are a hallway's: two
    opposite ones at most :data:`HALLWAY_MAX_M` apart and none across them within the sonar's range
    (a room, at most 7 m long, shows a wall at one end or the other within 5 m)."""
    for k in (0, 1):
        across = walls[k] + walls[k + 2]
        if across <= HALLWAY_MAX_M and not np.isfinite(walls[1 - k]) and not np.isfinite(walls[3 - k]):
            return True
    return False


class ThroughDoor(ManoeuvreRun):
    """Face the doorway, pass it. ``target = "deepest"`` (out of a room): a whole turn in place
    scans the room (:class:`~episodic_air.behavior.door_scan.DoorScan`), then the robot turns to
    the door it found (:class:`_FrameTurn` to that heading) and passes it (:class:`_PassOut`); a
    faint door far off is scanned for again from nearer (:data:`SCAN_MIN_READINGS`); in a room with
    no door found the room is scanned again near its far walls (:data:`NEAR_SCAN_M`), then its walls
    are searched (:class:`_WallSearch`); a wall met where the door was placed starts a new scan
    (:data:`WALLED_FROM_M`); elsewhere with no door found it turns toward the deepest opening on the
    ring until it is centred ahead. ``"ahead"`` (across a hallway into the facing room): toward the
    opening nearest ahead until it is centred."""

    def __init__(self, target: str = "deepest") -> None:
        first = "scan" if target == "deepest" else "align"
        super().__init__({first: SEARCH_TICKS + 2 * SEARCH_TICKS + 20, "face": 60, "closer": 120,
                          "align": 3 * SEARCH_TICKS + 20, "search": SEARCH_TICKS_MAX, "pass": 250})
        self.target = target
        self.direction = 0.0  # the rotation chosen (+1 left, -1 right), kept once chosen
        self._pass: _Pass | _PassOut = _Pass(out_to_hallway=target == "deepest")
        self._scan = DoorScan()
        self._scan_start: float | None = None
        self._door: Door | None = None  # the door the scan found, faced and then passed
        self._face: _FrameTurn | None = None
        self._closer: FloatArray | None = None  # where a second scan is made (a faint door, far off)
        self._rescanned = False
        self._scan_origin = np.zeros(2)  # where the scan turned (the commands' frame)
        self._search: _WallSearch | None = None
        self._checked: set[int] = set()  # frame directions whose wall a scan has seen from near
        self._touring = False  # driving to scan again nearer a far wall
        self._blocked_passes = 0  # passes that met a wall where the door was placed
        self._last_scan: tuple[FloatArray, FloatArray] | None = None  # its walls and where it turned

    def _nearer_scan_point(self, walls: FloatArray) -> FloatArray | None:
        """Where to scan the room again (the commands' frame): :data:`NEAR_SCAN_M` from the nearest wall
        farther than :data:`NEAR_WALL_M` not yet scanned from near, and from the nearer such neighbour of
        it (a wall beyond the sonar's range taken at the range); None once every wall has been."""
        far = [k for k in range(4) if k not in self._checked and walls[k] > NEAR_WALL_M]
        if not far:
            return None
        k = min(far, key=lambda j: walls[j])
        chosen = [k, *sorted((j for j in ((k + 1) % 4, (k + 3) % 4) if j in far), key=lambda j: walls[j])[:1]]
        self._checked |= set(chosen)
        shift = np.zeros(2)
        for j in chosen:
            shift += (min(float(walls[j]), SONAR_MAX_RANGE) - NEAR_SCAN_M) * _frame_unit(j)
        return self.heading.position + shift

    def _opening(self, sonar: FloatArray) -> float | None:
        ops = openings(sonar, OPENING_DEPTH_M)
        if self.target == "ahead":
            ops = [o for o in ops if abs(o.heading) < math.radians(100.0)]
            ops.sort(key=lambda o: abs(o.heading))
        return ops[0].heading if ops else None

    def advance(self, sonar: FloatArray, seen: FloatArray, bumpers: FloatArray) -> FloatArray:
        if self.phase == "scan":
            psi = self.heading.measure()
            if self._scan_start is None:
                self._scan_start = psi
                self._scan_origin = self.heading.position.copy()
            self._scan.add(sonar, psi)
            if psi - self._scan_start < 2 * math.pi + SCAN_EXTRA_RAD:
                return _rotate(1.0, sonar, bumpers)
            walls = self._scan.walls()
            if self._last_scan is not None:
                # a wall this scan did not see where the last one did (near a door, most beams toward
                # its wall look through it): where the last scan put it, moved by the commands
                last_walls, last_origin = self._last_scan
                moved = np.array([(self._scan_origin - last_origin) @ _frame_unit(k) for k in range(4)])
                walls = np.where(np.isfinite(walls), walls, last_walls - moved)
            self._last_scan = (walls, self._scan_origin.copy())
            door = self._scan.door(walls)
            hallway = _in_hallway(walls)
            # a door near the robot shows through dozens of beams: a few there are dropouts or echoes
            plausible = door is not None and door.readings >= FAINT_SHARE * self._scan.door_readings(door.distance)
            faint = door is not None and (door.readings < SCAN_MIN_READINGS or not plausible)
            if (not hallway and faint and plausible and not self._rescanned and door is not None
                    and door.distance > CONFIRM_FROM_M + ARRIVED_M):
                # a door seen by a few beams only, as a narrow one far off is: scanned for again from nearer
                bearing = np.array([math.cos(door.bearing), math.sin(door.bearing)])
                self._closer = self.heading.position + (door.distance - CONFIRM_FROM_M) * bearing
                self._go("closer")
            elif not hallway and (door is None or faint) and np.isfinite(walls).sum() >= 3:
                # a room's walls (the fourth may lie beyond the sonar's range) and no door seen through
                # them: scanned again nearer the far walls, then along the walls until one shows
                self._checked |= {k for k in range(4) if walls[k] <= NEAR_WALL_M}
                nearer = self._nearer_scan_point(walls)
                if nearer is not None:
                    self._closer, self._touring = nearer, True
                    self._go("closer")
                else:
                    self._search = _WallSearch(self.heading, walls, self._scan_origin)
                    self._go("search")
            elif hallway or door is None or faint:
                # in a hallway a scan would take a door of the rooms along it for the way out
                self._go("align")
            else:
                self._door = door
                self._face = _FrameTurn(0.0, target=door.bearing)
                self._go("face")
        if self.phase == "search":
            assert self._search is not None
            vec, found = self._search(sonar, seen, bumpers)
            if found is None:
                return vec
            self._pass = _PassOut(self.heading, found)
            self._go("pass")
        if self.phase == "closer":
            assert self._closer is not None
            toward = _drive_to(self.heading, self._closer, sonar, bumpers)
            if toward is not None and self.ticks < self._limits["closer"]:
                return toward  # (a point not reached in time, a box or a wall in the way: scanned from here)
            self._scan, self._scan_start = DoorScan(), None
            self._rescanned = self._rescanned or not self._touring  # (a faint door's one closer look)
            self._touring = False
            self._go("scan")
            return _rotate(1.0, sonar, bumpers)
        if self.phase == "face":
            assert self._face is not None
            vec, done = self._face(self.heading, sonar, bumpers)
            if not done:
                return vec
            assert self._door is not None
            self._pass = _PassOut(self.heading, self._door)
            self._go("pass")
        if self.phase == "align":
            heading = self._opening(seen)
            if heading is not None and abs(heading) <= ALIGN_TOL_RAD:
                self._go("pass")
            else:
                if heading is not None and self.direction == 0.0:
                    # the way round is chosen once, toward the first target: a target seen now on
                    # one side and now on the other (two look-alike openings) does not stall the turn
                    self.direction = 1.0 if heading > 0 else -1.0
                if heading is None and self.ticks > SEARCH_TICKS and self.ticks % 2:
                    # a whole turn and no opening: a door far off shows through one beam at a time,
                    # for less than a tick of a turn at full rate; search again at half the rate
                    return _sum(_AVOID_ONLY, sonar, bumpers)
                return _rotate(self.direction or 1.0, sonar, bumpers)
        vec, done = self._pass(sonar, seen, bumpers, self.heading.position)
        if isinstance(self._pass, _PassOut) and self._pass.blocked:
            # a wall where the door should be: scan the room again from here
            self._blocked_passes += 1
            if self._blocked_passes > MAX_WALLED:
                self.status = Status.FAILED
                return vec
            self._scan, self._scan_start = DoorScan(), None
            self._pass = _Pass(out_to_hallway=True)
            self._go("scan")
            return _rotate(1.0, sonar, bumpers)
        if done:
            self.status = Status.DONE
        return vec


class TurnOntoHallway(ManoeuvreRun):
    """Turn by a right angle toward ``side`` from the frame direction nearest the robot's heading
    (:class:`_FrameTurn`): out of a door, onto the hallway's axis; holds by following the hallway."""

    LIMITS = {"turn": 80}  # ticks per phase

    def __init__(self, side: str = "left") -> None:
        super().__init__(dict(self.LIMITS))
        self.direction = 1.0 if side == "left" else -1.0
        self._turn = _FrameTurn(self.direction)

    def advance(self, sonar: FloatArray, seen: FloatArray, bumpers: FloatArray) -> FloatArray:
        vec, done = self._turn(self.heading, sonar, bumpers)
        if done:
            self.status = Status.DONE
            return self.hold(sonar, bumpers)
        return vec

    def hold(self, sonar: FloatArray, bumpers: FloatArray) -> FloatArray:
        return _sum(_FOLLOW, sonar, bumpers)


class _LevelWith:
    """Follow the hallway until an opening on ``side`` is level with the robot: both side sonars of
    that side read :data:`OPENING_DEPTH_M` beyond the wall, whose distance is tracked while it is
    seen (at once when it reads nearer, slowly when a little farther)."""

    def __init__(self, side: str) -> None:
        self.side = side
        self.wall: float | None = None  # the distance at which this side's wall is seen
        self.level = 0  # ticks in a row the opening has been level

    def __call__(self, seen: FloatArray) -> bool:
        near = side_range(seen, self.side)
        if self.wall is None:
            # across the axis, from the diagonal sonars too: a run started level with the opening
            # (chosen an event late) must not take the opening's depth for the wall
            self.wall = side_wall(seen, self.side)
        if side_open(seen, self.side, self.wall, OPENING_DEPTH_M):
            self.level += 1
        else:
            self.level = 0
            if near < self.wall:  # nearer: the wall (the robot drifted toward it, or started in an opening)
                self.wall = near
            elif near < self.wall + WALL_TRACK_M:  # a little farther: drifting away, track it slowly
                self.wall = 0.8 * self.wall + 0.2 * near
            # farther still is not taken for the wall: an opening read through a wide beam grows
            # gradually as the robot comes level with it (a T's mouth seen obliquely)
        return self.level >= 2  # two ticks in a row, so that one dropout does not open a wall


class TakeSideDoor(ManoeuvreRun):
    """Follow the hallway until an opening on ``side`` is level, turn by a right angle to face it
    (:class:`_FrameTurn`), pass it."""

    def __init__(self, side: str = "right") -> None:
        super().__init__({"follow": FOLLOW_TICKS, "turn": 60, "pass": 120})
        self.side = side
        self.direction = 1.0 if side == "left" else -1.0
        self._level = _LevelWith(side)
        self._turn = _FrameTurn(self.direction)
        self._pass = _Pass(out_to_hallway=False)

    def advance(self, sonar: FloatArray, seen: FloatArray, bumpers: FloatArray) -> FloatArray:
        if self.phase == "follow":
            psi = self.heading.measure()  # keep the heading on the hallway's axis while following
            if self.ticks == 1:
                self._turn.base_on(psi)
            if not self._level(seen):
                return _sum(_FOLLOW, sonar, bumpers)
            self._go("turn")
        if self.phase == "turn":
            vec, done = self._turn(self.heading, sonar, bumpers)
            if not done:
                return vec
            self._go("pass")
        vec, done = self._pass(sonar, seen, bumpers, self.heading.position)
        if done:
            self.status = Status.DONE
        return vec


class TakeSideHallway(TurnOntoHallway):
    """Follow the hallway until an opening on ``side`` is level with no wall across the axis within
    :data:`END_AHEAD_M` + :data:`OPENING_DEPTH_M` ahead (:meth:`HeadingTracker.wall_across`, read by
    both forward sonars), or
    until the far wall of a hallway crossing the end of this one is near with ``side`` open; then
    turn by a right angle from the axis followed (:class:`_FrameTurn`: not from the heading the turn
    starts at, as a follow may curve into an opening first)."""

    LIMITS = {"follow": FOLLOW_TICKS, "turn": 80}

    def __init__(self, side: str = "left") -> None:
        super().__init__(side)
        self.side = side
        self._level = _LevelWith(side)
        self._axis = 0.0

    def advance(self, sonar: FloatArray, seen: FloatArray, bumpers: FloatArray) -> FloatArray:
        if self.phase == "follow":
            psi = self.heading.measure()
            if self.ticks == 1:
                self._turn.base_on(psi)
                self._axis = HeadingTracker.snapped(psi)
            ahead = front_range(seen)
            across = self.heading.wall_across(self._axis)
            if across is not None and max(float(seen[i]) for i in FRONT) > across + ACROSS_BOTH_M:
                # one forward sonar only: the far corner of the opening itself, seen as the follow
                # curves toward it, not a wall across the hallway
                across = None
            level = self._level(seen) and (across is None or across >= END_AHEAD_M + OPENING_DEPTH_M)
            end = ahead < END_AHEAD_M and side_range(seen, self.side) >= ahead + OPENING_DEPTH_M / 2
            if not (level or end):
                return _sum(_FOLLOW, sonar, bumpers)
            self._go("turn")
        return super().advance(sonar, seen, bumpers)


@dataclass(frozen=True)
class Manoeuvre(Behavior):
    """A named manoeuvre of one registered ``kind`` with its parameters; :meth:`start` runs it.

    It stands where a behavior stands (a behavior library entry, an id in the memory). Its
    ``schemata`` are what a plain behavior of the same name runs (the hold of
    :meth:`ManoeuvreRun.hold` is of that kind); its :attr:`spec` names the kind and parameters, so
    two manoeuvres are equal when those are, and never equal to a plain schema set.
    """

    kind: str = "ThroughDoor"
    params: tuple[tuple[str, str], ...] = ()
    factory: Callable[..., ManoeuvreRun] = field(compare=False, repr=False, default=ThroughDoor)

    @property
    def spec(self) -> str:
        """Canonical JSON of the manoeuvre: ``[["manoeuvre", kind, {param: value}]]``."""
        return json.dumps([["manoeuvre", self.kind, dict(self.params)]], sort_keys=True)

    def start(self, recent: Sequence[FloatArray] = ()) -> ManoeuvreRun:
        """A fresh run of the manoeuvre, in its first phase; ``recent``: the sonar readings of the
        ticks just before it, oldest first (:meth:`ManoeuvreRun.prime`)."""
        run = self.factory(**dict(self.params))
        run.prime(recent)
        return run


class ManoeuvreRegistry(Registry[Callable[..., ManoeuvreRun]]):
    """Manoeuvre kinds by name; duplicates and unknown names are a SchemaError."""

    kind = "manoeuvre"
    duplicate_error = SchemaError
    unknown_error = SchemaError


MANOEUVRES = ManoeuvreRegistry()
MANOEUVRES._add("ThroughDoor", ThroughDoor)
MANOEUVRES._add("TurnOntoHallway", TurnOntoHallway)
MANOEUVRES._add("TakeSideDoor", TakeSideDoor)
MANOEUVRES._add("TakeSideHallway", TakeSideHallway)

_CHOICES = {"target": ("deepest", "ahead"), "side": ("left", "right")}


def make_manoeuvre(name: str, kind: str, **params: str) -> Manoeuvre:
    """A manoeuvre of a registered ``kind``; unknown kinds or parameter values are a SchemaError."""
    factory = MANOEUVRES[kind]
    for key, value in params.items():
        if key not in _CHOICES or value not in _CHOICES[key]:
            raise SchemaError(f"manoeuvre '{name}': parameter '{key}' = {value!r} is not one of {_CHOICES.get(key)}")
    try:
        run = factory(**params)
    except TypeError as exc:
        raise SchemaError(f"manoeuvre '{name}' ({kind}): {exc}") from None
    hold = _PASS if isinstance(run, ThroughDoor | TakeSideDoor) else _FOLLOW
    return Manoeuvre(name, hold, kind=kind, params=tuple(sorted(params.items())), factory=factory)
