"""An episode E = {(e_1, ..., e_n), g} (Eq 1): a temporal sequence of events and its goal.

The events are held column-wise (observations (n, m), behaviors (n,), rewards (n,)) so that the
matching code works on arrays; :attr:`Episode.events` and iteration give the per-event view of
Eq 2. The goal g = {z^g_1, ..., z^g_m} (Eq 5) is a perceptual state of the same length m as each
observation. Episodes are partitioned by goal (Section III.A): ``goal_name`` names the goal for
people, ``reached`` says whether the episode ended by reaching it.

Departure: each event may carry its time, ``ticks`` (the control tick of the event counted from
the start of its episode), which the paper's events do not have; a motion model compares the
time between live events with the stored demonstration's own gaps. ``None`` means unknown (an
episode written before times were stored, or built without them).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from episodic_air.memory._validation import behavior_array, float_array, tick_array
from episodic_air.memory.errors import MemoryFormatError
from episodic_air.memory.event import Event

__all__ = ["Episode"]


class Episode:
    """An episode E = {(e_1..e_n), g} (Eq 1) with n >= 1 events over m sensors.

    Parameters
    ----------
    observations:
        (n, m) finite readings, row j is o_j of event e_{j+1} (Eq 3).
    behaviors:
        (n,) non-negative integer behavior ids b_j (Eq 4), stored as int32.
    rewards:
        (n,) finite rewards r_j (Eq 2).
    goal:
        (m,) finite goal readings g (Eq 5).
    goal_name:
        A human label for the goal (not used by the method).
    reached:
        Whether the episode ended with the goal reached.
    ticks:
        Optional (n,) integer ticks: the control tick of each event counted from the start of the
        episode, >= 0 and non-decreasing (equal values allowed); ``None`` for unknown. Stored as int64.

    All arrays are read-only copies. Raises :class:`MemoryFormatError` naming the field.
    """

    __slots__ = ("_behaviors", "_goal", "_observations", "_rewards", "_ticks", "goal_name", "reached")

    def __init__(
        self,
        *,
        observations: npt.ArrayLike,
        behaviors: npt.ArrayLike,
        rewards: npt.ArrayLike,
        goal: npt.ArrayLike,
        goal_name: str = "",
        reached: bool = False,
        ticks: npt.ArrayLike | None = None,
    ) -> None:
        obs = float_array(observations, "Episode.observations", (None, None))
        n, m = obs.shape
        if n < 1:
            raise MemoryFormatError("Episode.observations: expected at least 1 event (n >= 1), got 0")
        if m < 1:
            raise MemoryFormatError("Episode.observations: expected m >= 1 sensors per observation, got 0")
        self._observations = obs
        self._behaviors = behavior_array(behaviors, "Episode.behaviors", n)
        self._rewards = float_array(rewards, "Episode.rewards", (n,))
        self._ticks = None if ticks is None else tick_array(ticks, "Episode.ticks", n)
        goal_arr = _to_array_1d(goal)
        if goal_arr.shape != (m,):
            raise MemoryFormatError(
                f"Episode.goal: expected length m = {m} (the observation length, Eq 5), got shape {goal_arr.shape}"
            )
        self._goal = float_array(goal_arr, "Episode.goal", (m,))
        if not isinstance(goal_name, str):
            raise MemoryFormatError(f"Episode.goal_name: expected a str, got {type(goal_name).__name__}")
        if not isinstance(reached, bool | np.bool_):
            raise MemoryFormatError(f"Episode.reached: expected a bool, got {type(reached).__name__}")
        self.goal_name: str = goal_name
        self.reached: bool = bool(reached)

    @classmethod
    def from_events(
        cls,
        events: Sequence[Event],
        goal: npt.ArrayLike,
        *,
        goal_name: str = "",
        reached: bool = False,
        ticks: npt.ArrayLike | None = None,
    ) -> Episode:
        """Build E = {(e_1..e_n), g} (Eq 1) from a sequence of events (Eq 2) and a goal (Eq 5);
        ``ticks`` (one per event, or None) as in the constructor."""
        events = list(events)
        if not events:
            raise MemoryFormatError("Episode.events: expected at least 1 event (n >= 1), got 0")
        for j, e in enumerate(events):
            if not isinstance(e, Event):
                raise MemoryFormatError(f"Episode.events[{j}]: expected an Event, got {type(e).__name__}")
        m = events[0].m
        for j, e in enumerate(events):
            if e.m != m:
                raise MemoryFormatError(
                    f"Episode.events[{j}].observation: expected length m = {m} (as events[0]), got {e.m}"
                )
        return cls(
            observations=np.stack([e.observation for e in events]),
            behaviors=np.array([e.behavior for e in events], dtype=np.int64),
            rewards=np.array([e.reward for e in events], dtype=np.float64),
            goal=goal,
            goal_name=goal_name,
            reached=reached,
            ticks=ticks,
        )

    # ------------------------------------------------------------------ arrays
    @property
    def observations(self) -> npt.NDArray[np.float64]:
        """(n, m) read-only observations o_1..o_n (Eq 3)."""
        return self._observations

    @property
    def behaviors(self) -> npt.NDArray[np.int32]:
        """(n,) read-only behavior ids b_1..b_n (Eq 4)."""
        return self._behaviors

    @property
    def rewards(self) -> npt.NDArray[np.float64]:
        """(n,) read-only rewards r_1..r_n (Eq 2)."""
        return self._rewards

    @property
    def ticks(self) -> npt.NDArray[np.int64] | None:
        """(n,) read-only int64 event ticks from the episode's start (non-decreasing), or None if unknown."""
        return self._ticks

    @property
    def goal(self) -> npt.NDArray[np.float64]:
        """(m,) read-only goal g (Eq 5)."""
        return self._goal

    @property
    def m(self) -> int:
        """The number of sensors m (Eq 3, 5)."""
        return int(self._observations.shape[1])

    @property
    def total_reward(self) -> float:
        """The sum of the rewards r_1..r_n."""
        return float(self._rewards.sum())

    # ------------------------------------------------------------------ events
    def event(self, j: int) -> Event:
        """The event e_{j+1} = {o, b, r} (Eq 2) at position j (0-based, negatives allowed)."""
        n = len(self)
        if not -n <= j < n:
            raise IndexError(f"event index {j} out of range for an episode of {n} events")
        return Event(
            observation=self._observations[j], behavior=int(self._behaviors[j]), reward=float(self._rewards[j])
        )

    @property
    def events(self) -> tuple[Event, ...]:
        """The events (e_1, ..., e_n) of Eq 1 as :class:`Event` objects."""
        return tuple(self)

    def __iter__(self) -> Iterator[Event]:
        for j in range(len(self)):
            yield self.event(j)

    def __len__(self) -> int:
        """n, the number of events (Eq 1)."""
        return int(self._observations.shape[0])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Episode):
            return NotImplemented
        return (
            self.goal_name == other.goal_name
            and self.reached == other.reached
            and np.array_equal(self._observations, other._observations)
            and np.array_equal(self._behaviors, other._behaviors)
            and np.array_equal(self._rewards, other._rewards)
            and np.array_equal(self._goal, other._goal)
            and self.same_ticks(other)
        )

    def same_ticks(self, other: Episode) -> bool:
        """Both ticks unknown, or both known and equal (known ticks never equal unknown ones)."""
        a, b = self._ticks, other._ticks
        if a is None or b is None:
            return a is None and b is None
        return bool(np.array_equal(a, b))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        ticks = "None" if self._ticks is None else f"{int(self._ticks[0])}..{int(self._ticks[-1])}"
        return (
            f"Episode(n={len(self)}, m={self.m}, goal_name={self.goal_name!r}, reached={self.reached}, "
            f"total_reward={self.total_reward:.6g}, ticks={ticks})"
        )


def _to_array_1d(goal: Any) -> npt.NDArray[Any]:
    try:
        return np.asarray(goal)
    except (TypeError, ValueError) as exc:
        raise MemoryFormatError(f"Episode.goal: expected an array of real numbers, got {exc}") from None
