"""`make bench`: run every benchmark module, print the targets and every figure, write benchmarks/results.json.

The machines this runs on swing 2x from run to run, so every target is set on a *ratio* of two
things measured in the same run, called alternately where they can be (each ``bench_*`` module says
how): the update against one pass over the same readings, AIR against hmmlearn, the AIR cycle
against the matching alone, recollection against one pass over the goals, a simulator tick against
the bare physics. The absolute figure stays beside each ratio, for scale. ``results.json`` holds
``targets`` (ratio, absolute, target, met) and ``figures`` (everything measured).
"""

from __future__ import annotations

import importlib
import json
import operator
import pkgutil
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import benchmarks

__all__ = ["TARGETS", "Target", "check", "main"]


class Target(NamedTuple):
    """A ratio, the absolute figure shown beside it, and the bound the ratio must meet."""

    ratio: str
    absolute: str
    op: str  # "<=" or ">="
    bound: float
    what: str


TARGETS = (
    Target("matching_k5_over_pass", "matching_k5_n200_us", "<=", 5.0,
           "limited update, K = 5 x 200 events, m = 32 / one obs.sum() over the same 1000 x 32 readings"),
    Target("speedup_vs_hmmlearn_n1000", "limited_n1000_us", ">=", 20.0,
           "hmmlearn forward_scaling step / our update, 1000 states"),
    Target("floor_ratio_1e6", "limited_1e6_ms", "<=", 1.5,
           "limited update at 10^6 events / obs.sum() over the same readings"),
    Target("slope_limited_1e3_1e6", "limited_1e6_ms", "<=", 1.2, "log-log slope, one episode of 10^3..10^6 events"),
    Target("slope_full", "full_n2000_ms", ">=", 1.8, "log-log slope of the full mode, 100..2000 events (O(n^2))"),
    Target("air_cycle_over_matching", "air_cycle_k5_n200_us", "<=", 4.0,
           "EpisodicSubsystem.step on an event tick / the matching alone, K = 5 x 200"),
    Target("recollection_over_pass", "recollection_1e5_ms", "<=", 3.0,
           "one cold recall over 10^5 goals / goals.sum() over them"),
    Target("recollection_cycle_over_cold", "recollection_1e5_cycle_ms", "<=", 0.01,
           "incremental Recollector per cycle at 10^5 episodes / the cold recall"),
    Target("rss_ratio_1e6", "raw_mb", "<=", 2.0, "RSS growth for 10^6 events (memory + matcher) / raw arrays"),
    Target("sim_tick_over_physics", "sim_ticks_per_s", "<=", 3.0,
           "one control tick (sensors, actuators) / bare mj_step x 10 on the same model"),
    Target("startup_help_over_python", "startup_help_ms", "<=", 5.0, "episodic-air --help / a bare python -c pass"),
    Target("startup_import_help_over_python", "startup_import_help_ms", "<=", 5.0,
           "episodic-air import --help / a bare python -c pass"),
    Target("startup_replay_help_over_python", "startup_replay_help_ms", "<=", 5.0,
           "episodic-air replay --help / a bare python -c pass"),
    Target("startup_refusal_over_python", "startup_refusal_ms", "<=", 30.0,
           "episodic-air train to an unknown room, refused (numpy, no simulator) / a bare python -c pass"),
)
"""Every target, on a ratio (the slopes are ratios already: scale-free)."""

_OPS: dict[str, Callable[[float, float], bool]] = {"<=": operator.le, ">=": operator.ge}


def check(figures: dict[str, float]) -> dict[str, dict[str, Any]]:
    """Each target's ratio, absolute figure, bound and verdict, from one run's figures."""
    out: dict[str, dict[str, Any]] = {}
    for t in TARGETS:
        value = figures[t.ratio]
        out[t.ratio] = {
            "what": t.what,
            "ratio": value,
            "absolute": {t.absolute: figures[t.absolute]},
            "target": f"{t.op} {t.bound:g}",
            "met": bool(_OPS[t.op](value, t.bound)),
        }
    return out


def main() -> None:
    figures: dict[str, float] = {}
    for mod in sorted(m.name for m in pkgutil.iter_modules(benchmarks.__path__) if m.name.startswith("bench_")):
        module = importlib.import_module(f"benchmarks.{mod}")
        print(f"== {mod}")
        figures.update(module.run())
    targets = check(figures)
    print(f"\n{'target (ratio)':32s} {'ratio':>10s} {'target':>9s} {'met':>5s}   absolute beside it")
    for name, t in targets.items():
        (abs_name, abs_value), = t["absolute"].items()
        print(f"{name:32s} {t['ratio']:10.4g} {t['target']:>9s} {'yes' if t['met'] else 'NO':>5s}   "
              f"{abs_name} = {abs_value:.4g}")
    print(f"\n{'figure':44s} {'value':>14s}")
    for k, v in figures.items():
        print(f"{k:44s} {v:14.4g}")
    out = Path(__file__).with_name("results.json")
    doc = {"command": "make bench (python -m benchmarks.run)", "targets": targets, "figures": figures}
    out.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"\nwrote {out}")


if __name__ == "__main__":
    main()
