"""AIR's own drives filling its memory: does a configuration keep driving once its runs are recalled?

``python -m episodic_air.experiments.growing_memory --repeats 16 --drives 30 [--variant NAME=CONFIG]
--out FILE.json``

The repetitions of the history experiments (:func:`~episodic_air.experiments.history.history_repetition`,
capped history, K = 5): five demonstrations of Room 8 -> Room 2 in a fresh memory, then ``drives``
drives, each appended to memory as the agent always does -- so from the sixth drive on, the five
recalled episodes are AIR's own latest runs, failures (300 s of wandering) included. Every
configuration of one repetition sees the same demonstration and drive seeds (a paired design).
A configuration that drives well from the demonstrations alone can still cascade here: a few
failed runs in the recalled five and the next drives fail too.

The JSON holds, per configuration, the success rate over all drives (Wilson 95 % interval), over
the drives made from demonstrations only (the first) and from AIR's own runs only (the sixth on),
the longest run of consecutive failures, the median events (and behavior changes between stored
events) of failed and successful drives, and every drive.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.arg_types import nonneg_int, positive_int
from episodic_air.evaluation.stats import wilson_ci95
from episodic_air.experiments.common import parse_variants, write_with_rows
from episodic_air.experiments.history import N_DEMOS, HistoryTask, history_repetition
from episodic_air.experiments.runner import make_runner

__all__ = ["growing_memory", "main", "summarise"]


def _rate(drives: list[dict[str, Any]]) -> dict[str, Any]:
    ok = sum(d["success"] for d in drives)
    n = len(drives)
    return {"drives": n, "successes": ok, "success_rate": ok / n if n else None,
            "success_ci95": list(wilson_ci95(ok, n)) if n else None}


def _median(values: list[int]) -> float | None:
    return float(np.median(values)) if values else None


def _longest_failure_run(drives: list[dict[str, Any]]) -> int:
    longest = run = 0
    for d in drives:
        run = 0 if d["success"] else run + 1
        longest = max(longest, run)
    return longest


def growing_memory(variants: dict[str, str], repeats: int, drives: int, base_seed: int = 0,
                   workers: int = 2) -> dict[str, Any]:
    """Run ``repeats`` repetitions of ``drives`` drives for each configuration (name -> preset or TOML)."""
    named = [(name, HistoryTask(r, "capped", N_DEMOS + drives - 1, base_seed, config))
             for name, config in variants.items() for r in range(repeats)]
    reps = make_runner(workers).map(history_repetition, [task for _, task in named])
    rows = [{"variant": name, "repeat": rep.task.repeat, **d} for (name, _), rep in zip(named, reps, strict=True)
            for d in rep.drives]
    return {"settings": {"route": "room8_to_room2", "repeats": repeats, "drives": drives, "base_seed": base_seed,
                         "history": "capped", "k": 5, "demonstrations": N_DEMOS,
                         "own_runs_from": "the drive made with 10 episodes in memory (5 demonstrations "
                                          "+ 5 own runs: the recalled five are all AIR's)"},
            "variants": summarise(rows, variants), "drives": rows}


def summarise(rows: list[dict[str, Any]], variants: dict[str, str]) -> dict[str, Any]:
    """Per configuration: success rates, the longest failure run, events of failed and successful drives."""
    table: dict[str, Any] = {}
    for name, config in variants.items():
        mine = [d for d in rows if d["variant"] == name]
        by_repeat = [[d for d in mine if d["repeat"] == r] for r in sorted({d["repeat"] for d in mine})]
        failed = [d["events"] for d in mine if not d["success"]]
        succeeded = [d["events"] for d in mine if d["success"]]
        table[name] = {
            "config": config,
            "all": _rate(mine),
            "from_demonstrations": _rate([d for d in mine if d["history"] == N_DEMOS]),
            "from_own_runs": _rate([d for d in mine if d["history"] >= 2 * N_DEMOS]),
            "longest_failure_run": max(_longest_failure_run(r) for r in by_repeat),
            "events_median_failed": _median(failed),
            "events_median_succeeded": _median(succeeded),
            "behavior_changes_median_failed": _median([d["behavior_changes"] for d in mine if not d["success"]]),
            "behavior_changes_median_succeeded": _median([d["behavior_changes"] for d in mine if d["success"]]),
            "per_repeat": ["".join("1" if d["success"] else "0" for d in r) for r in by_repeat],
        }
    return table


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=positive_int, default=16)
    p.add_argument("--drives", type=positive_int, default=30)
    p.add_argument("--seed", type=nonneg_int, default=0, help="base seed; every repetition derives its own")
    p.add_argument("--variant", action="append", default=[], metavar="NAME=CONFIG",
                   help="a configuration to run beside the default (a preset name or an AIR config TOML)")
    p.add_argument("--workers", type=positive_int, default=2)
    p.add_argument("--out", type=Path, default=Path("runs/growing_memory.json"))
    a = p.parse_args(argv)
    problem = None
    try:
        variants = parse_variants(a.variant, {"air": "default"})
    except ValueError as exc:
        problem = str(exc)
    if problem is None and (a.repeats < 1 or a.drives < N_DEMOS + 1):
        problem = f"--repeats >= 1 and --drives >= {N_DEMOS + 1}: got {a.repeats} and {a.drives}"
    if problem is not None:
        print(f"growing_memory: {problem}", file=sys.stderr)
        return 2
    res = growing_memory(variants, a.repeats, a.drives, a.seed, a.workers)
    write_with_rows(a.out, res, "drives")
    for name, row in res["variants"].items():
        print(f"{name:12s} all {row['all']['success_rate']:.0%}"
              f"  from demos {row['from_demonstrations']['success_rate']:.0%}"
              f"  from own runs {row['from_own_runs']['success_rate']:.0%}  longest failure run "
              f"{row['longest_failure_run']}  {' '.join(row['per_repeat'])}")
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
