"""What the reactive layer reports of the behavior it runs: running, done or failed.

A manoeuvre (:mod:`episodic_air.behavior.manoeuvres`) ends on its own perceptual trigger (what the
sonars see, never the pose): it reports :attr:`Status.DONE` when its trigger fires and
:attr:`Status.FAILED` when it gives up. A plain behavior (a set of motor schemata with no trigger,
e.g. ``follow_hallway``) is always :attr:`Status.RUNNING`: the episodic layer decides when it ends.
"""

from __future__ import annotations

import enum

__all__ = ["Status"]


class Status(enum.Enum):
    """The report of the behavior that ran up to a reading."""

    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"
