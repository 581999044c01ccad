"""Summary statistics of trials: means with Student-t 95 % confidence intervals."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.special import stdtrit

__all__ = ["mean_ci95", "wilson_ci95"]


def mean_ci95(values: Sequence[float]) -> tuple[float | None, tuple[float, float] | None]:
    """Mean and the two-sided 95 % t-interval ``mean +- t_{0.975, n-1} s / sqrt(n)``.

    ``(None, None)`` for no values; a zero-width interval for one value (no spread to estimate).
    """
    x = np.asarray(values, dtype=np.float64)
    if x.size == 0:
        return None, None
    m = float(x.mean())
    if x.size == 1:
        return m, (m, m)
    half = float(stdtrit(x.size - 1, 0.975)) * float(x.std(ddof=1)) / math.sqrt(x.size)
    return m, (m - half, m + half)


def wilson_ci95(successes: int, n: int) -> tuple[float, float]:
    """Wilson score 95 % interval of a success rate (well-behaved at 0 % and 100 %)."""
    if n == 0:
        return (0.0, 1.0)
    z = 1.959963984540054
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))
