"""Figures 9 and 10: path length and time to goal, capped (K = 5) against full history.

The drives of :mod:`episodic_air.experiments.history` made with 5..14 episodes in memory (the
paper's 5 -> 15), 4 repetitions each: means with 95 % Student-t confidence intervals over the
runs that reached the goal, and Welch's two-sided t-test of capped against full (the paper gives
p = 0.09 for time and says the cap did not compromise either measure). The drives at larger
memories (up to 100 episodes) are summarised too.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from scipy import stats

from episodic_air.experiments.common import Claim, Context, FigureResult, t_interval, welch_t_test
from episodic_air.experiments.history import CONDITIONS, PAPER_MAX_HISTORY, history_runs

__all__ = ["performance_figure"]

METRICS = {"path_length_m": ("path length", "m", "fig9"), "time_s": ("time to reach the goal", "s", "fig10")}


def _summary(drives: list[dict[str, Any]], metric: str) -> dict[str, Any]:
    ok = [d[metric] for d in drives if d["success"]]
    mean, low, high = t_interval(ok)
    return {"runs": len(drives), "reached": len(ok), "mean": mean, "ci95": [low, high],
            "sd": float(np.std(ok, ddof=1)) if len(ok) > 1 else float("nan"), "values": ok}


def performance_figure(ctx: Context, metric: str) -> FigureResult:
    """Fig 9 (``path_length_m``) or Fig 10 (``time_s``): capped vs full, mean +- 95 % CI, Welch p."""
    what, unit, name = METRICS[metric]
    reps = history_runs(ctx)
    by: dict[str, list[dict[str, Any]]] = {c: [] for c in CONDITIONS}
    by_all: dict[str, list[dict[str, Any]]] = {c: [] for c in CONDITIONS}
    for rep in reps:
        for d in rep.drives:
            by_all[rep.task.history].append({**d, "repeat": rep.task.repeat})
            if d["history"] < PAPER_MAX_HISTORY:
                by[rep.task.history].append({**d, "repeat": rep.task.repeat})
    summ = {c: _summary(by[c], metric) for c in CONDITIONS}
    summ_all = {c: _summary(by_all[c], metric) for c in CONDITIONS}
    p = welch_t_test(summ["capped"]["values"], summ["full"]["values"])
    p_all = welch_t_test(summ_all["capped"]["values"], summ_all["full"]["values"])
    pair = [(a[metric], b[metric]) for a, b in zip(by["capped"], by["full"], strict=True)
            if a["success"] and b["success"]]
    p_paired = (float(stats.ttest_rel([x for x, _ in pair], [y for _, y in pair]).pvalue)
                if len(pair) > 1 and not np.allclose([x - y for x, y in pair], 0.0) else float("nan"))
    cm, fm = summ["capped"]["mean"], summ["full"]["mean"]
    not_worse = bool(cm <= fm or not p < 0.05)
    paper_p = " (the paper: p = 0.09, capped mean lower)" if metric == "time_s" else ""
    claims = [
        Claim(f"capping the history at K = 5 does not compromise the {what}",
              f"capped {cm:.2f} {unit} [{summ['capped']['ci95'][0]:.2f}, {summ['capped']['ci95'][1]:.2f}] "
              f"({summ['capped']['reached']}/{summ['capped']['runs']} reached) vs full {fm:.2f} {unit} "
              f"[{summ['full']['ci95'][0]:.2f}, {summ['full']['ci95'][1]:.2f}] "
              f"({summ['full']['reached']}/{summ['full']['runs']}); Welch p = {p:.2g}{paper_p}",
              not_worse,
              "" if not_worse else "the capped runs are significantly worse"),
    ]
    if metric == "time_s":
        lower = bool(cm < fm)
        claims.append(Claim("the capped mean time is lower than the full one, not significantly (p = 0.09)",
                            f"capped - full = {cm - fm:+.2f} s, Welch p = {p:.2g}",
                            bool(lower and p >= 0.05),
                            "" if lower and p >= 0.05 else
                            ("the two conditions drove identically (same behaviors chosen)" if cm == fm else
                             "the capped mean is not lower" if not lower else "the difference is significant")))
    fig = Figure(figsize=(6, 4.2), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    for i, c in enumerate(CONDITIONS):
        s = summ[c]
        err = [[s["mean"] - s["ci95"][0]], [s["ci95"][1] - s["mean"]]]
        ax.bar(i, s["mean"], yerr=err, capsize=8, color=["#1f77b4", "#d62728"][i], alpha=0.8)
        ax.scatter(np.full(len(s["values"]), i) + np.linspace(-0.2, 0.2, len(s["values"]) or 1)[: len(s["values"])],
                   s["values"], s=8, color="black", zorder=5)
    ax.set_xticks([0, 1])
    ax.set_xticklabels([f"capped K = 5\n({summ['capped']['reached']} runs)", f"full\n({summ['full']['reached']} runs)"])
    ax.set_ylabel(f"{what} ({unit})")
    lo = min(min(summ[c]["values"], default=0.0) for c in CONDITIONS)
    ax.set_ylim(bottom=max(0.0, lo * 0.9))
    ax.set_title(f"Fig {name[3:]}: {what}, mean and 95 % CI (Welch p = {p:.2g})", fontsize=10)
    fig.tight_layout()
    fitted = {"capped": {k: v for k, v in summ["capped"].items() if k != "values"},
              "full": {k: v for k, v in summ["full"].items() if k != "values"},
              "p_welch": p, "p_paired": p_paired, "paired_runs": len(pair),
              "all_history_sizes": {c: {k: v for k, v in summ_all[c].items() if k != "values"} for c in CONDITIONS},
              "p_welch_all_history_sizes": p_all}
    return FigureResult(
        name=name,
        title=f"{what.capitalize()}: capped (K = 5) vs full history",
        settings={"metric": metric, "history_sizes": f"5..{PAPER_MAX_HISTORY - 1} episodes before each drive",
                  "repeats": len(reps) // len(CONDITIONS), "ci": "95 % Student t (scipy.stats.t.interval)",
                  "test": "Welch two-sided t-test over the runs that reached the goal (paired test also given)",
                  "base_seed": ctx.seed},
        data={"drives": {c: by_all[c] for c in CONDITIONS}},
        fitted=fitted,
        claims=claims,
        figure=fig,
    )
