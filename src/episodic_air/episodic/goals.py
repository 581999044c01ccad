"""Goals and reward (Eq 21-23): a motivation function over a registry of goals, and the reward.

A goal g is a perceptual state, an m-vector of readings (Eq 5). Eq 21 picks
``g_cur = argmax_g f_motiv(g, o, mu)``; the paper calls its f_motiv preliminary, so the default
here is the simplest useful one -- the internal state mu holds a drive per goal name and
f_motiv returns it -- and any callable with the same signature can replace it.

Eq 22 forms the reward from three similarities, each computed with f_L as a similarity in [0, 1]:

    r = kappa_g f_L(g_cur, o) + kappa_o max_{E in Gamma+(b')} f_L(o''_[E], o) + sum_w kappa_w f_L(w, o)

where o''_[E] (Eq 23) is the observation stored in the event after the matched event of E, as
predicted at the previous event-matching cycle for the behavior b' then selected.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from episodic_air.config import RewardConfig
from episodic_air.episodic.likelihood import similarity
from episodic_air.registry import Registry

__all__ = ["Goal", "GoalRegistry", "Motivation", "RewardFunction", "choose_goal", "drive_motivation"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Goal:
    """A named goal: the perceptual state g of Eq 5."""

    name: str
    vector: FloatArray

    def __post_init__(self) -> None:
        v = np.array(self.vector, dtype=np.float64).reshape(-1)
        if not np.all(np.isfinite(v)):
            raise ValueError(f"Goal '{self.name}'.vector: expected finite values")
        v.setflags(write=False)
        object.__setattr__(self, "vector", v)


Motivation = Callable[[Goal, FloatArray, Mapping[str, float]], float]
"""f_motiv(g, o, mu) of Eq 21: the degree of motivation to pursue g."""


def drive_motivation(goal: Goal, observation: FloatArray, mu: Mapping[str, float]) -> float:
    """The default f_motiv: the drive mu[g] held in the internal state (0 if absent)."""
    return float(mu.get(goal.name, 0.0))


class GoalRegistry(Registry[Goal]):
    """The set G of all goals, by name; registering a name twice raises."""

    kind = "goal"

    def __init__(self, m: int, goals: Sequence[Goal] = ()) -> None:
        super().__init__()
        self.m = m
        for g in goals:
            self.register(g)

    def register(self, goal: Goal) -> Goal:
        if goal.vector.shape != (self.m,):
            raise ValueError(f"goal '{goal.name}': expected a vector of length m={self.m}, got {goal.vector.shape}")
        return self._add(goal.name, goal)


def choose_goal(
    goals: GoalRegistry, observation: FloatArray, mu: Mapping[str, float], motivation: Motivation = drive_motivation
) -> Goal:
    """g_cur = argmax_{g in G} f_motiv(g, o, mu)  (Eq 21); ties go to the first registered."""
    if len(goals) == 0:
        raise ValueError("choose_goal: the goal registry is empty")
    best: Goal | None = None
    best_v = -np.inf
    for g in goals:
        v = motivation(g, observation, mu)
        if v > best_v:
            best, best_v = g, v
    assert best is not None
    return best


class RewardFunction:
    """r_cur of Eq 22 with innate rewarding states Omega (one kappa_omega each)."""

    def __init__(self, config: RewardConfig, sigma: FloatArray, innate: Sequence[ArrayLike] = ()) -> None:
        if len(innate) != len(config.kappa_omega):
            raise ValueError(
                f"reward.kappa_omega: expected one weight per innate state ({len(innate)}), "
                f"got {len(config.kappa_omega)}"
            )
        self.config = config
        self.sigma = sigma
        self.innate = [np.asarray(w, dtype=np.float64) for w in innate]

    @property
    def weighted(self) -> bool:
        """Does any term of Eq 22 have a weight? If not, every reward is exactly 0."""
        c = self.config
        return bool(c.kappa_g or c.kappa_o or any(c.kappa_omega))

    def __call__(self, goal: Goal, observation: FloatArray, predicted: Sequence[FloatArray] = ()) -> float:
        """Eq 22; ``predicted`` holds o''_[E] (Eq 23) for E in Gamma+(b') (empty: that term is 0)."""
        c = self.config
        r = 0.0
        if c.kappa_g:
            r += c.kappa_g * float(similarity(goal.vector, observation, self.sigma))
        if c.kappa_o and len(predicted):
            r += c.kappa_o * max(float(similarity(p, observation, self.sigma)) for p in predicted)
        for k, w in zip(c.kappa_omega, self.innate, strict=True):
            r += k * float(similarity(w, observation, self.sigma))
        return r
