"""What every controller of the robot is, and what it learns from: the shared contract.

A *controller* chooses, at each 10 Hz control tick, which behavior of the behavior library runs
(a behavior id, as the episodic memory numbers the behaviors). AIR is one; the peers of
``episodic-air evaluate`` (PFoE, behaviour cloning, replay, the wanderer) are others. The loop that
runs a leg (``episodes.run_leg``) owns the world and the task: it senses, asks the controller,
drives the motor schemata and tells the controller when the leg ends. A controller never sees
ground truth.

A :class:`Demonstration` is what a taught run leaves for a learner that works tick by tick: the
readings the controller side saw (after the sensor check) and the behavior the operator chose, at
every tick. AIR learns from the same record: :meth:`episodic_air.agent.AIRAgent.remember` feeds it
to the episodic subsystem, tick by tick, as if the run were happening (so that every AIR
configuration can build its own memory from one recorded run).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from episodic_air.behavior.status import Status

__all__ = ["Controller", "Demonstration"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Demonstration:
    """One taught run toward ``goal``, tick by tick (10 Hz)."""

    goal: str
    """The goal's name (e.g. ``"room2"``)."""
    observations: FloatArray
    """``(T, m)``: the readings seen at each tick, after the sensor check."""
    behaviors: NDArray[np.int32]
    """``(T,)``: the behavior id chosen at each tick (and executed during it)."""
    reached: bool = True
    """Whether the demonstration arrived at its goal. If so, its last row is the arrival tick: the
    readings on arrival and the operator's choice there (never executed: the run ends)."""
    switched: NDArray[np.bool_] | None = None
    """``(T,)``: whether the operator switched behaviors at this tick (``None``: never)."""

    def __post_init__(self) -> None:
        obs = np.asarray(self.observations, dtype=np.float64)
        beh = np.asarray(self.behaviors, dtype=np.int32)
        sw = np.zeros(beh.shape, dtype=bool) if self.switched is None else np.asarray(self.switched, dtype=bool)
        if obs.ndim != 2 or beh.shape != (obs.shape[0],) or sw.shape != beh.shape:
            raise ValueError(f"Demonstration '{self.goal}': expected (T, m) readings, (T,) behaviors and (T,) "
                             f"switches, got {obs.shape}, {beh.shape} and {sw.shape}")
        object.__setattr__(self, "observations", obs)
        object.__setattr__(self, "behaviors", beh)
        object.__setattr__(self, "switched", sw)

    @property
    def executed(self) -> tuple[FloatArray, NDArray[np.int32]]:
        """The (readings, behavior) pairs of the ticks that were driven (the arrival row dropped)."""
        n = self.behaviors.shape[0] - (1 if self.reached else 0)
        return self.observations[:n], self.behaviors[:n]


class Controller(Protocol):
    """Chooses the behavior of each tick from the readings alone."""

    def begin(self, goal: str) -> None:
        """A new leg toward ``goal`` starts (for AIR: the drive of Eq 21 moves to it)."""

    def act(self, observation: FloatArray, status: Status = Status.RUNNING) -> int:
        """The behavior id to run during this tick, given this tick's readings and ``status``, the
        reactive layer's report on the behavior that ran up to them (a manoeuvre done or failed;
        :class:`~episodic_air.behavior.status.Status`). A controller may ignore it: choosing the
        same behavior again keeps a manoeuvre going, or holds it once done."""

    def end(self, reached: bool, observation: FloatArray | None = None) -> None:
        """The leg ended: its goal was reached (``observation``: the readings on arrival) or the time ran out."""
