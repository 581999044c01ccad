"""Figure 10: time to reach the goal, capped (K = 5) against full history (see :mod:`.performance`)."""

from __future__ import annotations

from episodic_air.experiments.common import Context, FigureResult
from episodic_air.experiments.performance import performance_figure
from episodic_air.experiments.registry import register

__all__ = ["run"]


@register("fig10", "Time to goal: capped (K = 5) vs full history")
def run(ctx: Context) -> FigureResult:
    """Means with 95 % confidence intervals of the time to goal, and Welch's t-test (paper: p = 0.09)."""
    return performance_figure(ctx, "time_s")
