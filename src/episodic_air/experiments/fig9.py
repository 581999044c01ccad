"""Figure 9: path length, capped (K = 5) against full history (see :mod:`.performance`)."""

from __future__ import annotations

from episodic_air.experiments.common import Context, FigureResult
from episodic_air.experiments.performance import performance_figure
from episodic_air.experiments.registry import register

__all__ = ["run"]


@register("fig9", "Path length: capped (K = 5) vs full history")
def run(ctx: Context) -> FigureResult:
    """Means with 95 % confidence intervals of the path length, and Welch's t-test."""
    return performance_figure(ctx, "path_length_m")
