"""AIR's peers: controllers from the field that choose among the same behaviors at the log's or robot's rate.

Each learns from the same :class:`~episodic_air.controller.Demonstration` list as AIR and
implements the :class:`~episodic_air.controller.Controller` protocol. By name:

* ``pfoe`` -- Particle Filter on Episode (:mod:`episodic_air.peers.pfoe`) at the authors' redraw
  (10 % of the particles per step); its one-change variants ``pfoe-1pct`` (1 % redrawn, the
  authors' Python module), ``pfoe-advance`` (the replay node's advance: stay 1/2, +1 1/4, +2 1/4),
  ``pfoe-mode`` (the replay node's vote: the mode event's behavior), and ``pfoe-replay`` (the
  replay node as coded: all three at once);
* ``bc-gbt`` -- memoryless behaviour cloning, gradient-boosted trees on this tick's readings
  (:mod:`episodic_air.peers.bc_gbt`);
* ``bc-history`` -- behaviour cloning with history: a window of seconds, the time since the leg
  began, the previous choice, a hold of one event (:mod:`episodic_air.peers.bc_history`);
* ``bc-knn-memoryless`` -- nearest-neighbour vote on this tick's readings (:mod:`episodic_air.peers.bc_knn`);
* ``bc-mlp-1s`` -- an MLP on a 1 s window of readings (:mod:`episodic_air.peers.bc_mlp`).

``make_peer(name, demonstrations, seed, sensors, params)`` trains one (``sensors``: the readings'
full scales and bumpers, :class:`~episodic_air.peers.common.Sensors`; ``params``: a point of the
peer's tuning grid, :mod:`episodic_air.peers.tuning`); ``PEERS.names()`` lists them. The behaviour
cloners' modules (scikit-learn) are imported when one is built, so that naming the peers is cheap.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from episodic_air.controller import Controller, Demonstration
from episodic_air.peers.common import Sensors
from episodic_air.peers.pfoe import REPLAY_NODE, VARIANTS, PFoE, PFoESettings
from episodic_air.registry import Registry

__all__ = ["PEERS", "PFoE", "PFoESettings", "PeerRegistry", "REPLAY_NODE", "Sensors", "make_peer"]

PeerFactory = Callable[..., Controller]
"""``factory(demonstrations, seed, sensors, **params) -> Controller``."""


class PeerRegistry(Registry[PeerFactory]):
    """Peer factories by name: ``factory(demonstrations, seed, sensors, **params) -> Controller``."""

    kind = "peer"
    duplicate_error = ValueError
    unknown_error = ValueError


def _pfoe(name: str) -> PeerFactory:
    def build(demonstrations: Sequence[Demonstration], seed: int | np.random.Generator, sensors: Sensors,
              **params: Any) -> Controller:
        return PFoE(demonstrations, seed, replace(VARIANTS[name], **params), name, sensors)

    return build


def _cloner(module: str, cls: str, name: str) -> PeerFactory:
    """The factory of the behaviour cloner ``episodic_air.peers.<module>.<cls>``."""

    def build(demonstrations: Sequence[Demonstration], seed: int | np.random.Generator, sensors: Sensors,
              **params: Any) -> Controller:
        # Imported here, when one is built: scikit-learn takes seconds to load, and every process that
        # names the peers (the controllers' registry, each evaluation worker) would pay for it.
        peer: Controller = getattr(importlib.import_module(f"episodic_air.peers.{module}"), cls)(
            demonstrations, seed, sensors=sensors, **params)
        return peer

    build.__name__ = name
    return build


PEERS = PeerRegistry()
for _name in VARIANTS:
    PEERS._add(_name, _pfoe(_name))
PEERS._add("bc-gbt", _cloner("bc_gbt", "BCGBT", "bc-gbt"))
PEERS._add("bc-history", _cloner("bc_history", "BCHistory", "bc-history"))
PEERS._add("bc-knn-memoryless", _cloner("bc_knn", "BCKNN", "bc-knn-memoryless"))
PEERS._add("bc-mlp-1s", _cloner("bc_mlp", "BCMLP", "bc-mlp-1s"))


def make_peer(name: str, demonstrations: Sequence[Demonstration], seed: int | np.random.Generator = 0,
              sensors: Sensors | None = None, params: Mapping[str, Any] | None = None) -> Controller:
    """Train peer ``name`` on ``demonstrations`` (grouped by goal); ``seed`` makes it reproducible.

    ``sensors`` (default: the simulated Pioneer's) must describe the demonstrations' readings.
    An unknown name, a parameter the peer does not take, or demonstrations it cannot learn from
    raise a one-line ``ValueError``.
    """
    factory = PEERS[name]
    try:
        return factory(demonstrations, seed, sensors or Sensors.pioneer(), **dict(params or {}))
    except TypeError as exc:
        raise ValueError(f"{name}: bad parameters {dict(params or {})} ({exc})") from None
