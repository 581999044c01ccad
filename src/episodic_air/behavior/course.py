"""Keeping a course without odometry: a plain behavior that follows a hallway never turns round.

The schemata of ``follow_hallway`` have no direction of travel: a box in the hallway turns the robot
away from it, the wall beyond turns it further, and which way round it turns there is left to the
sonar noise; half the time it follows the hallway back the way it came. :class:`CourseKeeper` adds
up the turns the behavior has commanded since it began (its own commands, an efference copy: no
odometry, no pose) and, once they reach :data:`TURN_BACK_LIMIT_RAD` one way, turns the robot back in
place until they are within :data:`TURN_BACK_TO_RAD` of where it began. A third time the way on is
blocked (a dead end, or the behavior run where it has no course to keep, e.g. in a room), and the
turn round is let be.
"""

from __future__ import annotations

import math

from episodic_air.robot import CONTROL_DT

__all__ = ["MAX_TURN_BACKS", "TURN_BACK_LIMIT_RAD", "TURN_BACK_TO_RAD", "CourseKeeper"]

TURN_BACK_LIMIT_RAD = math.radians(100.0)
"""The commanded turns one way that start a turn back (a right angle and some: a bend in the hallway
is taken, a U-turn is not)."""
TURN_BACK_TO_RAD = math.radians(30.0)
"""...which ends within this of where the behavior began."""
MAX_TURN_BACKS = 2
"""Turn-backs in one run of the behavior; at the next limit the way on is taken to be blocked."""


class CourseKeeper:
    """The course of one run of a behavior (see the module doc); :meth:`reset` when a new run begins."""

    def __init__(self, max_omega: float) -> None:
        self.max_omega = max_omega
        self.reset()

    def reset(self) -> None:
        """A new run: no turns yet."""
        self.swing = 0.0  # the turns commanded since the run began (rad, + left)
        self.turning_back = False
        self.turn_backs = 0

    def steer(self, v: float, omega: float) -> tuple[float, float]:
        """The wheel command (v, omega) of the behavior, kept to its course."""
        if self.turn_backs <= MAX_TURN_BACKS:
            if not self.turning_back and abs(self.swing) >= TURN_BACK_LIMIT_RAD:
                self.turn_backs += 1
                self.turning_back = self.turn_backs <= MAX_TURN_BACKS  # past that: blocked, let it turn
            elif self.turning_back and abs(self.swing) <= TURN_BACK_TO_RAD:
                self.turning_back = False
        if self.turning_back:
            v, omega = 0.0, -math.copysign(self.max_omega, self.swing)
        self.swing += omega * CONTROL_DT
        return v, omega
