"""What the reactive layer reports of the behavior it runs: running, done or failed.

A manoeuvre (:mod:`episodic_air.behavior.manoeuvres`) ends on its own perceptual trigger (what the
sonars see, never the pose): it reports :attr:`Status.DONE` when its trigger fires and
:attr:`Status.FAILED` when it gives up. A plain behavior (a set of motor schemata with no trigger,
e.g. ``follow_hallway``) is always :attr:`Status.RUNNING`: the episodic layer decides when it ends.
"""

from __future__ import annotations

import enum

__all__ = ["EndWatch", "Status"]


class Status(enum.Enum):
    """The report of the behavior that ran up to a reading."""

    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"


class EndWatch:
    """Turns the reports of successive ticks into "a manoeuvre has just ended": true on the first
    done or failed report after running ones of the same behavior, false while it holds. The one
    rule of AIR's live loop, of its replay and of the import of its logs."""

    def __init__(self) -> None:
        self._last = Status.RUNNING

    def ended(self, status: Status) -> bool:
        """This tick's report (on the behavior that ran up to it): has it just ended?"""
        out = status is not Status.RUNNING and self._last is Status.RUNNING
        self._last = status
        return out

    def switched(self) -> None:
        """Another behavior was chosen: its reports start afresh."""
        self._last = Status.RUNNING
