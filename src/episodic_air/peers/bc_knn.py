"""``bc-knn-memoryless``: nearest-neighbour behaviour cloning (VINN-like: Pari et al. 2021, "The
Surprising Effectiveness of Representation Learning for Visual Imitation").

VINN embeds an observation, finds its k nearest demonstration frames and acts with their
distance-weighted average action. Here the embedding is the readings themselves, scaled to [0, 1]
by each one's full scale (:func:`~episodic_air.peers.common.scale_readings`, the log's or the
robot's :class:`~episodic_air.peers.common.Sensors`, the same ranges as AIR's sensor model), and
the actions are discrete behavior ids, so the average becomes a vote: each of the k nearest
demonstration ticks votes for the behavior it ran with weight 1 / distance (the rule of
scikit-learn's ``KNeighborsClassifier(weights="distance")``; an exact match wins outright),
queried through scikit-learn's ``KDTree`` directly (the classifier's ``predict`` costs far more
per single query). No memory of time: the choice depends on this tick's readings alone, hence
the name.

Choices: k = 5, so that with the usual five demonstrations each one can contribute a nearby tick
(one demonstration's own consecutive ticks are ~5 cm apart and would otherwise fill the
neighbourhood; the tuning grid tries 1, 5, 15); Euclidean distance over the scaled readings.
VINN weights by softmax(-d); on these [0, 1] readings exp(-d) is nearly flat over the k
neighbours, so 1 / d is used instead.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sklearn.neighbors import KDTree

from episodic_air.behavior.status import Status
from episodic_air.controller import Demonstration
from episodic_air.peers.common import FloatArray, Sensors, group_by_goal, pick_goal, scale_readings

__all__ = ["BCKNN", "DEFAULT_K", "distance_vote"]

DEFAULT_K = 5


def distance_vote(distances: FloatArray, behaviors: NDArray[np.int32]) -> int:
    """The behavior with the largest sum of 1 / distance; neighbours at distance 0 alone vote if any
    (scikit-learn's ``weights="distance"`` rule); ties go to the lower id."""
    exact = distances == 0.0
    w = exact.astype(np.float64) if exact.any() else 1.0 / distances
    ids, inv = np.unique(behaviors, return_inverse=True)
    return int(ids[np.argmax(np.bincount(inv, weights=w))])


class BCKNN:
    """k-nearest-neighbour behaviour cloning, one neighbour index per goal."""

    name = "bc-knn-memoryless"

    def __init__(self, demonstrations: Sequence[Demonstration], seed: int | np.random.Generator = 0,
                 k: int = DEFAULT_K, sensors: Sensors | None = None) -> None:
        # ``seed`` is accepted for a uniform factory signature: the peer is deterministic.
        if k < 1:
            raise ValueError(f"{self.name}: k must be >= 1, got {k}")
        self.k = k
        self.sensors = sensors or Sensors.pioneer()
        self.models: dict[str, tuple[KDTree, NDArray[np.int32]]] = {}
        for goal, ds in group_by_goal(self.name, demonstrations, self.sensors).items():
            x = scale_readings(np.concatenate([d.observations for d in ds]), self.sensors)
            y = np.concatenate([d.behaviors for d in ds]).astype(np.int32)
            self.models[goal] = (KDTree(x), y)
        self._model: tuple[KDTree, NDArray[np.int32]] | None = None

    def config(self) -> dict[str, Any]:
        """The effective configuration (for the record of a comparison)."""
        return {"peer": self.name, "k": self.k, "weights": "1/distance", "metric": "euclidean",
                "scaling": "reading / its full scale", "readings": self.sensors.m}

    def begin(self, goal: str) -> None:
        self._model = pick_goal(self.name, self.models, goal)

    def act(self, observation: FloatArray, status: Status = Status.RUNNING) -> int:
        """The distance-weighted vote of the k nearest demonstration ticks' behaviors."""
        if self._model is None:
            raise ValueError(f"{self.name}: act() before begin(goal)")
        tree, y = self._model
        x = scale_readings(np.asarray(observation, dtype=np.float64)[None, :], self.sensors)
        dist, ind = tree.query(x, k=min(self.k, y.shape[0]))
        return distance_vote(dist[0], y[ind[0]])

    def end(self, reached: bool, observation: FloatArray | None = None) -> None:
        self._model = None
