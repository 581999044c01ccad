"""Episode recollection (Eq 9-10): the K latest episodes whose goal resembles the current one.

Eq 9 computes rho_E = f_L(g_cur, g_[E]) for every stored episode -- here one vectorised pass over
the memory's (k, m) goal array -- and Eq 10 keeps the K latest episodes with rho_E >= theta_rho.
With ``history = "full"`` the cap is lifted (the full-history condition of Section IV.C).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from episodic_air.config import RecollectionConfig

__all__ = ["goal_similarities", "recall"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def goal_similarities(goal: FloatArray, goals: FloatArray, inv_sigma: FloatArray) -> FloatArray:
    """rho_E = f_L(g_cur, g_[E]) for all k stored goals at once (Eq 9), in [0, 1].

    Computed as exp of the per-sensor mean log-kernel, as :func:`likelihood.similarity`, but with
    a precomputed 1/sigma so that 10^5 goals cost one pass.
    """
    if goals.shape[0] == 0:
        return np.zeros(0)
    d = (goals - goal) * inv_sigma
    out: FloatArray = np.exp(-0.5 * np.einsum("ij,ij->i", d, d) / goals.shape[1])
    return out


def recall(
    goal: FloatArray,
    goals: FloatArray,
    inv_sigma: FloatArray,
    config: RecollectionConfig,
) -> IntArray:
    """Positions of the relevant episodes M_rel (Eq 10), newest first.

    ``goals`` is the memory's (k, m) array in storage order (oldest first). At most K positions
    come back in ``capped`` mode; every relevant one in ``full`` mode.
    """
    if goal.shape != (goals.shape[1],):
        raise ValueError(f"recall: expected a goal of length m={goals.shape[1]}, got shape {goal.shape}")
    rho = goal_similarities(goal, goals, inv_sigma)
    relevant = np.flatnonzero(rho >= config.theta_rho)[::-1]
    if config.history == "capped":
        relevant = relevant[: config.k]
    return relevant.astype(np.int64)
