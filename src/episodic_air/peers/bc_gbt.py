"""``bc-gbt``: memoryless behaviour cloning, gradient-boosted trees (``HistGradientBoostingClassifier``).

The strongest memoryless classifier we field: the behavior of a tick from that tick's readings
alone, each scaled by its full scale (:func:`~episodic_air.peers.common.scale_readings`). On a log
whose labels come from a reactive rule of the current reading, this is the peer that should win
(DESIGN.md: a tree on the current reading scores about 0.99 on a public wall-following log), so
the replay table prints it beside AIR as the bar any controller with a memory must clear.

Settings: 200 boosting iterations, no early stopping (scikit-learn's validation split is a
shuffled share of the ticks, whose neighbours 0.1 s away sit in the training part: it would
measure nothing), learning rate 0.1 and 31 leaves by default; the tuning grid
(:data:`~episodic_air.peers.tuning.GRIDS`) tries learning rates 0.05, 0.1, 0.2 and 15 or 31 leaves.
Without early stopping or subsampling the fit is deterministic: the seed is recorded, not used.
One reading at a time goes through :class:`~episodic_air.peers.trees.CompiledTrees` (the same
trees, about 20 times faster than ``predict`` on one row); the fit is
:func:`~episodic_air.peers.trees.fit_trees` (made once per process for the same demonstrations).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from episodic_air.behavior.status import Status
from episodic_air.controller import Demonstration
from episodic_air.peers.common import FloatArray, Sensors, group_by_goal, pick_goal, scale_readings
from episodic_air.peers.trees import MAX_ITER, CompiledTrees, fit_trees

__all__ = ["BCGBT"]


def _int_seed(seed: int | np.random.Generator) -> int:
    return int(seed.integers(0, 2**31 - 1)) if isinstance(seed, np.random.Generator) else int(seed)


class BCGBT:
    """Gradient-boosted trees on the current reading, one classifier per goal."""

    name = "bc-gbt"

    def __init__(self, demonstrations: Sequence[Demonstration], seed: int | np.random.Generator = 0,
                 learning_rate: float = 0.1, max_leaf_nodes: int = 31, sensors: Sensors | None = None) -> None:
        if not learning_rate > 0 or max_leaf_nodes < 2:
            raise ValueError(f"{self.name}: need learning_rate > 0 and max_leaf_nodes >= 2, "
                             f"got {learning_rate} and {max_leaf_nodes}")
        self.learning_rate, self.max_leaf_nodes = learning_rate, max_leaf_nodes
        self.seed = _int_seed(seed)
        self.sensors = sensors or Sensors.pioneer()
        self.models: dict[str, CompiledTrees] = {}
        for goal, ds in group_by_goal(self.name, demonstrations, self.sensors).items():
            x = scale_readings(np.concatenate([d.observations for d in ds]), self.sensors)
            y = np.concatenate([d.behaviors for d in ds])
            self.models[goal] = fit_trees(x, y, learning_rate, max_leaf_nodes, self.seed)
        self._model: CompiledTrees | None = None

    def config(self) -> dict[str, Any]:
        """The effective configuration (for the record of a comparison)."""
        return {"peer": self.name, "model": "HistGradientBoostingClassifier", "learning_rate": self.learning_rate,
                "max_leaf_nodes": self.max_leaf_nodes, "max_iter": MAX_ITER, "early_stopping": False,
                "inputs": "this tick's readings / full scale", "readings": self.sensors.m, "random_state": self.seed}

    def begin(self, goal: str) -> None:
        self._model = pick_goal(self.name, self.models, goal)

    def act(self, observation: FloatArray, status: Status = Status.RUNNING) -> int:
        """The trees' behavior for this tick's readings."""
        if self._model is None:
            raise ValueError(f"{self.name}: act() before begin(goal)")
        return self._model.predict(scale_readings(np.asarray(observation, dtype=np.float64), self.sensors))

    def end(self, reached: bool, observation: FloatArray | None = None) -> None:
        self._model = None
