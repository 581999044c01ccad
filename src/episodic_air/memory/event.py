"""An event e = {o, b, r} (Eq 2): one snapshot of the world during an episode.

The observation o is the m-length vector of sensor readings z_1..z_m (Eq 3); the behavior b, a set
of motor schemata (Eq 4), is stored as the small integer id that
:meth:`episodic_air.memory.store.EpisodicMemory.behavior_id` gives its canonical description;
the reward r is the value of the reward signal at that instant (Section III.C, Eq 22).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from episodic_air.memory._validation import behavior_int, finite_float, float_array

__all__ = ["Event"]


@dataclass(frozen=True, eq=False, init=False)
class Event:
    """An event e = {o, b, r} of Eq 2.

    Attributes
    ----------
    observation:
        o = {z_1, ..., z_m} (Eq 3), a read-only float64 copy of shape (m,), all finite.
    behavior:
        b (Eq 4) as a behavior id, a non-negative int (int32 range).
    reward:
        r, a finite float.

    Raises
    ------
    MemoryFormatError
        If a field is malformed; the message names the field, e.g.
        ``"Event.observation: expected finite values, got nan at index 3"``.
    """

    observation: npt.NDArray[np.float64]
    behavior: int
    reward: float

    def __init__(
        self, observation: npt.ArrayLike, behavior: int | np.integer[Any], reward: float | np.floating[Any]
    ) -> None:
        # frozen: assign the validated copies through object.__setattr__
        object.__setattr__(self, "observation", float_array(observation, "Event.observation", (None,)))
        object.__setattr__(self, "behavior", behavior_int(behavior, "Event.behavior"))
        object.__setattr__(self, "reward", finite_float(reward, "Event.reward"))

    @property
    def m(self) -> int:
        """The number of sensors m of Eq 3."""
        return int(self.observation.shape[0])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Event):
            return NotImplemented
        return (
            self.behavior == other.behavior
            and self.reward == other.reward
            and np.array_equal(self.observation, other.observation)
        )

    __hash__ = None  # type: ignore[assignment]  # holds an array: equal events need not hash alike

    def __repr__(self) -> str:
        obs = np.array2string(self.observation, precision=3, threshold=8)
        return f"Event(observation={obs}, behavior={self.behavior}, reward={self.reward!r})"

    def replace(
        self, *, observation: npt.ArrayLike | None = None, behavior: int | None = None, reward: float | None = None
    ) -> Event:
        """A copy with some fields replaced (validated again)."""
        return Event(
            observation=self.observation if observation is None else observation,
            behavior=self.behavior if behavior is None else behavior,
            reward=self.reward if reward is None else reward,
        )
