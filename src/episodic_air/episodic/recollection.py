"""Episode recollection (Eq 9-10): the K latest episodes whose goal resembles the current one.

Eq 9 computes rho_E = f_L(g_cur, g_[E]) for every stored episode -- here one vectorised pass over
the memory's (k, m) goal array -- and Eq 10 keeps the K latest episodes with rho_E >= theta_rho.
With ``history = "full"`` the cap is lifted (the full-history condition of Section IV.C).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numba import njit
from numpy.typing import NDArray

from episodic_air.config import RecollectionConfig

__all__ = ["Recollector", "goal_similarities", "recall", "recall_by_name"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(cache=True, fastmath={"reassoc", "contract"})
def _mean_sq_dist(goals: FloatArray, goal: FloatArray, w: FloatArray) -> FloatArray:
    """sum_s w_s (G_is - g_s)^2 / m for every row, one fused pass (no (k, m) temporaries)."""
    k, m = goals.shape
    out = np.empty(k)
    for i in range(k):
        acc = 0.0
        for s in range(m):
            d = goals[i, s] - goal[s]
            acc += w[s] * d * d
        out[i] = acc / m
    return out


def goal_similarities(goal: FloatArray, goals: FloatArray, inv_sigma: FloatArray) -> FloatArray:
    """rho_E = f_L(g_cur, g_[E]) for all k stored goals at once (Eq 9), in [0, 1].

    exp of the per-sensor mean log-kernel, as :func:`likelihood.similarity`, fused into one pass
    over the (k, m) goals, so that 10^5 goals cost one read of the array.
    """
    if goals.shape[0] == 0:
        return np.zeros(0)
    g = np.ascontiguousarray(goals, dtype=np.float64)
    out: FloatArray = np.exp(-0.5 * _mean_sq_dist(g, np.ascontiguousarray(goal, dtype=np.float64),
                                                  np.ascontiguousarray(inv_sigma * inv_sigma)))
    return out


@njit(cache=True, fastmath={"reassoc", "contract"})
def _latest_within(goals: FloatArray, goal: FloatArray, w: FloatArray, max_msd: float, cap: int) -> IntArray:
    """Positions, newest first, whose mean squared weighted distance is <= max_msd; stop at ``cap``."""
    k, m = goals.shape
    out = np.empty(min(k, cap), dtype=np.int64)
    found = 0
    for i in range(k - 1, -1, -1):
        if found == cap:
            break
        acc = 0.0
        for s in range(m):
            d = goals[i, s] - goal[s]
            acc += w[s] * d * d
        if acc / m <= max_msd:
            out[found] = i
            found += 1
    return out[:found]


def recall(
    goal: FloatArray,
    goals: FloatArray,
    inv_sigma: FloatArray,
    config: RecollectionConfig,
) -> IntArray:
    """Positions of the relevant episodes M_rel (Eq 10), newest first.

    ``goals`` is the memory's (k, m) array in storage order (oldest first). At most K positions
    come back in ``capped`` mode; every relevant one in ``full`` mode. rho >= theta_rho is tested
    as ``mean_s w_s (g - g_E)^2 <= -2 ln theta_rho`` (no exp), scanning from the newest episode and
    stopping at the K-th relevant one, as Eq 10 asks for "the K latest".
    """
    if goal.shape != (goals.shape[1],):
        raise ValueError(f"recall: expected a goal of length m={goals.shape[1]}, got shape {goal.shape}")
    cap = config.k if config.history == "capped" else goals.shape[0]
    return _relevant(goal, goals, inv_sigma, config.theta_rho, cap)


def recall_by_name(name: str, names: Sequence[str], config: RecollectionConfig) -> IntArray:
    """Positions of M_rel keyed by identity (Eq 10 with ``recollection.key = "name"``), newest first.

    An episode is relevant when its goal's name is ``name``; the K latest (``capped``) or all
    (``full``) come back, as :func:`recall` returns them.
    """
    rel = [i for i in range(len(names) - 1, -1, -1) if names[i] == name]
    cap = config.k if config.history == "capped" else len(rel)
    return np.asarray(rel[:cap], dtype=np.int64)


def _relevant(goal: FloatArray, goals: FloatArray, inv_sigma: FloatArray, theta: float, cap: int) -> IntArray:
    """Up to ``cap`` positions with rho >= theta, newest first: the one relevance test of Eq 10."""
    if goals.shape[0] == 0:
        return np.zeros(0, dtype=np.int64)
    max_msd = np.inf if theta <= 0.0 else -2.0 * float(np.log(theta))
    out: IntArray = _latest_within(np.ascontiguousarray(goals, dtype=np.float64),
                                   np.ascontiguousarray(goal, dtype=np.float64),
                                   np.ascontiguousarray(inv_sigma * inv_sigma), max_msd, cap)
    return out


class Recollector:
    """Eq 9-10 cycle after cycle, incrementally.

    The memory only grows (episodes are appended, never changed), and the goal rarely changes, so
    rho_E is kept for the current goal and computed only for episodes appended since the last call;
    the relevant positions are kept in storage order, so the K latest are its tail. A new goal
    recomputes everything (one pass over the goals). The result equals :func:`recall` exactly.

    With ``config.key == "name"`` an episode is relevant when its goal's name is the current goal's
    (:func:`recall_by_name`); rho is not computed.
    """

    def __init__(self, config: RecollectionConfig, inv_sigma: FloatArray) -> None:
        self.config = config
        self.inv_sigma = inv_sigma
        self._goal: FloatArray | None = None
        self._name: str | None = None
        self._seen = 0
        self._relevant: list[int] = []

    def __call__(self, goal: FloatArray, goals: FloatArray, name: str | None = None,
                 names_since: Callable[[int], Sequence[str]] | None = None) -> IntArray:
        """Positions of M_rel, newest first (as :func:`recall`, or :func:`recall_by_name` when keyed by name).

        ``name`` and ``names_since(start)`` (the stored goal names from position ``start`` on) are
        needed with ``key = "name"``.
        """
        if goal.shape != (goals.shape[1],):
            raise ValueError(f"recall: expected a goal of length m={goals.shape[1]}, got shape {goal.shape}")
        by_name = self.config.key == "name"
        if by_name and (name is None or names_since is None):
            raise ValueError("recall: recollection.key = 'name' needs the goal's name and the stored names")
        same = (name == self._name) if by_name else (self._goal is not None and np.array_equal(goal, self._goal))
        if self._goal is None or not same or goals.shape[0] < self._seen:
            self._goal, self._name, self._seen, self._relevant = goal.copy(), name, 0, []
        if goals.shape[0] > self._seen:
            if by_name:
                assert names_since is not None
                tail = names_since(self._seen)
                fresh = [self._seen + i for i, n in enumerate(tail) if n == name]
            else:
                new = goals[self._seen :]
                found = _relevant(goal, new, self.inv_sigma, self.config.theta_rho, new.shape[0])
                fresh = (self._seen + found[::-1]).tolist()
            self._relevant.extend(fresh)
            self._seen = goals.shape[0]
        rel = self._relevant[-self.config.k :] if self.config.history == "capped" else self._relevant
        return np.asarray(rel[::-1], dtype=np.int64)
