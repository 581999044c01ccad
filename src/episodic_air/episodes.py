"""Running one leg: the loop shared by AIR, the demonstrator and every peer.

:func:`run_leg` steps the leg's world (:class:`~episodic_air.leg_world.LegWorld`: the simulation
under the :class:`~episodic_air.task.Task`, the world the Gymnasium environment steps too): at each
10 Hz tick it checks the 32 readings (:func:`~episodic_air.validation.validate_pioneer_observation`),
passes them through the behavior subsystem's sensor check (its output feeds both layers), asks the
world whether the robot has arrived (ground truth, the environment's alone), asks the controller for
the behavior of the tick, and drives the motor schemata. The controller is told when the leg ends,
with the readings on arrival. Every controller is run by this one loop, so "arrived", the time limit
and the tick order are the same for all of them.

:func:`drive_legs` runs a plan of legs in one world, each leg from where the last one ended: a
single drive is a plan of one leg, an errand one of several.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from episodic_air.behavior.subsystem import Behavior, BehaviorSubsystem
from episodic_air.controller import Controller, Demonstration
from episodic_air.leg_world import LegWorld, Simulation
from episodic_air.routes import Route
from episodic_air.task import DEFAULT_TIME_LIMIT_S, Task
from episodic_air.validation import validate_pioneer_observation
from episodic_air.world.maps import OfficeMap
from episodic_air.world.simulation import Pose

__all__ = ["LegLog", "RunRecord", "drive_legs", "run_leg"]

FloatArray = NDArray[np.float64]


@dataclass
class LegLog:
    """What a controller with a memory reports of its leg (AIR: its events and their cost).

    A leg's :class:`RunRecord` holds it as ``rec.log``; a controller without a memory gets one with
    the behaviors it chose and nothing else."""

    events: int = 0
    """Events recorded in the leg's episode (sampled ones and the arrival)."""
    event_ticks: list[int] = field(default_factory=list)
    """Tick of each sampled event."""
    matching_s: list[float] = field(default_factory=list)
    """Seconds spent in event matching at each matching cycle."""
    decisions: list[tuple[int, Any]] = field(default_factory=list)
    """(tick, :class:`~episodic_air.episodic.subsystem.Decision`) of each step that sampled an event
    or closed the episode, in order."""
    beliefs: list[dict[int, FloatArray]] = field(default_factory=list)
    """Per decision: recalled episode id -> its belief over its events (empty without matching)."""
    executed: list[int] = field(default_factory=list)
    """The behavior handed to each episodic step (for AIR: the one that ran up to the reading); without
    a memory, the behavior chosen at each reading."""
    episode_id: int | None = None
    """The episode the leg was stored as, if any."""
    relocalisations: int | None = None
    """Global re-localisations of the belief during the leg (``recovery``: an unknown start, a lost
    belief); None for a controller without a memory."""


@dataclass
class RunRecord:
    """What happened in one leg (ground truth for evaluation, rendering and logs only)."""

    success: bool
    time_s: float
    path_length_m: float
    collisions: int
    log: LegLog = field(default_factory=LegLog)
    """The controller's own account of the leg (see :class:`LegLog`)."""
    poses: list[tuple[float, float, float]] = field(default_factory=list)
    """Pose after each tick."""
    behaviors: list[int] = field(default_factory=list)
    """Behavior id executed during each tick."""
    observations: list[FloatArray] = field(default_factory=list)
    """Raw readings after each tick (``observations[i]`` is read after ``behaviors[i]`` ran)."""
    commands: list[tuple[float, float]] = field(default_factory=list)
    """(v, omega) sent at each tick."""
    act_s: list[float] = field(default_factory=list)
    """Wall time of the controller's ``act`` at each tick (s)."""
    start_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    readings: list[FloatArray] = field(default_factory=list)
    """Raw readings of every tick, the arrival tick included (what a robot's log holds)."""
    demonstration: Demonstration | None = None
    """The tick-by-tick record of a taught run (demonstrations only)."""

    @property
    def event_poses(self) -> list[tuple[float, float]]:
        """Where each sampled event of the log was recorded (x, y)."""
        return [self.pose_at_reading(k)[:2] for k in self.log.event_ticks]

    def pose_at_reading(self, step: int) -> tuple[float, float, float]:
        """Ground truth when reading ``step`` was taken: the start pose, then the pose after each tick
        (a step past the last tick, the arrival reading, is where the leg ended)."""
        if step <= 0 or not self.poses:
            return self.start_pose
        return self.poses[min(step, len(self.poses)) - 1]


def run_leg(
    sim: Simulation,
    task: Task,
    controller: Controller,
    behavior: BehaviorSubsystem,
    behaviors: Mapping[int, Behavior],
) -> RunRecord:
    """Run ``controller`` on ``task`` in ``sim`` until it arrives or the time limit; see the module doc.

    ``task.start`` set: the robot is put there (a fresh run, the sensor check reset). ``task.start``
    ``None``: the leg continues from where the robot stands (an errand's next leg); distance,
    time and collisions are counted from there. A controller with a memory exposes its
    :class:`LegLog` as ``controller.log`` (AIR: its events, matching times, decisions); the record
    holds it as ``rec.log``.
    """
    world = LegWorld(sim, task)
    obs = validate_pioneer_observation(world.start())
    if task.start is not None:
        behavior.reset()
    else:
        behavior.begin_leg()  # a manoeuvre of the last leg neither goes on nor reports into this one
    rec = RunRecord(False, 0.0, 0.0, 0, start_pose=world.start_truth.pose)
    controller.begin(task.goal_name)
    while not world.out_of_time:
        seen = behavior.sense(obs)  # stuck bumpers and dead sonars masked, for both layers
        rec.readings.append(obs)
        if world.arrived:
            controller.end(True, seen)
            rec.success = True
            break
        t_act = time.perf_counter()
        b = controller.act(seen, behavior.status)
        rec.act_s.append(time.perf_counter() - t_act)
        v, w = behavior.drive(behaviors[b], seen)
        obs = validate_pioneer_observation(world.step(v, w))  # a broken sensor stream stops here, named
        rec.poses.append(world.truth.pose)
        rec.behaviors.append(b)
        rec.observations.append(obs)
        rec.commands.append((v, w))
    else:
        controller.end(False, None)
    rec.time_s, rec.path_length_m, rec.collisions = world.since_start()
    log = getattr(controller, "log", None)
    if isinstance(log, LegLog):
        rec.log = log
    else:  # no episodic steps: the behavior chosen at each reading (the arrival's: the last one driven)
        rec.log = LegLog(executed=list(rec.behaviors) + rec.behaviors[-1:] * (len(rec.readings) - len(rec.behaviors)))
    return rec


def drive_legs(
    sim: Simulation,
    office: OfficeMap,
    legs: Sequence[Route],
    controller: Controller,
    behaviors: Mapping[int, Behavior],
    start: Pose,
    noise_seeds: Sequence[int | None],
    *,
    first_leg: int = 0,
    time_limit_s: float = DEFAULT_TIME_LIMIT_S,
    before_leg: Callable[[int, Route], None] | None = None,
    after_leg: Callable[[int, Route, RunRecord], None] | None = None,
) -> list[RunRecord]:
    """Drive ``legs[first_leg:]`` one after the other in ``sim``, each with :func:`run_leg`.

    Leg ``i`` starts at ``start`` (the first) or where the previous leg ended. ``noise_seeds[i]`` set:
    the simulation's noise stream restarts from it at the leg's start (an errand's legs, so that a
    resumed errand drives as an uninterrupted one); ``None``: the stream goes on. ``before_leg`` runs
    first (the errands command teaches there), ``after_leg`` after (it commits its summary there).
    """
    behavior = BehaviorSubsystem()
    pose = start
    out = []
    for i in range(first_leg, len(legs)):
        leg = legs[i]
        if before_leg is not None:
            before_leg(i, leg)
        if noise_seeds[i] is not None:
            sim.reset(pose, seed=noise_seeds[i])
        task = Task(office, leg.goal_room, pose, leg.start_room, time_limit_s, leg.goal_depth)
        rec = run_leg(sim, task, controller, behavior, behaviors)
        out.append(rec)
        pose = sim.truth.pose
        if after_leg is not None:
            after_leg(i, leg, rec)
    return out
