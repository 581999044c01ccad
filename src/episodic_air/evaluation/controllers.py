"""The controllers compared by `episodic-air evaluate`, in a registry.

* ``air``        -- AIR with the default configuration (limited transitions, capped history);
* ``air-paper``  -- AIR with the paper's configuration, as the text reads;
* ``air-full``   -- the default with full transitions and full history;
* ``pfoe`` and its one-change variants, ``bc-gbt``, ``bc-history``, ``bc-knn-memoryless``, ``bc-mlp-1s``
  -- the field's peers (:mod:`episodic_air.peers`): Particle Filter on Episode, behaviour cloning
  (memoryless trees, trees with history, nearest neighbours, an MLP on a 1 s window);
* ``replay``     -- the leg's first demonstration's behaviors played back by clock time (open loop);
* ``wander``     -- the reactive ``wander`` behavior alone, no memory;
* ``switching``  -- the demonstrator's ground-truth switching: a measure of the schemata alone.

Each controller is built for a trial from a :class:`TrialContext`: the trial's demonstrations,
recorded once (:mod:`episodic_air.evaluation.trial`) and shared by every learner, so that all of
them learn from exactly the same runs. An AIR configuration builds its own memory from the
recorded ticks (:meth:`AIRAgent.remember`); a peer trains on the same ticks.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from episodic_air.agent import AIRAgent
from episodic_air.agent_config import behavior_table
from episodic_air.behavior.status import Status
from episodic_air.behavior.subsystem import default_library
from episodic_air.config import AIRConfig, default_config, paper_config
from episodic_air.controller import Controller, Demonstration
from episodic_air.demonstration import Demonstrator
from episodic_air.memory import EpisodicMemory
from episodic_air.peers import PEERS, Sensors, make_peer
from episodic_air.peers.tuning import TUNED
from episodic_air.registry import Registry
from episodic_air.routes import Route
from episodic_air.seeding import Seeds
from episodic_air.world.maps import OfficeMap
from episodic_air.world.pioneer import OBS_DIM
from episodic_air.world.simulation import GroundTruth

__all__ = ["CONTROLLERS", "ControllerRegistry", "TrialContext", "air_builder", "effective_config",
           "register_controller"]


@dataclass
class TrialContext:
    """What a controller of one trial may learn from, and (the switcher only) ground truth."""

    office: OfficeMap
    seeds: Seeds
    lessons: list[list[Demonstration]]
    """The demonstrations taught before each leg, in order (a leg whose route is known: none)."""
    routes: dict[str, Route]
    """The demonstrator's route to each goal of the trial (``room<N>`` -> route)."""
    truth: Callable[[], GroundTruth] = field(default=lambda: GroundTruth(0, 0, 0, None, 0, 0, 0, False))
    """The world's ground truth: for the ground-truth ``switching`` measure only."""
    config: AIRConfig | None = None
    """The ``--config`` given to ``evaluate`` (the ``air`` and ``air-full`` controllers)."""


    @property
    def demonstrations(self) -> list[Demonstration]:
        """Every demonstration of the trial, in teaching order."""
        return [d for lesson in self.lessons for d in lesson]


Builder = Callable[[TrialContext], Controller]


class ControllerRegistry(Registry[Callable[..., Any]]):
    """Controller builders by name (``builder(context) -> Controller``); a second registration raises."""

    kind = "controller"
    duplicate_error = ValueError
    unknown_error = ValueError


CONTROLLERS = ControllerRegistry()


def register_controller(name: str) -> Callable[[Builder], Builder]:
    """Register a controller builder; a second registration of ``name`` raises."""

    def deco(fn: Builder) -> Builder:
        return CONTROLLERS._add(name, fn)

    return deco


# ---------------------------------------------------------------- AIR

_AIR_CONFIGS: dict[str, Callable[[AIRConfig | None], AIRConfig]] = {
    "air": lambda user: user or default_config(),
    "air-paper": lambda user: paper_config(),
    "air-full": lambda user: (user or default_config()).with_(matching__transitions="full",
                                                                 recollection__history="full"),
}


def effective_config(name: str, user: AIRConfig | None = None) -> AIRConfig | None:
    """The configuration controller ``name`` runs with (``None`` for a controller without one)."""
    return _AIR_CONFIGS[name](user) if name in _AIR_CONFIGS else None


class _AIRLearner:
    """AIR taught the trial's lessons: before each leg, that leg's demonstrations are remembered.

    So an errand's legs interleave teaching and AIR's own runs, as the ``errands`` command does;
    AIR's runs are remembered too (the memory grows as the robot works).
    """

    def __init__(self, ctx: TrialContext, config: AIRConfig) -> None:
        self.agent = AIRAgent(EpisodicMemory(OBS_DIM), ctx.office, None, config)
        self.lessons = list(ctx.lessons)

    @property
    def log(self) -> Any:
        return self.agent.log

    def begin(self, goal: str) -> None:
        for d in self.lessons.pop(0) if self.lessons else []:
            self.agent.remember(d)
        self.agent.begin(goal)

    def act(self, observation: Any, status: Status = Status.RUNNING) -> int:
        return self.agent.act(observation, status)

    def end(self, reached: bool, observation: Any = None) -> None:
        self.agent.end(reached, observation)


def _air(name: str) -> Builder:
    return lambda ctx: _AIRLearner(ctx, _AIR_CONFIGS[name](ctx.config))


def air_builder(config: AIRConfig) -> Builder:
    """A builder of AIR with a fixed configuration (an ablation step, a variant under study)."""
    return lambda ctx: _AIRLearner(ctx, config)


for _name in _AIR_CONFIGS:
    register_controller(_name)(_air(_name))


# ---------------------------------------------------------------- controllers without a memory

class _Replay:
    """The first demonstration to the leg's goal, its behaviors played by the clock (open loop)."""

    def __init__(self, ctx: TrialContext) -> None:
        self.played: dict[str, np.ndarray] = {}
        for d in ctx.demonstrations:
            self.played.setdefault(d.goal, d.executed[1])
        self.now: np.ndarray = np.zeros(1, dtype=np.int32)
        self.tick = 0

    def begin(self, goal: str) -> None:
        if goal not in self.played or self.played[goal].size == 0:
            raise ValueError(f"replay: no demonstration to goal '{goal}' to play back")
        self.now, self.tick = self.played[goal], 0

    def act(self, observation: Any, status: Status = Status.RUNNING) -> int:
        b = int(self.now[min(self.tick, self.now.size - 1)])
        self.tick += 1
        return b

    def end(self, reached: bool, observation: Any = None) -> None:
        pass


class _Wander:
    """The ``wander`` behavior, always (reactive, no memory)."""

    def __init__(self, ctx: TrialContext, wander_id: int) -> None:
        self.b = wander_id

    def begin(self, goal: str) -> None:
        pass

    def act(self, observation: Any, status: Status = Status.RUNNING) -> int:
        return self.b

    def end(self, reached: bool, observation: Any = None) -> None:
        pass


class _Switching:
    """The demonstrator's ground-truth switching on the leg's route (the schemata alone)."""

    def __init__(self, ctx: TrialContext, ids: dict[str, int]) -> None:
        self.ctx, self.ids = ctx, ids
        self.dem: Demonstrator | None = None

    def begin(self, goal: str) -> None:
        self.dem = Demonstrator(self.ctx.routes[goal], self.ctx.office)

    def act(self, observation: Any, status: Status = Status.RUNNING) -> int:
        assert self.dem is not None
        return self.ids[self.dem.behavior(self.ctx.truth(), status)[0]]

    def end(self, reached: bool, observation: Any = None) -> None:
        pass


register_controller("replay")(_Replay)
register_controller("wander")(lambda ctx: _Wander(ctx, ids_for(ctx)["wander"]))
register_controller("switching")(lambda ctx: _Switching(ctx, ids_for(ctx)))


def ids_for(ctx: TrialContext) -> dict[str, int]:
    """Behavior name -> id, as the trial's memories number them (:func:`episodic_air.agent_config.behavior_table`)."""
    return behavior_table(EpisodicMemory(OBS_DIM), default_library())[0]


# ---------------------------------------------------------------- the peers


def _peer(name: str) -> Builder:
    """Peer ``name`` with the winner of its grid on the tuning seeds (:data:`~episodic_air.peers.tuning.TUNED`,
    never evaluate's seeds), trained on the trial's demonstrations."""
    return lambda ctx: make_peer(name, ctx.demonstrations, ctx.seeds.int_seed("peer", bits=32), Sensors.pioneer(),
                                 TUNED.get(name))


for _name in PEERS.names():
    register_controller(_name)(_peer(_name))
