"""The behavior subsystem (the reactive layer of Figure 4): the behavior library and its execution.

A behavior b is a set of instantiated motor schemata (Eq 4, :class:`~episodic_air.behavior.behavior.Behavior`)
or a manoeuvre that ends on its own perceptual trigger (:mod:`episodic_air.behavior.manoeuvres`).
Executing one sums the gained vectors of its schemata (Arkin's vector summation) and turns the sum
into wheel commands:

    theta = atan2(V_y, V_x),  omega = k_omega * theta,  v = v_max * min(|V|, 1) * max(cos theta, 0)

so a vector to the side turns the robot in place and a vector ahead drives it straight.

A plain behavior that ``keeps_course`` (``follow_hallway``) never turns the robot round
(:mod:`episodic_air.behavior.course`).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from episodic_air.behavior.behavior import Behavior
from episodic_air.behavior.course import CourseKeeper
from episodic_air.behavior.heading import HeadingTracker
from episodic_air.behavior.manoeuvres import SMOOTHING_TICKS, Manoeuvre, ManoeuvreRun, make_manoeuvre
from episodic_air.behavior.schemata import SchemaError
from episodic_air.behavior.sensor_check import SensorCheck
from episodic_air.behavior.status import EndWatch, Status
from episodic_air.registry import Registry
from episodic_air.robot import MAX_OMEGA, MAX_V, N_SONARS

__all__ = ["Behavior", "BehaviorLibrary", "BehaviorSubsystem", "default_library", "manoeuvre_ends"]

FloatArray = NDArray[np.float64]


class BehaviorLibrary(Registry[Behavior]):
    """The behaviors a demonstrator or AIR can instantiate, by name; duplicates raise."""

    kind = "behavior"
    duplicate_error = SchemaError
    unknown_error = SchemaError

    def __init__(self, behaviors: Iterable[Behavior] = ()) -> None:
        super().__init__()
        for b in behaviors:
            self.register(b)

    def register(self, behavior: Behavior) -> Behavior:
        return self._add(behavior.name, behavior)


def default_library() -> BehaviorLibrary:
    """The behaviors of the office routes: two plain schema sets and nine manoeuvres.

    ``wander`` and ``follow_hallway`` are plain (Section IV.C's schemata: the episodic layer ends
    them); ``exit_room`` (face the deepest opening, pass it), ``enter_room`` (face the opening
    ahead, pass it), ``turn_left`` / ``turn_right`` (onto the hallway) and ``take_door_left`` /
    ``take_door_right`` (follow to the side door, turn in, pass it) and ``take_hallway_left`` /
    ``take_hallway_right`` (follow to the side hallway of a junction, turn onto it) end on their own
    triggers.
    """
    avoid = ["AvoidObstacle", {"gain": 1.0, "influence": 0.6, "safety": 0.3}]
    center = ["AvoidObstacle", {"gain": 0.3, "influence": 2.0, "safety": 0.3, "sector": "diagonal"}]
    swirl = ["SwirlObstacle", {"gain": 0.6}]
    fwd = ["MoveForward", {"gain": 1.0}]
    beside = ["AvoidObstacle", {"gain": 1.0, "influence": 0.6, "safety": 0.3, "beside": "lateral"}]
    plain: dict[str, list[list[Any]]] = {"wander": [fwd, avoid, swirl], "follow_hallway": [fwd, beside, center]}
    behaviors: list[Behavior] = [Behavior.from_spec(name, s, keeps_course=name == "follow_hallway")
                                 for name, s in plain.items()]
    behaviors += [
        make_manoeuvre("exit_room", "ThroughDoor", target="deepest"),
        make_manoeuvre("turn_right", "TurnOntoHallway", side="right"),
        make_manoeuvre("turn_left", "TurnOntoHallway", side="left"),
        make_manoeuvre("take_door_right", "TakeSideDoor", side="right"),
        make_manoeuvre("take_door_left", "TakeSideDoor", side="left"),
        make_manoeuvre("enter_room", "ThroughDoor", target="ahead"),
        make_manoeuvre("take_hallway_right", "TakeSideHallway", side="right"),
        make_manoeuvre("take_hallway_left", "TakeSideHallway", side="left"),
    ]
    return BehaviorLibrary(behaviors)


class BehaviorSubsystem:
    """Executes one behavior: readings in, (v, omega) out.

    Its state is a :class:`~episodic_air.behavior.sensor_check.SensorCheck` (stuck bumpers, dead
    sonars), the last two sonar readings driven (a new manoeuvre's triggers start from them,
    :meth:`~episodic_air.behavior.manoeuvres.ManoeuvreRun.prime`) and the run of the manoeuvre
    being driven, if any; call :meth:`reset` at the start of each run. A manoeuvre starts when it
    is driven after another behavior and goes on while it is driven again (one that has failed
    starts afresh: the controller chose to try it again);
    :attr:`status` is its report after the last :meth:`drive`. :meth:`command` checks the
    readings and drives; the agent calls :meth:`sense` once per tick instead, so that the episodic
    layer sees the same cleaned readings, and then :meth:`drive`.
    """

    def __init__(
        self, k_omega: float = 0.8, max_v: float = MAX_V, max_omega: float = MAX_OMEGA,
        check: SensorCheck | None = None,
    ) -> None:
        self.k_omega = k_omega
        self.max_v = max_v
        self.max_omega = max_omega
        self.check = check or SensorCheck()
        self.status = Status.RUNNING
        """The report on the behavior driven last (:meth:`drive`), for the controller's next choice."""
        self._running: tuple[str, ManoeuvreRun] | None = None  # (spec, run) of the manoeuvre under way
        self._recent_sonar: deque[FloatArray] = deque(maxlen=SMOOTHING_TICKS - 1)  # for a new run's triggers
        self._plain: Behavior | None = None  # the plain behavior under way
        self.course = CourseKeeper(max_omega)  # of the plain behavior under way
        self.heading = HeadingTracker()  # the heading in the building's frame, for the manoeuvres' turns
        self._command = (0.0, 0.0)  # the (v, omega) sent last: the efference copy the heading advances by

    def reset(self) -> None:
        """A new run: forget the sensor history, and any manoeuvre (:meth:`begin_leg`)."""
        self.check.reset()
        self._recent_sonar.clear()
        self.heading.reset()
        self._command = (0.0, 0.0)
        self.begin_leg()

    def begin_leg(self) -> None:
        """A new leg from where the robot stands: no manoeuvre under way, nothing to report (the
        sensor history is kept: the same sensors go on)."""
        self.status = Status.RUNNING
        self._running = None
        self._plain = None

    def sense(self, observation: FloatArray) -> FloatArray:
        """The readings with implausible ones masked (advances the check by one tick)."""
        return self.check(observation)

    def drive(self, behavior: Behavior, observation: FloatArray) -> tuple[float, float]:
        """(v, omega) for ``behavior`` on already-checked readings; :attr:`status` reports on it."""
        sonar, bumpers = observation[:N_SONARS], observation[N_SONARS : 2 * N_SONARS]
        self.heading.advance(sonar, *self._command)
        if isinstance(behavior, Manoeuvre):
            command = self._drive_manoeuvre(behavior, sonar, bumpers)
        else:
            self._running, self.status = None, Status.RUNNING
            if behavior != self._plain:  # its fields, not its JSON spec: this runs every tick
                self._plain = behavior
                self.course.reset()
            v, omega = self.blend(behavior.vector(sonar, bumpers))
            command = self.course.steer(v, omega) if behavior.keeps_course else (v, omega)
        self._recent_sonar.append(np.array(sonar, dtype=np.float64))  # every reading driven, whatever ran
        self._command = command
        return command

    def _drive_manoeuvre(self, behavior: Manoeuvre, sonar: FloatArray, bumpers: FloatArray) -> tuple[float, float]:
        self._plain = None
        if self._running is None or self._running[0] != behavior.spec or self._running[1].status is Status.FAILED:
            # a new manoeuvre, or one that failed tried again; its triggers' window starts with the
            # readings just before it
            self._running = (behavior.spec, behavior.start(tuple(self._recent_sonar)))
        vec, self.status = self._running[1].step(sonar, bumpers, self.heading)
        return self.blend(vec)

    def command(self, behavior: Behavior, observation: FloatArray) -> tuple[float, float]:
        """(v, omega) for ``behavior`` on the 32 raw readings (16 sonar, 16 bumpers): sense + drive."""
        return self.drive(behavior, self.sense(observation))

    def blend(self, vec: FloatArray) -> tuple[float, float]:
        """The vector-to-wheels rule of the module docstring."""
        mag = float(np.hypot(vec[0], vec[1]))
        if mag < 1e-9:
            return 0.0, 0.0
        theta = math.atan2(vec[1], vec[0])
        omega = max(-self.max_omega, min(self.max_omega, self.k_omega * theta))
        v = self.max_v * min(mag, 1.0) * max(math.cos(theta), 0.0)
        return v, omega


def manoeuvre_ends(readings: FloatArray, behaviors: list[Behavior | None]) -> list[bool]:
    """Whether, at each tick of a log, the reactive layer reported a manoeuvre ending, as AIR saw it
    live: ``behaviors[t]`` ran from reading t (``None``: a behavior this library cannot run, always
    running). The report at tick t is on the behavior driven at t - 1; a report of done or failed
    counts once, when it follows a running one of the same behavior. The triggers read the sonars
    only, so a log of readings carries them."""
    bs = BehaviorSubsystem()
    out = []
    ends = EndWatch()
    previous: Behavior | None = None
    for t, b in enumerate(behaviors):
        out.append(ends.ended(bs.status))
        if t > 0 and (b.spec if b else None) != (previous.spec if previous else None):
            ends.switched()
        previous = b
        if b is None:
            bs.reset()  # (no readings are driven through it: a manoeuvre after this starts with none)
        else:
            bs.drive(b, np.asarray(readings[t], dtype=np.float64))
    return out
