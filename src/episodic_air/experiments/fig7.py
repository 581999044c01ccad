"""Figure 7: event-matching time against episode size, limited (5-event band) against full transitions.

The paper (Section IV.B): one training episode of 20..200 events (19 sizes), 10 matching cycles
x 20 repeats per point; full transitions grow quadratically (the motion model quadratic, the
sensor model linear), limited transitions linearly (both parts linear).

Here, on real event-matching cycles of the simulated robot:

* the episode of size n is the first n events of real demonstrations of Room 8 -> Room 2
  (``default`` sampling, noisy sonar, ~180 events each) laid end to end, tiled when n exceeds
  them -- the axis is extended past the paper's to 10^4 events;
* the 20 repeats replay the first 10 sampled events of 20 *other* demonstrations (other seeds):
  real observations and executed behaviors, the belief carried from cycle to cycle;
* the filter is :class:`~episodic_air.episodic.matching.EventMatcher` with the paper's matching
  constants and ``backend="numpy"``, whose sensor-model / motion-model split is timed
  separately (the numba kernel of the agent fuses them; its limited total is drawn too).

Timing: in-process, one measurement at a time, garbage collector off, medians per point (the
machine has 2 cores shared with other work). Full transitions at n >= 10^3 build an n x n matrix
per cycle (5 s and ~5 GB at 10^4), so fewer cycles are timed there (a budget of ~2e8 n^-2 cycles,
at least 5); the JSON lists the count of every point.
"""

from __future__ import annotations

import gc
import time
from dataclasses import replace
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from episodic_air.episodic.likelihood import sigma_vector
from episodic_air.episodic.matching import Chain, EventMatcher
from episodic_air.experiments.common import (
    Claim,
    Context,
    EpisodeData,
    FigureResult,
    config_for,
    derive_seed,
    loglog_slope,
    record_demonstration,
)
from episodic_air.experiments.registry import register
from episodic_air.robot import OBS_DIM

__all__ = ["SERIES", "build_chain", "run", "time_matching"]

SERIES = ("limited_total", "limited_sensor", "limited_motion", "full_total", "full_sensor", "full_motion")
PAPER_SIZES = list(range(20, 201, 10))
FIT_ASYMPTOTIC = (200, 10_000)
FIT_PAPER = (20, 200)
FIT_LIMITED_ONLY = (10_000, 1_000_000)


def build_chain(episodes: list[EpisodeData], n: int) -> tuple[np.ndarray, np.ndarray]:
    """The first n events of the episodes laid end to end (tiled as needed): (observations, behaviors)."""
    obs = np.concatenate([e.observations for e in episodes])
    beh = np.concatenate([e.behaviors for e in episodes])
    reps = -(-n // obs.shape[0])
    return np.ascontiguousarray(np.tile(obs, (reps, 1))[:n]), np.ascontiguousarray(np.tile(beh, reps)[:n])


def time_matching(
    matcher: EventMatcher, chain: Chain, streams: list[EpisodeData], cycles: int, repeats: int
) -> dict[str, list[float]]:
    """Time ``cycles`` matching updates for each of ``repeats`` streams (a fresh belief each repeat)."""
    matcher.track([chain])
    out: dict[str, list[float]] = {"total": [], "sensor": [], "motion": []}
    s0 = streams[0]
    matcher.update(s0.observations[0], int(s0.behaviors[0]))  # warm-up (caches, first-call costs)
    enabled = gc.isenabled()
    gc.disable()
    try:
        for r in range(repeats):
            s = streams[r % len(streams)]
            matcher.reset()
            for c in range(cycles):
                o, b = s.observations[c % len(s.behaviors)], int(s.behaviors[c % len(s.behaviors)])
                t0 = time.perf_counter()
                matcher.update(o, b)
                out["total"].append(time.perf_counter() - t0)
                out["sensor"].append(matcher.last_sensor_s)
                out["motion"].append(matcher.last_motion_s)
    finally:
        if enabled:
            gc.enable()
    return out


def _counts(n: int, mode: str, cycles: int, repeats: int, budget: float, floor: int) -> tuple[int, int]:
    """(cycles, repeats) for one point: the paper's 10 x 20, fewer for full transitions at large n."""
    if mode == "limited" or n <= 200:
        return cycles, repeats
    total = int(min(cycles * repeats, max(floor, budget / (n * n))))
    c = min(cycles, total)
    return c, max(1, total // c)


@register("fig7", "Event-matching time against episode size: limited vs full transitions", timing=True)
def run(ctx: Context) -> FigureResult:
    """Measure matching time per cycle at every size, limited and full; fit log-log slopes."""
    cycles, repeats = ctx.pick((10, 20), (5, 4), (2, 2))
    sizes = ctx.pick(PAPER_SIZES + [300, 500, 1000, 2000, 5000, 10_000],
                     PAPER_SIZES + [500, 1000, 2000, 5000, 10_000],
                     [20, 50, 100, 200, 400, 800])
    # Limited transitions only, further out: where the O(n) terms finally outweigh the overheads.
    limited_only = ctx.pick([30_000, 100_000, 300_000, 1_000_000], [100_000, 1_000_000], [])
    budget, floor = ctx.pick((2e8, 5), (2e7, 3), (1e6, 1))
    n_chain = ctx.pick(10, 4, 2)
    chain_seeds = [derive_seed(ctx.seed, 7, 0, k) for k in range(n_chain)]
    stream_seeds = [derive_seed(ctx.seed, 7, 1, r) for r in range(repeats)]
    recorded = ctx.runner.map(record_demonstration, chain_seeds + stream_seeds)
    chain_eps, streams = recorded[:n_chain], recorded[n_chain:]

    cfg = config_for("paper")
    sigma = sigma_vector(cfg.likelihood.sigma, OBS_DIM)
    points: list[dict[str, Any]] = []
    for n in sizes + limited_only:
        obs, beh = build_chain(chain_eps, n)
        chain = Chain(0, obs, beh)
        point: dict[str, Any] = {"n": n}
        for mode in ("limited", "full") if n in sizes else ("limited",):
            c, r = _counts(n, mode, cycles, repeats, budget, floor)
            m = EventMatcher(replace(cfg.matching, transitions=mode), sigma, backend="numpy",  # type: ignore[arg-type]
                             sensor=cfg.likelihood)
            t = time_matching(m, chain, streams, c, r)
            point[f"{mode}_measurements"] = len(t["total"])
            for part in ("total", "sensor", "motion"):
                point[f"{mode}_{part}"] = float(np.median(t[part]))
                point[f"{mode}_{part}_mean"] = float(np.mean(t[part]))
        nb = EventMatcher(replace(cfg.matching, transitions="limited"), sigma, backend="numba", sensor=cfg.likelihood)
        t = time_matching(nb, chain, streams, cycles, repeats)
        point["limited_total_numba"] = float(np.median(t["total"]))
        points.append(point)
        del chain, obs, beh

    def fit(lo: int, hi: int, key: str) -> float:
        sel = [p for p in points if lo <= p["n"] <= hi and key in p]
        return loglog_slope([p["n"] for p in sel], [p[key] for p in sel])

    slopes = {k: fit(*FIT_ASYMPTOTIC, k) for k in SERIES}
    slopes_paper = {k: fit(*FIT_PAPER, k) for k in SERIES}
    numba_slope = fit(*FIT_ASYMPTOTIC, "limited_total_numba")
    far = {k: fit(*FIT_LIMITED_ONLY, k) for k in ("limited_total", "limited_sensor", "limited_motion",
                                                   "limited_total_numba")} if limited_only else {}
    far_txt = (f"; {far['limited_total']:.2f} over 10^4..{max(limited_only):.0e} "
               f"(numba {far['limited_total_numba']:.2f})" if far else "")
    rng_txt = f"n = {FIT_ASYMPTOTIC[0]}..{max(sizes)}"
    claims = [
        Claim("full transitions: the matching time grows quadratically",
              f"log-log slope {slopes['full_total']:.2f} over {rng_txt} "
              f"({slopes_paper['full_total']:.2f} over 20..200)",
              bool(slopes["full_total"] >= 1.8)),
        Claim("full transitions: the motion model is quadratic",
              f"slope {slopes['full_motion']:.2f} over {rng_txt} ({slopes_paper['full_motion']:.2f} over 20..200)",
              bool(slopes["full_motion"] >= 1.8)),
        Claim("full transitions: the sensor model stays linear",
              f"slope {slopes['full_sensor']:.2f} over {rng_txt}",
              bool(slopes["full_sensor"] <= 1.2),
              "below 1: per-call overheads still dominate at these sizes (at most linear)"),
        Claim("limited transitions: the matching time grows only linearly, O(n)",
              f"slope {slopes['limited_total']:.2f} over {rng_txt} ({slopes_paper['limited_total']:.2f} over 20..200); "
              f"numba kernel {numba_slope:.2f}{far_txt}",
              bool(slopes["limited_total"] <= 1.2),
              "below 1: fixed per-cycle overheads (Python, numpy calls) dominate up to ~10^4 events"),
        Claim("limited transitions: sensor and motion models both linear",
              f"slopes {slopes['limited_sensor']:.2f} (sensor), {slopes['limited_motion']:.2f} (motion)",
              bool(slopes["limited_sensor"] <= 1.2 and slopes["limited_motion"] <= 1.2)),
    ]
    big = next(p for p in points if p["n"] == max(sizes))
    fitted = {
        "slopes": slopes,
        "slope_fit_range": [FIT_ASYMPTOTIC[0], max(sizes)],
        "slopes_paper_range": slopes_paper,
        "slope_paper_fit_range": list(FIT_PAPER),
        "limited_total_numba_slope": numba_slope,
        "slopes_limited_only_range": far,
        "limited_only_sizes": limited_only,
        "at_largest_n": {"n": big["n"], "limited_total_s": big["limited_total"], "full_total_s": big["full_total"],
                         "speedup": big["full_total"] / big["limited_total"]},
        "at_200": next(({"limited_total_s": p["limited_total"], "full_total_s": p["full_total"]}
                        for p in points if p["n"] == 200), None),
    }
    return FigureResult(
        name="fig7",
        title="Event-matching time against episode size: limited vs full transitions",
        settings={"sizes": sizes, "cycles": cycles, "repeats": repeats, "full_budget_n2_cycles": budget,
                  "full_min_cycles": floor, "matching": "paper preset, backend numpy (numba line: agent default)",
                  "chain_demonstrations": n_chain, "chain_seeds": chain_seeds, "stream_seeds": stream_seeds,
                  "statistic": "median per point", "timing": "in-process, one at a time, gc disabled"},
        data={"points": points, "chain_events_per_demonstration": [int(e.behaviors.size) for e in chain_eps]},
        fitted=fitted,
        claims=claims,
        figure=_figure(points, slopes, rng_txt),
    )


def _figure(points: list[dict[str, Any]], slopes: dict[str, float], rng_txt: str) -> Any:
    fig = Figure(figsize=(12, 4.8), dpi=100)
    FigureCanvasAgg(fig)
    n = np.array([p["n"] for p in points])
    styles = {"total": "-", "sensor": "--", "motion": ":"}
    colours = {"limited": "#1f77b4", "full": "#d62728"}
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    paper = n <= 200
    for mode in ("limited", "full"):
        for part, ls in styles.items():
            y = np.array([p.get(f"{mode}_{part}", np.nan) for p in points]) * 1e3
            ax1.plot(n[paper], y[paper], ls, color=colours[mode], marker=".", label=f"{mode} {part}")
            ax2.loglog(n, y, ls, color=colours[mode], marker=".",
                       label=f"{mode} {part} (slope {slopes[f'{mode}_{part}']:.2f})")
    nb = np.array([p["limited_total_numba"] for p in points]) * 1e3
    ax2.loglog(n, nb, "-", color="#2ca02c", marker=".", label="limited total, numba kernel")
    ax1.set_title("Fig 7 (the paper's axis): median ms per matching cycle")
    ax1.set_xlabel("events in the episode")
    ax1.set_ylabel("ms per cycle")
    ax1.legend(fontsize=7)
    ax2.set_title(f"extended to {int(n.max())} events (log-log; slopes fitted over {rng_txt};\n"
                  "beyond 10^4 limited only)", fontsize=9)
    ax2.set_xlabel("events in the episode")
    ax2.legend(fontsize=6)
    fig.tight_layout()
    return fig
