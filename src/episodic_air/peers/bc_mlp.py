"""``bc-mlp-1s``: an MLP classifier on a 1 s window of readings stacked (behaviour cloning, weak history).

At tick t the input is the readings of ticks t-H+1 .. t (scaled to [0, 1] per sensor, as for
``bc-knn-memoryless``) concatenated, oldest first; before the run has H ticks the window is filled with its
first reading. The output is the behavior id, learned per trial from the demonstrations' ticks by
scikit-learn's ``MLPClassifier`` (Adam, cross-entropy), seeded.

Choices: H = 10 ticks (1 s): robomimic's BC-RNN was found to need a sequence length of about 10
(DESIGN.md), and 1 s at 0.5 m/s spans half a metre of the route, enough to tell a door being
approached from one being left. Two hidden layers of 64 ReLU units, L2 alpha 1e-3 (the tuning
grid tries 1e-4, 1e-3, 1e-2), 200 epochs of Adam, no early stopping: scikit-learn's validation
split is a shuffled 10 % of the ticks, and a tick's neighbours 0.1 s away are in the training
part, so it measured nothing (it stopped the earlier version).
"""

from __future__ import annotations

import warnings
from collections import deque
from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.neural_network import MLPClassifier

from episodic_air.behavior.status import Status
from episodic_air.controller import Demonstration
from episodic_air.peers.common import FloatArray, Sensors, group_by_goal, pick_goal, scale_readings

__all__ = ["BCMLP", "DEFAULT_HIDDEN", "DEFAULT_WINDOW", "stack_window"]

DEFAULT_WINDOW = 10
DEFAULT_HIDDEN = (64, 64)
MAX_EPOCHS = 200
L2_ALPHA = 1e-3


def stack_window(observations: FloatArray, window: int) -> FloatArray:
    """``(T, m)`` readings -> ``(T, window * m)``: row t holds ticks t-window+1 .. t, oldest first,
    the first reading repeated before the start."""
    t = observations.shape[0]
    rows = np.arange(t)[:, None] + np.arange(-window + 1, 1)[None, :]
    out: FloatArray = observations[np.maximum(rows, 0)].reshape(t, -1)
    return out


class BCMLP:
    """An MLP on the stacked history window, one network per goal."""

    name = "bc-mlp-1s"

    def __init__(self, demonstrations: Sequence[Demonstration], seed: int | np.random.Generator = 0,
                 window: int = DEFAULT_WINDOW, hidden: tuple[int, ...] = DEFAULT_HIDDEN, alpha: float = L2_ALPHA,
                 sensors: Sensors | None = None) -> None:
        if window < 1:
            raise ValueError(f"{self.name}: window must be >= 1 tick, got {window}")
        if isinstance(seed, np.random.Generator):
            seed = int(seed.integers(0, 2**31 - 1))
        self.window = window
        self.hidden = tuple(hidden)
        self.alpha = alpha
        self.seed = seed
        self.sensors = sensors or Sensors.pioneer()
        self.models: dict[str, MLPClassifier] = {}
        for goal, ds in group_by_goal(self.name, demonstrations, self.sensors).items():
            x = np.concatenate([stack_window(scale_readings(d.observations, self.sensors), window) for d in ds])
            y = np.concatenate([d.behaviors for d in ds])
            model = MLPClassifier(hidden_layer_sizes=hidden, alpha=alpha, max_iter=MAX_EPOCHS,
                                  early_stopping=False, random_state=seed)
            with warnings.catch_warnings():  # 200 epochs is the budget, converged or not
                warnings.simplefilter("ignore", ConvergenceWarning)
                self.models[goal] = model.fit(x, y)
        self._model: MLPClassifier | None = None
        self._history: deque[FloatArray] = deque(maxlen=window)

    def config(self) -> dict[str, Any]:
        """The effective configuration (for the record of a comparison)."""
        return {"peer": self.name, "window_ticks": self.window, "hidden_layer_sizes": list(self.hidden),
                "alpha": self.alpha, "max_iter": MAX_EPOCHS, "early_stopping": False,
                "random_state": self.seed, "scaling": "reading / its full scale", "readings": self.sensors.m}

    def begin(self, goal: str) -> None:
        self._model = pick_goal(self.name, self.models, goal)
        self._history.clear()

    def act(self, observation: FloatArray, status: Status = Status.RUNNING) -> int:
        """The network's behavior for the window ending at this tick."""
        if self._model is None:
            raise ValueError(f"{self.name}: act() before begin(goal)")
        x = scale_readings(np.asarray(observation, dtype=np.float64), self.sensors)
        if not self._history:
            self._history.extend([x] * self.window)
        else:
            self._history.append(x)
        return int(self._model.predict(np.concatenate(self._history)[None, :])[0])

    def end(self, reached: bool, observation: FloatArray | None = None) -> None:
        self._model = None
