"""A recalled episode, in the one shape matching (Eq 11-17) and selection (Eq 18-20) read."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["Chain"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Chain:
    """One recalled episode: views into the memory's columnar arrays, read by matching (Eq 11-17)
    and by selection (Eq 18-20, which needs the rewards)."""

    episode_id: int
    observations: FloatArray  # (n, m)
    behaviors: NDArray[np.int32]  # (n,)
    rewards: FloatArray | None = None  # (n,); None: a chain that is matched only, never selected on
