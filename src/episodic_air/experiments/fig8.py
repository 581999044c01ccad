"""Figure 8: event-matching time against the number of episodes in memory, capped vs full history.

The paper (Section IV.C): Room 8 -> Room 2, memory growing from 5 to 15 episodes while testing,
4 repeats; with all episodes the time grows linearly, with the cap (K = 5) it stays constant.

Here the repetitions of :mod:`episodic_air.experiments.history` (run by the chosen runner) grow
memory with AIR's own runs up to 100 episodes; afterwards every drive's real matching cycles are
re-timed in this process, one at a time (:func:`~episodic_air.experiments.history.replay_timings`),
with the agent's backend (numba: sensor and motion model fused) and with the numpy reference
(which times the two parts apart). Medians per history size, pooled over repeats. The slope is that
of log(time) against log(episodes): 0 is flat, 1 is linear.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from episodic_air.experiments.common import Claim, Context, FigureResult, loglog_slope
from episodic_air.experiments.history import CONDITIONS, N_DEMOS, PAPER_MAX_HISTORY, history_runs, replay_timings
from episodic_air.experiments.registry import register

__all__ = ["run"]

LABEL = {"capped": "limited", "full": "full"}


@register("fig8", "Event-matching time against history size: capped (K = 5) vs full history", timing=True)
def run(ctx: Context) -> FigureResult:
    """Grow memory with AIR's runs, re-time the matching cycles at each history size, fit slopes."""
    reps = history_runs(ctx)
    max_h = reps[0].task.max_history
    ext = [h for h in (20, 30, 40, 50, 60, 70, 80, 90, 100) if h <= max_h]
    sizes = sorted(set(range(N_DEMOS, min(PAPER_MAX_HISTORY, max_h) + 1)) | set(ext))
    max_cycles = ctx.pick(None, 60, 10)
    pooled: dict[tuple[str, str], dict[int, dict[str, list[float]]]] = {}
    for backend in ("numba", "numpy"):
        for rep in reps:
            t = replay_timings(rep, sizes, backend, max_cycles)  # type: ignore[arg-type]
            acc = pooled.setdefault((rep.task.history, backend), {})
            for h, parts in t.items():
                slot = acc.setdefault(h, {k: [] for k in ("total", "sensor", "motion", "recalled", "recalled_events")})
                for k, v in parts.items():
                    slot[k].extend(v)
    points: list[dict[str, Any]] = []
    for h in sizes:
        p: dict[str, Any] = {"episodes": h}
        for cond in CONDITIONS:
            for backend in ("numba", "numpy"):
                got = pooled[(cond, backend)].get(h)
                if got is None:
                    continue
                slot = got
                tag = LABEL[cond] + ("" if backend == "numba" else "_numpy")
                p[f"{tag}_total"] = float(np.median(slot["total"]))
                p[f"{tag}_total_mean"] = float(np.mean(slot["total"]))
                p[f"{tag}_cycles"] = len(slot["total"])
                p[f"{LABEL[cond]}_recalled"] = float(np.mean(slot["recalled"]))
                p[f"{LABEL[cond]}_recalled_events"] = float(np.mean(slot["recalled_events"]))
                if backend == "numpy":
                    p[f"{tag}_sensor"] = float(np.median(slot["sensor"]))
                    p[f"{tag}_motion"] = float(np.median(slot["motion"]))
        points.append(p)

    def fit(lo: int, hi: int, key: str) -> float:
        sel = [q for q in points if lo <= q["episodes"] <= hi and key in q]
        return loglog_slope([q["episodes"] for q in sel], [q[key] for q in sel])

    hi_paper = min(PAPER_MAX_HISTORY, max_h)
    keys = ["limited_total", "full_total", "limited_numpy_total", "full_numpy_total", "limited_numpy_sensor",
            "limited_numpy_motion", "full_numpy_sensor", "full_numpy_motion"]
    slopes_all = {k: fit(N_DEMOS, max_h, k) for k in keys}
    slopes_paper = {k: fit(N_DEMOS, hi_paper, k) for k in keys}
    slopes = {"limited_total": slopes_all["limited_total"], "full_total": slopes_all["full_total"]}
    full_ok = 0.7 <= slopes["full_total"] <= 1.3
    capped_ok = abs(slopes["limited_total"]) <= 0.2
    ev_slope = fit(N_DEMOS, max_h, "limited_recalled_events")
    first, last = points[0], points[-1]
    capped_reason = "" if capped_ok else (
        f"the cap bounds episodes, not events: the K = 5 latest episodes grew from "
        f"{first['limited_recalled_events']:.0f} to {last['limited_recalled_events']:.0f} events in all "
        f"(AIR's own runs, failed ones up to the 300 s limit; log-log slope {ev_slope:.2f}) -- the paper's footnote")
    claims = [
        Claim("capped history (K = 5): matching time stays constant as memory grows",
              f"slope {slopes['limited_total']:.2f} over {N_DEMOS}..{max_h} episodes "
              f"({slopes_paper['limited_total']:.2f} over {N_DEMOS}..{hi_paper}); numpy reference "
              f"{slopes_all['limited_numpy_total']:.2f}",
              bool(capped_ok), capped_reason),
        Claim("full history: matching time grows linearly with the episodes",
              f"slope {slopes['full_total']:.2f} over {N_DEMOS}..{max_h} "
              f"({slopes_paper['full_total']:.2f} over {N_DEMOS}..{hi_paper}); numpy reference "
              f"{slopes_all['full_numpy_total']:.2f} (sensor {slopes_all['full_numpy_sensor']:.2f}, "
              f"motion {slopes_all['full_numpy_motion']:.2f})",
              bool(full_ok),
              "" if full_ok else "per-cycle fixed costs flatten the small-memory end (slope < 0.7)"),
        Claim("full history: the robot could not reach the goal beyond 13 episodes (matching time interfered "
              "with sampling)",
              "our simulation waits for the controller (simulated time does not advance while AIR computes), "
              "so compute time cannot delay the robot; success rates are in Figs 9-10",
              None,
              "not testable in a lock-step simulation"),
    ]
    fitted = {"slopes": slopes, "slope_fit_range": [N_DEMOS, max_h], "slopes_all": slopes_all,
              "slopes_paper_range": slopes_paper, "slope_paper_fit_range": [N_DEMOS, hi_paper],
              "limited_recalled_events_slope": ev_slope,
              "full_recalled_events_slope": fit(N_DEMOS, max_h, "full_recalled_events"),
              "normalisation": "slope of log(median time per cycle) against log(episodes in memory)"}
    return FigureResult(
        name="fig8",
        title="Event-matching time against history size: capped (K = 5) vs full history",
        settings={"repeats": len(reps) // len(CONDITIONS), "max_history": max_h, "sizes": sizes, "k": 5,
                  "config": reps[0].task.config, "max_cycles_per_drive": max_cycles,
                  "seeds": "derive_seed(base, 8, repeat, 0|1, k)", "base_seed": ctx.seed,
                  "statistic": "median per history size, pooled over repeats",
                  "timing": "replayed in-process after the runs, one cycle at a time, gc disabled"},
        data={"points": points},
        fitted=fitted,
        claims=claims,
        figure=_figure(points, slopes, max_h),
    )


def _figure(points: list[dict[str, Any]], slopes: dict[str, float], max_h: int) -> Any:
    fig = Figure(figsize=(12, 4.8), dpi=100)
    FigureCanvasAgg(fig)
    h = np.array([p["episodes"] for p in points])
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    colours = {"limited": "#1f77b4", "full": "#d62728"}
    paper = h <= PAPER_MAX_HISTORY
    for lab in ("limited", "full"):
        y = np.array([p.get(f"{lab}_total", np.nan) for p in points]) * 1e3
        ys = np.array([p.get(f"{lab}_numpy_sensor", np.nan) for p in points]) * 1e3
        ym = np.array([p.get(f"{lab}_numpy_motion", np.nan) for p in points]) * 1e3
        yn = np.array([p.get(f"{lab}_numpy_total", np.nan) for p in points]) * 1e3
        name = "capped (K = 5)" if lab == "limited" else "full"
        ax1.plot(h[paper], y[paper], "-", marker="o", color=colours[lab], label=f"{name}: total (numba)")
        ax1.plot(h[paper], yn[paper], "-", marker=".", color=colours[lab], alpha=0.5, label=f"{name}: total (numpy)")
        ax1.plot(h[paper], ys[paper], "--", color=colours[lab], alpha=0.5, label=f"{name}: sensor (numpy)")
        ax1.plot(h[paper], ym[paper], ":", color=colours[lab], alpha=0.5, label=f"{name}: motion (numpy)")
        ax2.loglog(h, y, "-", marker="o", color=colours[lab],
                   label=f"{name} numba (slope {slopes[f'{lab}_total']:.2f})")
        ax2.loglog(h, yn, "-", marker=".", color=colours[lab], alpha=0.5, label=f"{name} numpy")
    ax1.set_title("Fig 8 (the paper's axis): median ms per matching cycle")
    ax1.set_xlabel("episodes in memory")
    ax1.set_ylabel("ms per cycle")
    ax1.legend(fontsize=6)
    ax2.set_title(f"extended to {max_h} episodes (log-log)")
    ax2.set_xlabel("episodes in memory")
    ax2.legend(fontsize=7)
    fig.tight_layout()
    return fig
