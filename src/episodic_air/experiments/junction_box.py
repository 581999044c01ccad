"""The ``perturbed`` trials whose box stands in a side hallway's mouth, with a grid over the sensor model.

``python -m episodic_air.experiments.junction_box --trials 20 --first-seed 100 --outlier 0,0.05,0.18
--out docs/tuning/outlier.json``

``evaluate``'s ``perturbed`` world puts an unseen 0.4 m box between two doors passed on the route
(:mod:`~episodic_air.evaluation.conditions`). Where one of those stretches holds a junction, the box
can stand in the mouth of the side hallway, on its side of the main one. Then the branch shows
through the gaps beside the box like a door, the robot swerves past the box, and its sonars read as
if it stood further on; under the Gaussian sensor model the belief left the junction a door ahead.
Such trials are about one in ten of ``perturbed``'s, too few for a
20-trial run to measure, so this experiment draws them on purpose:

1. from ``--first-seed`` up, keep the seeds whose ``perturbed`` box (:func:`make_trial` on the main
   route) stands within the x-span (or y-span) of a hallway that meets the box's hallway from the
   side the box is on (:func:`in_side_mouth`), until ``--trials`` are found;
2. run AIR (the default configuration with ``likelihood.outlier`` = each value of ``--outlier``) on
   those seeds under ``perturbed``, and also on the first ``--trials`` seeds from ``--first-seed``
   under ``nominal`` and ``kidnapped``, through ``evaluate``'s own trial code
   (:func:`~episodic_air.evaluation.trial.run_trial`);
3. write per value and condition the successes, trials and Wilson 95 % interval, and the seeds.

These are tuning seeds: the value adopted in the default was chosen here, never on ``evaluate``'s
reported range.

``--near X,Y[,R]`` draws the trials whose box stands within R m (default 0.5) of (X, Y) instead, for
any other placement that a run's failures point at (:func:`box_near`); ``--conditions`` picks which
of the three groups run (``perturbed`` alone: the drawn boxes only).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from episodic_air.arg_types import nonneg_int, positive_int
from episodic_air.config import default_config
from episodic_air.evaluation.conditions import make_trial
from episodic_air.evaluation.spec import EvaluationSpec
from episodic_air.evaluation.stats import wilson_ci95
from episodic_air.evaluation.trial import run_trial
from episodic_air.experiments.runner import make_runner
from episodic_air.world.maps import Hallway, Obstacle, OfficeMap

__all__ = ["box_near", "in_side_mouth", "junction_box_seeds", "main"]


def in_side_mouth(office: OfficeMap, box: Obstacle) -> bool:
    """Does ``box`` stand in the mouth of a hallway that meets its own from the side it stands on?"""
    x, y = box.center
    here = [h for h in office.hallways if h.xmin <= x <= h.xmax and h.ymin <= y <= h.ymax]
    for own in here:
        along_x = own.xmax - own.xmin >= own.ymax - own.ymin
        mid = (own.ymin + own.ymax) / 2 if along_x else (own.xmin + own.xmax) / 2
        side = (y if along_x else x) - mid
        for other in office.hallways:
            if other is own or side == 0.0:
                continue
            if _meets_from(own, other, along_x, side > 0) and _spans(other, x if along_x else y, along_x):
                return True
    return False


def _meets_from(own: Hallway, other: Hallway, along_x: bool, positive: bool) -> bool:
    """Does ``other`` start at ``own``'s wall on the positive (or negative) side, across its axis?"""
    eps = 1e-6
    if along_x:
        return abs(other.ymin - own.ymax) < eps if positive else abs(other.ymax - own.ymin) < eps
    return abs(other.xmin - own.xmax) < eps if positive else abs(other.xmax - own.xmin) < eps


def _spans(other: Hallway, at: float, along_x: bool) -> bool:
    return other.xmin <= at <= other.xmax if along_x else other.ymin <= at <= other.ymax


NEAR_RADIUS_M = 0.5
"""How near (m) a box's centre must stand to ``--near``'s point when no radius is given."""


def box_near(x: float, y: float, radius: float = NEAR_RADIUS_M) -> Callable[[OfficeMap, Obstacle], bool]:
    """A box test: does the box's centre stand within ``radius`` m of (``x``, ``y``)?"""
    return lambda office, box: (box.center[0] - x) ** 2 + (box.center[1] - y) ** 2 <= radius * radius


def junction_box_seeds(office: OfficeMap, start_room: int, goal_room: int, first_seed: int, count: int,
                       limit: int = 100_000,
                       keep: Callable[[OfficeMap, Obstacle], bool] = in_side_mouth) -> list[int]:
    """The first ``count`` seeds from ``first_seed`` whose ``perturbed`` box passes ``keep`` (by
    default: it stands in a side hallway's mouth)."""
    out: list[int] = []
    seed = first_seed
    while len(out) < count and seed < first_seed + limit:
        trial = make_trial(office, start_room, goal_room, seed, "perturbed")
        if any(keep(office, b) for b in trial.obstacles):
            out.append(seed)
        seed += 1
    return out


def _one(args: tuple[int, EvaluationSpec]) -> tuple[int, bool]:
    seed, spec = args
    rows = run_trial(seed, spec)
    return seed, all(r["success"] for r in rows)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m episodic_air.experiments.junction_box",
                                description=(__doc__ or "").split("\n")[0])
    p.add_argument("--trials", type=positive_int, default=20, help="trials per condition (default 20)")
    p.add_argument("--first-seed", type=nonneg_int, default=100,
                   help="the first seed looked at (default 100: tuning seeds)")
    p.add_argument("--outlier", default="0,0.05,0.18", help="likelihood.outlier values, comma-separated")
    p.add_argument("--near", default=None, metavar="X,Y[,R]",
                   help="draw the boxes within R m (default 0.5) of (X, Y) instead of those in a side hallway's mouth")
    p.add_argument("--conditions", default="perturbed,nominal,kidnapped",
                   help="which groups run, comma-separated (default all three)")
    p.add_argument("--workers", type=positive_int, default=2)
    p.add_argument("--out", default="docs/tuning/outlier.json")
    argv = list(sys.argv[1:] if argv is None else argv)
    a = p.parse_args(argv)
    values = [float(v) for v in a.outlier.split(",")]
    base = EvaluationSpec(controllers=("air",))
    office, route = base.main_route()
    start_room, goal_room = route.start_room, route.goal_room
    keep: Callable[[OfficeMap, Obstacle], bool] = in_side_mouth
    where = "box in a side hallway's mouth"
    if a.near is not None:
        try:
            near = [float(v) for v in a.near.split(",")]
            if len(near) not in (2, 3) or (len(near) == 3 and near[2] <= 0.0):
                raise ValueError
        except ValueError:
            p.error(f"--near: expected X,Y or X,Y,R (metres, R > 0), got {a.near!r}")
        x, y, radius = (*near, NEAR_RADIUS_M)[:3]
        keep = box_near(x, y, radius)
        where = f"box within {radius:g} m of ({x:g}, {y:g})"
    wanted = a.conditions.split(",")
    unknown = sorted(set(wanted) - {"perturbed", "nominal", "kidnapped"})
    if unknown:
        p.error(f"--conditions: expected perturbed, nominal or kidnapped, got {', '.join(unknown)}")
    seeds: dict[str, list[int]] = {}
    if "perturbed" in wanted:
        seeds[f"perturbed ({where})"] = junction_box_seeds(office, start_room, goal_room, a.first_seed, a.trials,
                                                           keep=keep)
    for cond in ("nominal", "kidnapped"):
        if cond in wanted:
            seeds[cond] = list(range(a.first_seed, a.first_seed + a.trials))
    t0 = time.perf_counter()
    results: list[dict[str, Any]] = []
    runner = make_runner(a.workers)  # one-thread workers, as evaluate's
    for w in values:
        config = default_config().with_(likelihood__outlier=w)
        for label, group in seeds.items():
            cond = label.split(" ")[0]
            spec = base._replace(conditions=(cond,), config=config)
            done = runner.map(_one, [(s, spec) for s in group])
            ok = sum(1 for _, good in done if good)
            lo, hi = wilson_ci95(ok, len(done))
            results.append({"outlier": w, "condition": label, "success": ok, "trials": len(done),
                            "ci95": [round(100 * lo), round(100 * hi)],
                            "failed_seeds": [s for s, good in done if not good]})
            print(f"junction_box: outlier {w}: {label}: {ok}/{len(done)} [{round(100 * lo)}, {round(100 * hi)}]",
                  flush=True)
    out = {"command": "python -m episodic_air.experiments.junction_box " + " ".join(argv),
           "route": [start_room, goal_room], "seeds": seeds, "results": results,
           "wall_s": round(time.perf_counter() - t0, 1)}
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
