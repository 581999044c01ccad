"""Figure 2: the TD(lambda) prediction error along a corridor pass, and where events are sampled.

The paper: "Each tip of the spikes represents the occurrence of an event, and it shows how events
are clustered around salient features of the environment such as open doors and a corridor
junction." We drive Room 8 -> Room 2 with the demonstrator (ground-truth switching, no AIR),
feed every tick to the event sampler (Eq 6-8) of a configuration, and record the RMS error and
the sampled events with the robot's true pose.

Events forced at the operator's switches (what a recorded demonstration adds) are left out here:
the operator switches at doors, so they would put events at doors by construction. The sampler's
own departures (heartbeat, refractory gap in ``default``) stay in; heartbeat events are counted
apart, with the median number of ticks since the event before each (the clock's period, measured).
Three configurations: ``paper`` (Eq 8), ``default`` (Eq 8 peaks, refractory gap, heartbeat) and
``salient`` (the noise-adaptive ``robust_peak`` test, no heartbeat); ``salient`` runs on the same
seeds as ``default`` (a paired comparison). The events of a full demonstration (operator's switches
forced in, what memory stores) are counted apart on the noisy seeds.

The measure, on the corridor part of the pass (the robot on hallway floor): the fraction of
events within 1.5 m of an open door or of the junction, against the fraction of the path length
there (what events spread evenly along the path would give), with a one-sided binomial test.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from scipy import stats

from episodic_air.agent import AIRAgent
from episodic_air.episodic.sampling import EventSampler
from episodic_air.experimental import event_test
from episodic_air.experiments.common import (
    ROUTE,
    Claim,
    Context,
    FigureResult,
    config_for,
    derive_seed,
    make_sim,
    start_for,
)
from episodic_air.experiments.registry import register
from episodic_air.memory import EpisodicMemory
from episodic_air.robot import OBS_DIM
from episodic_air.routes import load_route
from episodic_air.world.maps import OfficeMap, load_map
from episodic_air.world.noisy import NOISE_DROPOUT, NOISE_SIGMA
from episodic_air.world.render import draw_map, draw_path

__all__ = ["PassTask", "corridor_pass", "run", "salient_points"]

RADIUS_M = 1.5
CONDITIONS = [("paper", False), ("paper", True), ("default", False), ("default", True),
              ("salient", False), ("salient", True)]
SEED_STREAM = {"paper": 0, "default": 2, "salient": 2}
"""Seed stream of each configuration (+1 when noisy): ``salient`` shares ``default``'s seeds."""


@dataclass(frozen=True)
class PassTask:
    """One corridor pass: a configuration's sampler, noise-free or noisy sonar, a seed."""

    config: str
    noisy: bool
    seed: int
    time_limit_s: float = 300.0


def salient_points(office: OfficeMap) -> dict[str, tuple[float, float]]:
    """Door centres of the rooms off the hallways, and the junctions (midpoint of the edge two hallways share)."""
    pts = {f"door{n}": r.door.center for n, r in office.rooms.items()}
    hs = office.hallways
    for i in range(len(hs)):
        for j in range(i + 1, len(hs)):
            a, b = hs[i], hs[j]
            x0, x1 = max(a.xmin, b.xmin), min(a.xmax, b.xmax)
            y0, y1 = max(a.ymin, b.ymin), min(a.ymax, b.ymax)
            if x0 <= x1 and y0 <= y1:
                pts[f"junction_{a.name}_{b.name}"] = ((x0 + x1) / 2.0, (y0 + y1) / 2.0)
    return pts


def corridor_pass(task: PassTask) -> dict[str, Any]:
    """A demonstration of the route (the operator's planned run, as every lesson is recorded); per tick
    the pose, and the RMS error (Eq 8) and events of the task's sampler fed the run's readings.

    A pure function of the task (its seed fixes the noise and the start pose). The operator's switches
    are not fed to the sampler (they would force events wherever the operator switched);
    ``demonstration_events`` is what the demonstration stored, switches included.
    """
    route = load_route(ROUTE)
    office = load_map(route.map)
    cfg = config_for(task.config)
    sim = make_sim(office, task.seed, task.noisy)
    agent = AIRAgent(EpisodicMemory(OBS_DIM), office, route.goal_room, cfg)
    start = start_for(office, route.start_room, task.seed)
    rec = agent.demonstrate(sim, route, start, time_limit_s=task.time_limit_s)
    sampler = EventSampler(cfg.sampling, OBS_DIM, event_test(cfg.experimental))  # salient: robust_peak
    poses = [rec.start_pose, *rec.poses]  # reading t was taken at the pose before tick t
    xs, ys, rms = [], [], []
    events: list[tuple[int, str]] = []
    for t, obs in enumerate(rec.readings):
        xs.append(float(poses[t][0]))
        ys.append(float(poses[t][1]))
        s = sampler.update(np.asarray(obs, dtype=np.float64))
        rms.append(sampler.last_rms)
        if s is not None:
            events.append((s.tick, s.reason))
    return {
        "task": {"config": task.config, "noisy": task.noisy, "seed": task.seed},
        "x": xs,
        "y": ys,
        "rms": rms,
        "event_ticks": [e[0] for e in events],
        "event_reasons": [e[1] for e in events],
        "reached": bool(rec.success),
        "demonstration_events": int(rec.log.events),
    }


def _near(x: np.ndarray, y: np.ndarray, pts: dict[str, tuple[float, float]]) -> np.ndarray:
    p = np.array(list(pts.values()))
    d = np.hypot(x[:, None] - p[None, :, 0], y[:, None] - p[None, :, 1]).min(axis=1)
    return np.asarray(d <= RADIUS_M)


def _analyse(res: dict[str, Any], office: OfficeMap, pts: dict[str, tuple[float, float]]) -> dict[str, Any]:
    x, y = np.asarray(res["x"]), np.asarray(res["y"])
    hall = np.array([office.in_hallway(a, b) for a, b in zip(x, y, strict=True)])
    near = _near(x, y, pts)
    seg = np.hypot(np.diff(x), np.diff(y))
    mx, my = (x[1:] + x[:-1]) / 2, (y[1:] + y[:-1]) / 2
    seg_hall = np.array([office.in_hallway(a, b) for a, b in zip(mx, my, strict=True)])
    seg_near = _near(mx, my, pts)
    length = float(seg[seg_hall].sum())
    near_len = float(seg[seg_hall & seg_near].sum())
    ticks = np.asarray(res["event_ticks"], dtype=int)
    reasons = np.asarray(res["event_reasons"])
    in_h = hall[ticks] if ticks.size else np.zeros(0, bool)
    gaps = np.diff(ticks)  # ticks since the event before, for every event but the first
    out: dict[str, Any] = {"hallway_path_m": length, "path_fraction_near": near_len / length if length else 0.0,
                           "events_pass": int(ticks.size), "events_pass_heartbeat": int((reasons == "heartbeat").sum()),
                           "heartbeat_gaps": [int(g) for g in gaps[reasons[1:] == "heartbeat"]]}
    for label, mask in (("all", np.ones(ticks.size, bool)), ("peak", reasons == "peak")):
        sel = ticks[mask & in_h]
        k = int(near[sel].sum())
        out[f"events_{label}"] = int(sel.size)
        out[f"events_{label}_near"] = k
    return out


def _pooled(rows: list[dict[str, Any]], label: str) -> dict[str, float]:
    n = sum(r[f"events_{label}"] for r in rows)
    k = sum(r[f"events_{label}_near"] for r in rows)
    length = sum(r["hallway_path_m"] for r in rows)
    base = sum(r["path_fraction_near"] * r["hallway_path_m"] for r in rows) / length
    frac = k / n if n else float("nan")
    p = float(stats.binomtest(k, n, base, alternative="greater").pvalue) if n else float("nan")
    out = {"events": n, "events_near": k, "event_fraction_near": frac, "path_fraction_near": base,
           "enrichment": frac / base if n else float("nan"), "p_binomial_greater": p}
    if label == "all":
        total = sum(r["events_pass"] for r in rows)
        gaps = [g for r in rows for g in r["heartbeat_gaps"]]
        out.update(events_per_pass=total / len(rows),
                   heartbeat_fraction=sum(r["events_pass_heartbeat"] for r in rows) / total if total else 0.0,
                   heartbeat_gap_ticks_median=float(np.median(gaps)) if gaps else float("nan"))
    return out


@register("fig2", "TD(lambda) prediction error along a corridor pass; where events fall")
def run(ctx: Context) -> FigureResult:
    """Corridor passes for paper/default x noise-free/noisy sonar; event clustering at doors."""
    seeds = ctx.pick(5, 2, 1)
    tasks = [PassTask(c, noisy, derive_seed(ctx.seed, 2, SEED_STREAM[c] + noisy, k))
             for c, noisy in CONDITIONS for k in range(seeds)]
    results = ctx.runner.map(corridor_pass, tasks)
    per_demo: dict[str, list[int]] = {}
    for t, r in zip(tasks, results, strict=True):
        n = r.pop("demonstration_events")  # the events the pass's demonstration stored (noisy passes reported)
        if t.noisy:
            per_demo.setdefault(t.config, []).append(n)
    office = load_map(load_route(ROUTE).map)
    pts = salient_points(office)
    fitted: dict[str, Any] = {}
    per_run: list[dict[str, Any]] = []
    for i, (c, noisy) in enumerate(CONDITIONS):
        key = f"{c}_{'noisy' if noisy else 'noise_free'}"
        rows = [_analyse(r, office, pts) for r in results[i * seeds : (i + 1) * seeds]]
        per_run.extend({**r, "condition": key} for r in rows)
        fitted[key] = {"all_events": _pooled(rows, "all"), "peak_events": _pooled(rows, "peak")}
        if noisy:
            fitted[key]["demonstration_events"] = {"per_demonstration": per_demo[c],
                                                   "mean": float(np.mean(per_demo[c]))}

    claims = []
    for (_c, noisy), (key, f) in zip(CONDITIONS, fitted.items(), strict=True):
        a = f["all_events"]
        holds = bool(a["event_fraction_near"] > a["path_fraction_near"] and a["p_binomial_greater"] < 0.05)
        pk = f["peak_events"]
        hb = (f"; {a['heartbeat_fraction']:.0%} of the pass's events are heartbeats (median "
              f"{a['heartbeat_gap_ticks_median']:.0f} ticks after the event before)" if a["heartbeat_fraction"] else
              "; no heartbeat events")
        demo = f"; {f['demonstration_events']['mean']:.0f} events per demonstration" if noisy else ""
        claims.append(Claim(
            f"events cluster at open doors and the junction ({key.replace('_', ' ')})",
            f"{a['event_fraction_near']:.2f} of {a['events']} corridor events within {RADIUS_M} m vs "
            f"{a['path_fraction_near']:.2f} of the path (x{a['enrichment']:.2f}, one-sided binomial "
            f"p = {a['p_binomial_greater']:.2g}); detector events alone: {pk['event_fraction_near']:.2f} of "
            f"{pk['events']}{hb}{demo}",
            holds,
            "" if holds else "events are not significantly more frequent near doors than the path is"
            + ("; the heartbeat samples by the clock" if a["heartbeat_fraction"] > 0.5
               else "; sonar noise fires Eq 8 peaks everywhere" if noisy else ""),
        ))
    fig = _figure(results, seeds, office, pts)
    return FigureResult(
        name="fig2",
        title="TD(lambda) prediction error along a corridor pass; where events fall",
        settings={"route": ROUTE, "conditions": [f"{c}/{'noisy' if n else 'noise-free'}" for c, n in CONDITIONS],
                  "seeds_per_condition": seeds, "seeds": [t.seed for t in tasks], "radius_m": RADIUS_M,
                  "noise": {"sonar_noise_sigma": NOISE_SIGMA, "dropout_prob": NOISE_DROPOUT},
                  "salient_points": {k: list(v) for k, v in pts.items()},
                  "forced_switch_events": "excluded"},
        data={"per_run": per_run, "first_pass": {k: results[i * seeds] for i, k in enumerate(fitted)}},
        fitted=fitted,
        claims=claims,
        figure=fig,
        notes=["Corridor part only (robot on hallway floor). The base rate is high because the office's doors are "
               "4 m apart: a third to a half of the corridor is within 1.5 m of a door or the junction.",
               "`salient` is not the default: it samples where the world changes, but AIR drives worse on its events "
               "(docs/experimental.md)."],
    )


def _figure(results: list[dict[str, Any]], seeds: int, office: OfficeMap, pts: dict[str, tuple[float, float]]) -> Any:
    fig = Figure(figsize=(12, 17), dpi=100)
    FigureCanvasAgg(fig)
    gs = fig.add_gridspec(1 + len(CONDITIONS), 1, height_ratios=[1.3] + [1] * len(CONDITIONS))
    ax_map = fig.add_subplot(gs[0])
    draw_map(ax_map, office)
    x0, _y0, x1, _y1 = office.bounds
    first = results[0]
    draw_path(ax_map, np.column_stack([first["x"], first["y"]]), color="#1f77b4", label="paper, noise-free")
    ev = np.asarray(first["event_ticks"], dtype=int)
    ax_map.scatter(np.asarray(first["x"])[ev], np.asarray(first["y"])[ev], s=10, color="black", zorder=6)
    for p in pts.values():
        ax_map.add_patch(_circle(p))
    for txt in ax_map.texts:
        txt.set_clip_on(True)  # room labels off the strip (Rooms 9, 10)
    ax_map.set_xlim(x0, x1)
    ax_map.set_ylim(-1.5, 5.5)
    ax_map.set_aspect("equal")
    ax_map.set_axis_off()
    ax_map.set_title("Fig 2: the corridor pass Room 8 -> Room 2 (events: black dots; 1.5 m around doors/junction: "
                     "green)")
    for row, (c, noisy) in enumerate(CONDITIONS):
        res = results[row * seeds]
        ax = fig.add_subplot(gs[row + 1], sharex=ax_map)
        x, y, rms = np.asarray(res["x"]), np.asarray(res["y"]), np.asarray(res["rms"])
        hall = np.array([office.in_hallway(a, b) for a, b in zip(x, y, strict=True)])
        near = _near(x, y, pts)
        ax.fill_between(x, 0, 1, where=near & hall, color="#4a9a4a", alpha=0.15, transform=ax.get_xaxis_transform(),
                        step="mid", linewidth=0)
        xm = np.where(hall, x, np.nan)
        ax.plot(xm, rms, color="#555555", linewidth=0.7)
        ticks = np.asarray(res["event_ticks"], dtype=int)
        reasons = np.asarray(res["event_reasons"])
        for reason, colour in (("peak", "#d62728"), ("heartbeat", "#ff9f40")):
            sel = ticks[(reasons == reason) & hall[ticks]] if ticks.size else ticks
            if sel.size:
                ax.scatter(x[sel], rms[sel], s=9, color=colour, zorder=5, label=f"event ({reason})")
        ax.set_ylabel("RMS error")
        ax.set_title(f"{c} config, {'noisy' if noisy else 'noise-free'} sonar", fontsize=9)
        ax.legend(loc="upper left", fontsize=7)
        ax.set_xlim(x0, x1)
        ax.tick_params(labelbottom=row == len(CONDITIONS) - 1)
    fig.axes[-1].set_xlabel("x (m) along the hallway (the robot drives right to left)")
    fig.tight_layout()
    return fig


def _circle(p: tuple[float, float]) -> Any:
    from matplotlib.patches import Circle

    return Circle(p, RADIUS_M, facecolor="#4a9a4a", alpha=0.12, edgecolor="none", zorder=1)
