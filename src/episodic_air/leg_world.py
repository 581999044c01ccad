"""One leg's world: a simulation under a task, stepped one 10 Hz control tick at a time.

:class:`LegWorld` is the world side of every leg (dm_control's Environment to the
:class:`~episodic_air.task.Task`): :func:`episodic_air.episodes.run_leg` (AIR, the demonstrator,
every peer) and the Gymnasium environment (:class:`episodic_air.envs.office_env.OfficeEnv`) both
step it, so that a Gymnasium user gets the readings, the arrival and the time limit a controller
gets. It starts the leg (the robot put at the task's start, or left where it stands), steps it,
says when the robot has arrived (ground truth, the task's rule) or the leg's ticks are spent, and
counts time, distance and collisions from the leg's start.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from episodic_air.task import Task
from episodic_air.world.simulation import GroundTruth

__all__ = ["LegWorld", "Simulation"]

FloatArray = NDArray[np.float64]


class Simulation(Protocol):
    """What a leg needs of a world: :class:`OfficeSimulation` or a wrapper of it (faults)."""

    def reset(self, pose: Any = ..., seed: int | None = None) -> FloatArray: ...

    def step(self, v: float, omega: float) -> FloatArray: ...

    @property
    def observation(self) -> FloatArray: ...

    @property
    def truth(self) -> GroundTruth: ...


class LegWorld:
    """``sim`` under ``task`` for one leg: :meth:`start` it, then :meth:`step` it tick by tick."""

    def __init__(self, sim: Simulation, task: Task) -> None:
        self.sim = sim
        self.task = task
        self.ticks = 0
        """Control ticks stepped since the leg's start."""
        self.start_truth = sim.truth
        """Ground truth when the leg started."""

    def start(self) -> FloatArray:
        """Begin the leg: ``task.start`` set, the robot is put there at rest; ``None``, the leg goes on
        from where the robot stands. Returns the first readings."""
        obs = self.sim.reset(self.task.start) if self.task.start is not None else self.sim.observation
        self.ticks = 0
        self.start_truth = self.sim.truth
        return obs

    def step(self, v: float, omega: float) -> FloatArray:
        """One control tick with forward speed ``v`` (m/s) and turn rate ``omega`` (rad/s); the readings after it."""
        obs = self.sim.step(v, omega)
        self.ticks += 1
        return obs

    @property
    def truth(self) -> GroundTruth:
        """Ground truth now (never a controller's to read)."""
        return self.sim.truth

    @property
    def arrived(self) -> bool:
        """The task says the robot has arrived."""
        return self.task.arrived(self.sim.truth)

    @property
    def out_of_time(self) -> bool:
        """The leg's ticks (its time limit) are spent."""
        return self.ticks >= self.task.ticks

    def since_start(self) -> tuple[float, float, int]:
        """Simulated seconds, metres driven and collisions since the leg's start."""
        t, t0 = self.sim.truth, self.start_truth
        return t.time - t0.time, t.distance - t0.distance, t.collisions - t0.collisions
