"""``bc-history``: behaviour cloning with history, on gradient-boosted trees.

What a memoryless classifier cannot see, given as inputs: at tick t,

* the readings of ticks t, t - w/4, t - w/2, t - 3w/4 and t - w (``window`` = w ticks, several
  seconds: 3 s by default), each scaled by its full scale, the leg's first reading repeated before
  its start;
* the time since the leg began (ticks since ``begin``);
* the behavior chosen at the previous tick (its own choice when it drives or replays; the
  demonstrated one while it learns -- teacher forcing), one-hot (all zero on a leg's first
  tick); ``previous=False`` leaves it out;

and a **hold**: after it switches, the new behavior is kept for ``hold`` ticks before the trees
are asked again (one event's length: DESIGN.md's event is about 0.15 m of travel, 3 ticks at
0.5 m/s), as AIR keeps a choice until its next event. The classifier is the same
``HistGradientBoostingClassifier`` as ``bc-gbt`` (:func:`~episodic_air.peers.trees.gbt`); the tuning grid
(:data:`~episodic_air.peers.tuning.GRIDS`) tries windows of 3 and 5 s, holds of 1 and 3 ticks,
with and without the previous behavior.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from episodic_air.behavior.status import Status
from episodic_air.controller import Demonstration
from episodic_air.peers.bc_gbt import _int_seed
from episodic_air.peers.common import FloatArray, Sensors, group_by_goal, pick_goal, scale_readings
from episodic_air.peers.trees import MAX_ITER, CompiledTrees, fit_trees

__all__ = ["BCHistory", "DEFAULT_HOLD", "DEFAULT_WINDOW", "history_features", "lags_for"]

DEFAULT_WINDOW = 30
DEFAULT_HOLD = 3


def lags_for(window: int) -> NDArray[np.int64]:
    """The lags (ticks) of the readings given: 0, w/4, w/2, 3w/4, w (rounded, distinct)."""
    return np.unique(np.round(np.linspace(0, window, 5)).astype(np.int64))


def history_features(scaled: FloatArray, lags: NDArray[np.int64], start: int = 0) -> FloatArray:
    """``(T, m)`` scaled readings of one leg -> ``(T, m * len(lags) + 1)``: row t holds the readings at
    t - lag for each lag (the first row before the start), then the ticks since the leg began
    (``start`` + t: the row index of the first row in its leg)."""
    t = scaled.shape[0]
    rows = np.maximum(np.arange(t)[:, None] - lags[None, :], 0)
    since = (start + np.arange(t, dtype=np.float64))[:, None]
    out: FloatArray = np.hstack([scaled[rows].reshape(t, -1), since])
    return out


class BCHistory:
    """Trees on a history of readings, the time since the leg began and the previous choice; a hold."""

    name = "bc-history"

    def __init__(self, demonstrations: Sequence[Demonstration], seed: int | np.random.Generator = 0,
                 window: int = DEFAULT_WINDOW, hold: int = DEFAULT_HOLD, previous: bool = True,
                 learning_rate: float = 0.1, max_leaf_nodes: int = 31, sensors: Sensors | None = None) -> None:
        if window < 0 or hold < 1:
            raise ValueError(f"{self.name}: need window >= 0 ticks and hold >= 1 tick, got {window} and {hold}")
        self.window, self.hold, self.previous = window, hold, previous
        self.learning_rate, self.max_leaf_nodes = learning_rate, max_leaf_nodes
        self.seed = _int_seed(seed)
        self.sensors = sensors or Sensors.pioneer()
        self.lags = lags_for(window)
        self.models: dict[str, tuple[CompiledTrees, NDArray[np.int32]]] = {}
        for goal, ds in group_by_goal(self.name, demonstrations, self.sensors).items():
            behaviors = np.unique(np.concatenate([d.behaviors for d in ds])).astype(np.int32)
            xs = []
            for d in ds:
                f = history_features(scale_readings(d.observations, self.sensors), self.lags)
                if previous:
                    onehot = (d.behaviors[:, None] == behaviors[None, :]).astype(np.float64)
                    f = np.hstack([f, np.vstack([np.zeros((1, behaviors.shape[0])), onehot[:-1]])])  # none first
                xs.append(f)
            x = np.concatenate(xs)
            y = np.concatenate([d.behaviors for d in ds])
            self.models[goal] = (fit_trees(x, y, learning_rate, max_leaf_nodes, self.seed), behaviors)
        self._model: tuple[CompiledTrees, NDArray[np.int32]] | None = None
        self._history: deque[FloatArray] = deque(maxlen=int(self.lags[-1]) + 1)
        self._t = 0
        self._last: int | None = None
        self._held = 0

    def config(self) -> dict[str, Any]:
        """The effective configuration (for the record of a comparison)."""
        return {"peer": self.name, "model": "HistGradientBoostingClassifier", "window_ticks": self.window,
                "lags_ticks": [int(v) for v in self.lags], "hold_ticks": self.hold, "previous_behavior": self.previous,
                "time_since_leg_began": True, "learning_rate": self.learning_rate,
                "max_leaf_nodes": self.max_leaf_nodes, "max_iter": MAX_ITER, "early_stopping": False,
                "readings": self.sensors.m, "random_state": self.seed}

    def begin(self, goal: str) -> None:
        self._model = pick_goal(self.name, self.models, goal)
        self._history.clear()
        self._t, self._last, self._held = 0, None, 0

    def act(self, observation: FloatArray, status: Status = Status.RUNNING) -> int:
        """Held: the last choice; otherwise the trees' behavior for this tick's history (module docstring)."""
        if self._model is None:
            raise ValueError(f"{self.name}: act() before begin(goal)")
        self._history.append(scale_readings(np.asarray(observation, dtype=np.float64), self.sensors))
        since = self._t
        self._t += 1
        if self._held > 0 and self._last is not None:
            self._held -= 1
            return self._last
        model, behaviors = self._model
        hist = np.array(self._history)
        f = history_features(hist, self.lags, since - (hist.shape[0] - 1))[-1]
        if self.previous:
            f = np.append(f, (behaviors == self._last).astype(np.float64))
        b = model.predict(f)
        if self._last is not None and b != self._last:
            self._held = self.hold - 1
        self._last = b
        return b

    def end(self, reached: bool, observation: FloatArray | None = None) -> None:
        self._model = None
