"""`episodic-air evaluate`: every controller on the same seeds, demonstrations and conditions.

Writes ``evaluation.json``::

    {"settings": {..., "controllers": {NAME: effective configuration}}, "conditions": {COND:
      {"controllers": {NAME: {"trials", "successes", "success_rate", "success_ci95", "path_ratio_mean",
      "path_ratio_ci95", "time_s_mean", "time_s_ci95", "matching_us_median", "act_us_median"}}}},
     "trials": [...]}

and ``evaluation.png``. :func:`evaluate` runs one :class:`~episodic_air.evaluation.spec.EvaluationSpec`
(what the command line's options build). A trial (one seed) records its demonstrations once and runs
every controller under every condition (:mod:`episodic_air.evaluation.trial`); trials run on a
process pool or Ray (``--ray-address``), each a pure function of its seed, so the runner does not
change the results.
Path ratio = ground-truth path length over the shortest collision-free path from where the leg
started (successful legs only); time = simulated seconds to the goal (successful legs only);
matching time = the median over all event-matching cycles. Under ``errands`` every leg is a row.
The ``conditions`` block is a pure function of the ``trials`` rows (:func:`summarise`), so
``python -m episodic_air.evaluation.resummarise FILE`` rewrites it, and the picture, from the stored rows.
"""

from __future__ import annotations

import json
import statistics
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.errand_plan import check_plan
from episodic_air.evaluation.building_trials import TUNING_NOTE
from episodic_air.evaluation.conditions import ALL_CONDITIONS
from episodic_air.evaluation.controllers import CONTROLLERS, effective_config
from episodic_air.evaluation.picture import plot
from episodic_air.evaluation.spec import EvaluationSpec
from episodic_air.evaluation.stats import (
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    MIN_SUCCESSES_FOR_CI,
    bootstrap_mean_ci95,
    wilson_ci95,
)
from episodic_air.evaluation.trial import trial_rows
from episodic_air.experiments.runner import RayRunner, make_runner
from episodic_air.progress import Progress
from episodic_air.world.noisy import NOISE_DROPOUT, NOISE_SIGMA
from episodic_air.world.shortest_path import shortest_path

__all__ = ["INTERVALS_NOTE", "evaluate", "plot", "summarise"]


def summarise(trials: Sequence[dict[str, Any]], seed: int = BOOTSTRAP_SEED) -> dict[str, Any]:
    """The per-condition, per-controller figures of ``evaluation.json`` (a row is one leg).

    Per controller and condition: ``trials`` (rows), ``successes``, ``success_rate`` and its Wilson 95 %
    interval ``success_ci95``; over the successful rows only, ``path_ratio_mean`` (the arithmetic mean of
    path length / shortest path) and ``time_s_mean`` (seconds to the goal), each with a percentile-bootstrap
    95 % interval of that mean, ``path_ratio_ci95`` and ``time_s_ci95``
    (:func:`~episodic_air.evaluation.stats.bootstrap_mean_ci95`: inside the range of the successes' own
    values, so never below 1 when every ratio is >= 1, never below 0 for times). An interval is ``None``
    (``null``) with fewer than 5 successes (the mean is still given from 1 success on, ``None`` from 0);
    ``matching_us_median`` and ``act_us_median`` are medians over every row that timed them. Each cell
    resamples with a generator seeded with ``seed``, so the summary is a pure function of ``trials`` and
    ``seed``.
    """
    out: dict[str, Any] = {}
    for cond in dict.fromkeys(t["condition"] for t in trials):
        ctl: dict[str, Any] = {}
        for name in dict.fromkeys(t["controller"] for t in trials):
            rows = [t for t in trials if t["condition"] == cond and t["controller"] == name]
            if not rows:
                continue
            ok = [t for t in rows if t["success"]]
            ratios = [t["path_length_m"] / t["shortest_path_m"] for t in ok]
            times = [t["time_s"] for t in ok]
            ratio_ci = bootstrap_mean_ci95(ratios, np.random.default_rng(seed))
            time_ci = bootstrap_mean_ci95(times, np.random.default_rng(seed))
            match = [t["matching_us_median"] for t in rows if t["matching_us_median"] is not None]
            act = [t["act_us_median"] for t in rows if t.get("act_us_median") is not None]
            ctl[name] = {
                "trials": len(rows),
                "successes": len(ok),
                "success_rate": len(ok) / len(rows),
                "success_ci95": list(wilson_ci95(len(ok), len(rows))),
                "path_ratio_mean": float(np.mean(ratios)) if ratios else None,
                "path_ratio_ci95": None if ratio_ci is None else list(ratio_ci),
                "time_s_mean": float(np.mean(times)) if times else None,
                "time_s_ci95": None if time_ci is None else list(time_ci),
                "matching_us_median": statistics.median(match) if match else None,
                "act_us_median": statistics.median(act) if act else None,
            }
            if any("topology" in t for t in rows):
                ctl[name]["by_topology"] = _by_topology(rows)
        out[cond] = {"controllers": ctl}
    return out


#: How ``evaluation.json`` states its intervals (its ``settings.intervals``).
INTERVALS_NOTE = (f"success_ci95: Wilson score 95 %; path_ratio_ci95 and time_s_ci95: percentile bootstrap 95 % "
                  f"of the mean over the successes ({BOOTSTRAP_RESAMPLES} resamples, seed {BOOTSTRAP_SEED}), "
                  f"null with fewer than {MIN_SUCCESSES_FOR_CI} successes")


def _by_topology(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Successes of ``rows`` (generated buildings) per hallway topology, with Wilson 95 % intervals."""
    out = {}
    for topo in sorted({str(t.get("topology")) for t in rows}):
        sub = [t for t in rows if str(t.get("topology")) == topo]
        ok = sum(bool(t["success"]) for t in sub)
        out[topo] = {"trials": len(sub), "successes": ok, "success_ci95": list(wilson_ci95(ok, len(sub)))}
    return out


def evaluate(spec: EvaluationSpec, out: Path, *, workers: int = 2, ray_address: str | None = None,
             progress: bool = True) -> dict[str, Any]:
    """Run ``spec`` and write ``evaluation.json`` and ``evaluation.png`` into ``out``.

    The trials run in-process (``workers`` 1), on a process pool of ``workers`` or on Ray (``ray_address``);
    each is a pure function of its seed and ``spec``, so the runner changes no result.
    """
    for c in spec.controllers:
        if c not in CONTROLLERS:
            raise ValueError(f"--controllers: unknown controller {c!r} (known: {', '.join(CONTROLLERS.names())})")
    for c in spec.conditions:
        if c not in ALL_CONDITIONS:
            raise ValueError(f"--conditions: unknown condition {c!r} (known: {', '.join(ALL_CONDITIONS)})")
    if spec.first_building is None:
        office, route = spec.main_route()
        if spec.drives_errands:
            check_plan(office, spec.errands_plan, "--errands-plan")
        floor: float | None = shortest_path(office, route.start_room, route.goal_room).length
        planned = spec.planned
        where = route.name if planned is None else f"planned {planned[0]}: {planned[1]} -> {planned[2]}"
    else:
        floor, buildings = None, spec.buildings
        assert buildings is not None
        where = (f"generated buildings {buildings.start}..{buildings.stop - 1}: each trial its own building, room pair "
                 "and errand plan")
    runner = make_runner(workers, ray_address)
    tasks = [(s, spec) for s in spec.seeds]
    # Trials in blocks of the runner's width, so that progress is seen; each trial is a pure function of
    # its seed, so the blocks change no result.
    block = max(1, int(getattr(runner, "workers", len(tasks))))
    rows: list[dict[str, Any]] = []
    try:
        with Progress(spec.trials, "evaluate", "trials", enabled=progress) as bar:
            for i in range(0, len(tasks), block):
                for trial in runner.map(trial_rows, tasks[i:i + block]):
                    rows.extend(trial)
                bar.update(len(tasks[i:i + block]), note=_so_far(rows))
    finally:
        if isinstance(runner, RayRunner):
            runner.shutdown()
    configs = {c: (None if (cfg := effective_config(c, spec.config)) is None else asdict(cfg))
               for c in spec.controllers}
    configs.update({name: asdict(cfg) for name, cfg in spec.variants})
    settings: dict[str, Any] = {"trials": spec.trials, "first_seed": spec.first_seed, "demonstrations": spec.demos,
                     "route": where, "shortest_path_m": floor, "sonar_noise_sigma_m": NOISE_SIGMA,
                     "dropout_prob": NOISE_DROPOUT,
                     "start_jitter": "+-0.3 m, +-15 deg", "perturbed": "0.4 m box in the hallway, speed x0.7-1.3",
                     "kidnapped": "a pose on the route's hallway centre line, facing along it",
                     "errands_plan": (list(spec.errands_plan) if spec.drives_errands and spec.first_building is None
                                      else "4-5 rooms drawn from each building's seed" if spec.drives_errands
                                      else None),
                     "time_limit_s": spec.time_limit_s, "runner": runner.describe(), "intervals": INTERVALS_NOTE,
                     "config": "default" if spec.config is None else "from --config",
                     "controllers": configs, "peers": _peer_settings(rows)}
    if spec.buildings is not None:
        settings["buildings"] = {"first": spec.buildings.start, "count": len(spec.buildings),
                                 "seed_policy": TUNING_NOTE}
    result: dict[str, Any] = {"settings": settings, "conditions": summarise(rows), "trials": rows}
    if spec.buildings is not None:
        result["buildings"] = _building_facts(spec.buildings)
    out.mkdir(parents=True, exist_ok=True)
    (out / "evaluation.json").write_text(json.dumps(result, indent=2) + "\n")
    plot(result, out / "evaluation.png")
    return result


def _building_facts(seeds: range) -> dict[str, Any]:
    """Each trial's building by seed: its facts (:func:`episodic_air.buildings.building_facts`)."""
    from episodic_air.buildings import building_facts
    from episodic_air.evaluation.building_trials import building

    return {str(s): building_facts(building(s)) for s in seeds}


def _so_far(rows: Sequence[dict[str, Any]]) -> str:
    """One progress line: each condition's successes so far, per controller."""
    parts = []
    for cond in dict.fromkeys(t["condition"] for t in rows):
        mine = [t for t in rows if t["condition"] == cond]
        ctl = ", ".join(f"{n} {sum(bool(t['success']) for t in mine if t['controller'] == n)}/"
                        f"{sum(t['controller'] == n for t in mine)}"
                        for n in dict.fromkeys(t["controller"] for t in mine))
        parts.append(f"{cond}: {ctl}")
    return "; ".join(parts)


def _peer_settings(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The effective settings each peer reported (its first trial's), by controller name."""
    out: dict[str, Any] = {}
    for r in rows:
        if r.get("controller_config") is not None:
            out.setdefault(r["controller"], r["controller_config"])
    return out
