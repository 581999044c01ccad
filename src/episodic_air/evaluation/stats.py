"""Summary statistics of trials: a percentile-bootstrap 95 % interval of a mean, and Wilson's interval of a rate."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["BOOTSTRAP_RESAMPLES", "BOOTSTRAP_SEED", "MIN_SUCCESSES_FOR_CI", "bootstrap_mean_ci95", "wilson_ci95"]

#: Fewest values from which :func:`bootstrap_mean_ci95` gives an interval (fewer: ``None``).
MIN_SUCCESSES_FOR_CI = 5
#: Resamples of the percentile bootstrap (the Monte-Carlo error of a 2.5 % quantile is then ~0.2 %).
BOOTSTRAP_RESAMPLES = 10_000
#: The seed an evaluation summary resamples with, so that a summary is a pure function of its rows.
BOOTSTRAP_SEED = 0


def bootstrap_mean_ci95(values: Sequence[float], rng: np.random.Generator,
                        resamples: int = BOOTSTRAP_RESAMPLES) -> tuple[float, float] | None:
    """Percentile-bootstrap 95 % interval of the mean of ``values``; ``None`` under 5 values.

    Draws ``resamples`` samples of ``len(values)`` values with replacement (indices from ``rng``), takes
    each one's mean, and returns the 2.5 % and 97.5 % percentiles of those means (Efron and Tibshirani,
    *An Introduction to the Bootstrap*, 1993, ch. 13): the ``ceil(0.025 B)``-th and ``ceil(0.975 B)``-th
    smallest of the ``B`` means, each a resampled mean itself. Every resampled mean lies in
    ``[min(values), max(values)]``, so the interval does too, with nothing clipped: it never leaves the
    range the quantity can take (a path ratio >= 1 when each ratio is, a time >= 0), which a Student-t
    interval over a few skewed values does (a t-interval over 2 path ratios reached -5). A log-scale
    t-interval stays above 0 but not above 1 (ratios 1, 1, 1, 1, 3 give [0.68, 2.29] around their
    geometric mean 1.25) and has no value at a ratio of 0 (a leg begun inside its goal room), so the
    bootstrap is used; its centre is the arithmetic mean, the figure the summaries report. Under
    :data:`MIN_SUCCESSES_FOR_CI` values there are too few to resample and the result is ``None``.
    """
    x = np.asarray(values, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError(f"bootstrap_mean_ci95: expected a 1-D sequence of values, got shape {x.shape}")
    if x.size < MIN_SUCCESSES_FOR_CI:
        return None
    if resamples < 1:
        raise ValueError(f"bootstrap_mean_ci95: resamples must be >= 1, got {resamples}")
    idx = rng.integers(0, x.size, size=(resamples, x.size))
    means = x[idx].mean(axis=1)
    # "inverted_cdf" picks order statistics (no interpolation), so each bound is one of the resampled means.
    lo, hi = np.quantile(means, [0.025, 0.975], method="inverted_cdf")
    return float(lo), float(hi)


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
