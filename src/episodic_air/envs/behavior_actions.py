"""Actions that are AIR's behaviors: a Gymnasium agent chooses a behavior, the behavior subsystem drives it.

:class:`BehaviorActions` turns an environment whose action is ``(v, omega)`` and whose observation is
the Pioneer's 32 readings (``episodic_air/Office-v0``, or it under other wrappers) into one whose
action is ``Discrete(n)`` over the behaviors of a library (by default
:func:`~episodic_air.behavior.subsystem.default_library`, in its order: ``wander``,
``follow_hallway``, the manoeuvres). Each step, the chosen behavior is driven for one tick on the
readings of the last step by a :class:`~episodic_air.behavior.subsystem.BehaviorSubsystem`, exactly
as the library's leg loop (:func:`~episodic_air.episodes.run_leg`) drives it: the readings checked
(stuck bumpers, dead sonars masked), then the behavior's (v, omega). A manoeuvre goes on while it is
chosen again and starts afresh when another behavior was chosen in between (or after it failed);
``info["behavior_status"]`` is its report (``"running"``, ``"done"``, ``"failed"``), the cue on which
AIR's episodic layer chooses again. The observations, rewards and the ends of episodes are the
environment's own.
"""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from episodic_air.behavior.behavior import Behavior
from episodic_air.behavior.subsystem import BehaviorLibrary, BehaviorSubsystem, default_library

__all__ = ["BehaviorActions"]


# Gymnasium's Wrapper types its step with the wrapped environment's action type: Any for the action types here
# (behavior indices out, (v, omega) in).
class BehaviorActions(gym.Wrapper[np.ndarray, Any, np.ndarray, Any], gym.utils.RecordConstructorArgs):
    """``env`` driven by behaviors: action ``i`` is ``behavior_names[i]`` of ``library`` for one tick."""

    def __init__(self, env: gym.Env[np.ndarray, Any], library: BehaviorLibrary | None = None) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, library=library)  # so that gym.make can rebuild it
        gym.Wrapper.__init__(self, env)
        self.behaviors: tuple[Behavior, ...] = tuple(library if library is not None else default_library())
        if not self.behaviors:
            raise ValueError("BehaviorActions: the library has no behaviors")
        self.behavior_names: tuple[str, ...] = tuple(b.name for b in self.behaviors)
        self.action_space = spaces.Discrete(len(self.behaviors))
        self.subsystem = BehaviorSubsystem()
        self._readings: np.ndarray | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset ``env`` and the behavior subsystem (a new run: no manoeuvre under way, no sensor history)."""
        obs, info = self.env.reset(seed=seed, options=options)
        self.subsystem.reset()
        self._readings = np.asarray(obs, dtype=np.float64)
        return obs, info

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Drive behavior ``action`` for one tick on the last readings; ``info`` adds ``behavior`` (its name) and
        ``behavior_status`` (the subsystem's report on it after this tick)."""
        if self._readings is None:
            raise gym.error.ResetNeeded("BehaviorActions: call reset() before step()")
        if not self.action_space.contains(action):
            raise ValueError(f"action: expected a behavior index 0..{len(self.behaviors) - 1}, got {action!r}")
        behavior = self.behaviors[int(action)]
        v, omega = self.subsystem.command(behavior, self._readings)
        obs, reward, terminated, truncated, info = self.env.step(np.array([v, omega], dtype=np.float64))
        self._readings = np.asarray(obs, dtype=np.float64)
        info = {**info, "behavior": behavior.name, "behavior_status": self.subsystem.status.value}
        return obs, reward, terminated, truncated, info
