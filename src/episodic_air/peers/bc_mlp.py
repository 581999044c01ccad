"""``bc-mlp``: behaviour cloning with a history window (an MLP classifier on the last readings stacked).

At tick t the input is the readings of ticks t-H+1 .. t (scaled to [0, 1] per sensor, as for
``bc-knn``) concatenated, oldest first; before the run has H ticks the window is filled with its
first reading. The output is the behavior id, learned per trial from the demonstrations' ticks by
scikit-learn's ``MLPClassifier`` (Adam, cross-entropy), seeded.

Choices: H = 10 ticks (1 s): robomimic's BC-RNN was found to need a sequence length of about 10
(DESIGN.md), and 1 s at 0.5 m/s spans half a metre of the route, enough to tell a door being
approached from one being left. Two hidden layers of 64 ReLU units, L2 alpha 1e-3, up to 200
epochs with early stopping (10 epochs without gain on a 10 % validation split, scikit-learn's
default patience; 5 stopped a toy threshold task at 85 % accuracy): the ~4400 ticks of five
demonstrations fit in seconds (``fit_s`` in ``docs/peers_check.json``).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.neural_network import MLPClassifier

from episodic_air.behavior.status import Status
from episodic_air.controller import Demonstration
from episodic_air.peers.common import FloatArray, group_by_goal, pick_goal, scale_readings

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

    name = "bc-mlp"

    def __init__(self, demonstrations: Sequence[Demonstration], seed: int | np.random.Generator = 0,
                 window: int = DEFAULT_WINDOW, hidden: tuple[int, ...] = DEFAULT_HIDDEN) -> None:
        if window < 1:
            raise ValueError(f"bc-mlp: window must be >= 1 tick, got {window}")
        if isinstance(seed, np.random.Generator):
            seed = int(seed.integers(0, 2**31 - 1))
        self.window = window
        self.hidden = tuple(hidden)
        self.seed = seed
        self.models: dict[str, MLPClassifier] = {}
        for goal, ds in group_by_goal(self.name, demonstrations).items():
            x = np.concatenate([stack_window(scale_readings(d.observations), window) for d in ds])
            y = np.concatenate([d.behaviors for d in ds])
            model = MLPClassifier(hidden_layer_sizes=hidden, alpha=L2_ALPHA, max_iter=MAX_EPOCHS,
                                  early_stopping=len(y) >= 50, random_state=seed)
            self.models[goal] = model.fit(x, y)
        self._model: MLPClassifier | None = None
        self._history: deque[FloatArray] = deque(maxlen=window)

    def config(self) -> dict[str, Any]:
        """The effective configuration (for the record of a comparison)."""
        return {"peer": self.name, "window_ticks": self.window, "hidden_layer_sizes": list(self.hidden),
                "alpha": L2_ALPHA, "max_iter": MAX_EPOCHS, "early_stopping": True, "n_iter_no_change": 10,
                "random_state": self.seed, "scaling": "sonar / 5 m, bumpers 0/1"}

    def begin(self, goal: str) -> None:
        self._model = pick_goal(self.name, self.models, goal)
        self._history.clear()

    def act(self, observation: FloatArray, status: Status = Status.RUNNING) -> int:
        """The network's behavior for the window ending at this tick."""
        if self._model is None:
            raise ValueError("bc-mlp: act() before begin(goal)")
        x = scale_readings(np.asarray(observation, dtype=np.float64))
        if not self._history:
            self._history.extend([x] * self.window)
        else:
            self._history.append(x)
        return int(self._model.predict(np.concatenate(self._history)[None, :])[0])

    def end(self, reached: bool, observation: FloatArray | None = None) -> None:
        self._model = None
