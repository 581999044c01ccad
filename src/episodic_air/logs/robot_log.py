"""A robot log as AIR reads it: readings and a behavior label at each tick, and where episodes end.

Both readers (:mod:`~episodic_air.logs.bag_reader`, :mod:`~episodic_air.logs.csv_log`) produce a
:class:`RobotLog`; :mod:`~episodic_air.logs.importer` turns one into episodes and
:mod:`~episodic_air.logs.replay` feeds one through AIR.

Conventions (``convention``), i.e. what the label of tick t means:

* ``demonstration`` (the default, a teleoperated robot): the behavior the operator runs *from*
  reading t on. Recording hands label t to the episodic step of tick t and forces an event where
  the label changes (the operator's switch), as ``AIRAgent.demonstrate`` does.
* ``air``: the behavior AIR selected at tick t. Its own steps were handed the label of tick t-1
  (``initial_label`` at t = 0) and no event was forced, as ``AIRAgent.drive`` does.

``ends`` maps a tick to whether the goal was reached there (a goal-reached marker). Without one,
the end of the log ends the episode, as reached (``end_reached``) unless told otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

__all__ = ["RobotLog", "Segment"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Segment:
    """Ticks ``start..stop`` (inclusive) of one episode; ``reached``: it ended at its goal."""

    start: int
    stop: int
    reached: bool


@dataclass(frozen=True)
class RobotLog:
    """Readings ``(T, m)``, a label per tick, episode ends, and what the log says of its sensors."""

    source: str
    readings: FloatArray
    labels: list[str]
    ends: dict[int, bool] = field(default_factory=dict)
    sensor_max: tuple[float, ...] | None = None
    sampling_sensors: tuple[int, ...] | None = None
    bumpers: tuple[int, ...] = ()
    """The readings that are bumpers (0/1), by index: a bag's bumper topic, a CSV's ``bumper_readings``."""
    convention: Literal["demonstration", "air"] = "demonstration"
    initial_label: str | None = None
    goal_name: str | None = None
    goal_vector: FloatArray | None = None
    rows: tuple[int, ...] | None = None  # the file row of each tick (CSV), for error messages
    label_topic: str | None = None  # the bag topic of the labels, for error messages

    def where(self, tick: int) -> str:
        """How an error names a tick: its CSV row, its message on the bag's label topic, or its index."""
        if self.rows is not None:
            return f"row {self.rows[tick]}"
        if self.label_topic is not None:
            return f"topic {self.label_topic}, message {tick}"
        return f"tick {tick}"

    @property
    def m(self) -> int:
        return int(self.readings.shape[1])

    def __len__(self) -> int:
        return int(self.readings.shape[0])

    def segments(self, end_reached: bool = True) -> list[Segment]:
        """The episodes of the log: each marker ends one; ticks after the last marker form another."""
        out: list[Segment] = []
        start = 0
        for tick in sorted(self.ends):
            out.append(Segment(start, tick, self.ends[tick]))
            start = tick + 1
        if start < len(self):
            out.append(Segment(start, len(self) - 1, end_reached))
        return out
