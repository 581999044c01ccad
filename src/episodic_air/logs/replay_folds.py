"""Replay over folds: every episode of a set of logs held out in turn, AIR and the peers taught the rest.

The **units** are the episodes of the given logs, in order: a log whose format marks its episodes
(a CSV's ``goal_reached`` column, a bag's goal topic: :meth:`~episodic_air.logs.robot_log.RobotLog.segments`)
gives one unit per episode, any other log one unit. Fold i holds unit i out and teaches the others:

* **AIR** -- a memory in RAM built from the taught units as ``episodic-air import`` builds one
  (:func:`~episodic_air.logs.importer.build_episodes`: the same event sampling, rewards and closing);
  no file is written;
* **the peers** -- tuned (each one's grid, leave one taught episode out) and trained on the taught
  units' ticks, as ``replay --train`` does;

and :func:`~episodic_air.logs.replay.replay_log` scores the held-out unit (every tick, switch ticks,
macro-F1, with ``persistence`` and ``majority`` beside them).

**Across folds**, per controller, for every-tick and switch-tick accuracy: the mean of the per-fold
accuracies (each fold weighs the same), the pooled accuracy (correct over ticks of all folds), and a
percentile bootstrap 95 % interval of the mean over folds (``B`` resamples of the folds with
replacement, the same resamples for every controller). Each fold's every-tick accuracy keeps its
own bootstrap interval over segments (:mod:`~episodic_air.logs.replay_score`). With few folds
(3 or 4) the interval over folds is coarse: it can take only a handful of values.

Output (``replay_folds.json``)::

    {"command", "units": [{"source", "ticks"}], "anticipate", "rule", "folds": [{"held_out", "taught",
      "ticks", "switch_ticks", "events", "controllers": {NAME: {"kind", "all", "switch", "macro_f1"}},
      "tuning": {PEER: winner}}], "across": {NAME: {"kind", "all": {"mean", "pooled", "bootstrap_ci95",
      "per_fold"}, "switch": {...}}}, "bootstrap": {"resamples", "seed"}}
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.behavior.subsystem import BehaviorLibrary, default_library
from episodic_air.config import AIRConfig
from episodic_air.controller import Controller, Demonstration
from episodic_air.logs.importer import build_episodes, config_for_log, label_ids
from episodic_air.logs.robot_log import RobotLog
from episodic_air.logs.topics import LogError
from episodic_air.memory import EpisodicMemory

__all__ = ["BOOTSTRAP", "Fold", "across_folds", "fold_units", "folds", "folds_png", "memory_of", "replay_folds"]

BOOTSTRAP = 2000
METRICS = ("all", "switch")
RULES = {False: "held: AIR's choice at an event is held until its next event",
         True: "anticipate: between events AIR follows the believed episode's switch ticks "
               "(episodic_air.logs.anticipation)"}

PeerFactory = Callable[[Sequence[Demonstration], RobotLog, EpisodicMemory],
                       tuple[dict[str, Controller], dict[str, Any]]]
"""Given the taught units' demonstrations, the held-out unit and the fold's memory: the peers and their tuning."""


@dataclass(frozen=True)
class Fold:
    """Fold ``index``: the unit held out and the units taught (indices into the units)."""

    index: int
    held_out: int
    taught: tuple[int, ...]


def _episode_log(log: RobotLog, k: int, start: int, stop: int, reached: bool, marked: bool) -> RobotLog:
    """Ticks ``start..stop`` of ``log`` as a log of one episode (its marker kept where the log had one)."""
    return replace(log, source=f"{log.source} episode {k + 1} (ticks {start}-{stop})",
                   readings=log.readings[start: stop + 1], labels=log.labels[start: stop + 1],
                   ends={stop - start: reached} if marked else {},
                   initial_label=log.initial_label if start == 0 else None,
                   rows=log.rows[start: stop + 1] if log.rows is not None else None)


def fold_units(logs: Sequence[RobotLog]) -> list[RobotLog]:
    """The units of ``logs`` (module doc): each log's episodes, in order; a one-episode log as it is.

    Refused (one line): fewer than two units, or a log whose reading count differs from the first's."""
    if not logs:
        raise LogError("--folds: no log given (expected at least 2 logs, or one log of at least 2 episodes)")
    first = logs[0]
    for log in logs[1:]:
        if log.m != first.m:
            raise LogError(f"{log.source}: the log has {log.m} readings per tick, the first log "
                           f"{first.source} has {first.m}")
    units: list[RobotLog] = []
    for log in logs:
        segs = log.segments()
        if len(segs) == 1:
            units.append(log)
            continue
        units.extend(_episode_log(log, k, s.start, s.stop, s.reached, s.stop in log.ends) for k, s in enumerate(segs))
    if len(units) < 2:
        raise LogError(f"--folds: {len(units)} episode in {len(logs)} log ({first.source}): expected at least 2 "
                       "episodes to hold one out")
    return units


def folds(n_units: int) -> list[Fold]:
    """Fold i holds unit i out and teaches every other unit, in order."""
    return [Fold(i, i, tuple(j for j in range(n_units) if j != i)) for i in range(n_units)]


def memory_of(logs: Sequence[RobotLog], config: AIRConfig | None = None, library: BehaviorLibrary | None = None,
              labels: Mapping[str, str] | None = None) -> EpisodicMemory:
    """A memory in RAM holding the episodes of ``logs`` as ``episodic-air import`` of each, in order,
    into one new file would (the same behavior ids, events, rewards and ticks)."""
    library = library or default_library()
    memory = EpisodicMemory(logs[0].m)
    specs: list[str] = []
    for log in logs:
        ids, initial = label_ids(log, library, labels or {}, specs)
        episodes = build_episodes(log, config_for_log(log, config), ids, initial, True, library, specs)
        for i in range(len(memory.behaviors_table()), len(specs)):
            memory.behavior_id(specs[i])
        for e in episodes:
            memory.append_episode(e)
    return memory


def _as_floats(values: Sequence[float | None]) -> list[float]:
    return [float("nan") if v is None else float(v) for v in values]


def across_folds(per_fold: Sequence[Mapping[str, Any]], rng: np.random.Generator,
                 b: int = BOOTSTRAP) -> dict[str, dict[str, Any]]:
    """Per controller and metric (``all``, ``switch``): the mean of the per-fold accuracies, the pooled
    accuracy and a percentile bootstrap 95 % interval of the mean over folds (paired resamples).

    ``per_fold``: each fold's ``controllers`` mapping (name -> ``{"kind", "all": {"correct", "n",
    "accuracy"}, "switch": {...}}``). A fold without switch ticks has no switch accuracy: it is left
    out of that metric's mean and resamples."""
    k = len(per_fold)
    resamples = rng.integers(0, k, (b, k))
    out: dict[str, dict[str, Any]] = {}
    for name in per_fold[0]:
        row: dict[str, Any] = {"kind": per_fold[0][name]["kind"]}
        for metric in METRICS:
            acc = np.array(_as_floats([f[name][metric]["accuracy"] for f in per_fold]))
            have = ~np.isnan(acc)
            correct = sum(int(f[name][metric]["correct"]) for f in per_fold)
            n = sum(int(f[name][metric]["n"]) for f in per_fold)
            if not have.any():
                row[metric] = {"mean": None, "pooled": None, "bootstrap_ci95": None, "per_fold": acc.tolist()}
                continue
            filled = np.where(have, acc, 0.0)
            counts = have[resamples].sum(axis=1)
            ok = counts > 0
            means = filled[resamples].sum(axis=1)[ok] / counts[ok]
            row[metric] = {"mean": float(acc[have].mean()), "pooled": correct / n if n else None,
                           "bootstrap_ci95": [float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5))],
                           "per_fold": [None if not h else float(a) for a, h in zip(acc, have, strict=True)]}
        out[name] = row
    return out


def _fold_scores(report: Mapping[str, Any]) -> dict[str, Any]:
    keep = ("kind", "all", "switch", "macro_f1")
    return {n: {key: c[key] for key in keep} for n, c in report["controllers"].items()}


def replay_folds(logs: Sequence[RobotLog], config: AIRConfig | None = None, labels: Mapping[str, str] | None = None,
                 peers: PeerFactory | None = None, seed: int = 0, k: int = 3, anticipate: bool = False,
                 b: int = BOOTSTRAP) -> dict[str, Any]:
    """Every fold of ``logs`` (module doc): the per-fold scores and the across-fold means and intervals.

    ``peers`` builds a fold's peers from its taught demonstrations (None: AIR and the baselines only);
    ``seed`` seeds each fold's replay bootstrap and the bootstrap over folds; ``k`` is the +-k of
    "near a switch"; ``anticipate`` the replay rule (:func:`~episodic_air.logs.replay.replay_log`)."""
    from episodic_air.logs.replay import log_demonstrations, replay_log

    units = fold_units(logs)
    rows: list[dict[str, Any]] = []
    for fold in folds(len(units)):
        taught = [units[i] for i in fold.taught]
        held = units[fold.held_out]
        memory = memory_of(taught, config, labels=labels)
        demos = log_demonstrations(taught, memory, labels=labels)
        made, tuning = peers(demos, held, memory) if peers is not None else ({}, {})
        report = replay_log(held, memory, config, labels=labels, peers=made, train=demos, k=k, seed=seed,
                            anticipate=anticipate)
        rows.append({"held_out": held.source, "taught": [u.source for u in taught], "ticks": report["ticks"],
                     "switch_ticks": report["switch_ticks"], "events": report["events"],
                     "controllers": _fold_scores(report), "tuning": tuning})
    across = across_folds([r["controllers"] for r in rows], np.random.default_rng(seed), b)
    return {"units": [{"source": u.source, "ticks": len(u)} for u in units], "anticipate": anticipate,
            "rule": RULES[anticipate], "folds": rows, "across": across, "bootstrap": {"resamples": b, "seed": seed}}


def folds_png(path: str | Path, report: Mapping[str, Any]) -> Path:
    """Each controller's mean accuracy over folds (every tick, switch ticks) with its bootstrap 95 %
    interval over folds, and each fold's accuracy as a dot."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4.5), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    across = report["across"]
    cols = list(across)
    width = 0.38
    for j, (metric, label) in enumerate((("all", "every tick"), ("switch", "switch ticks"))):
        x = np.arange(len(cols)) + (j - 0.5) * width
        mean = np.array([across[c][metric]["mean"] or 0.0 for c in cols])
        lo = np.array([(across[c][metric]["bootstrap_ci95"] or [0.0, 0.0])[0] for c in cols])
        hi = np.array([(across[c][metric]["bootstrap_ci95"] or [0.0, 0.0])[1] for c in cols])
        ax.bar(x, mean, width, label=f"{label}: mean over folds")
        ax.errorbar(x, mean, yerr=[mean - lo, hi - mean], fmt="none", color="k", lw=1)
        for xi, c in zip(x, cols, strict=True):
            pts = [v for v in across[c][metric]["per_fold"] if v is not None]
            ax.plot([xi] * len(pts), pts, ".", color="#333333", ms=4)
    ax.set_xticks(range(len(cols)), [f"{c}\n({across[c]['kind']})" for c in cols], fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("accuracy")
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(f"{len(report['folds'])} folds (each episode held out in turn); {report['rule'].split(':')[0]}; "
                 "bars: bootstrap 95 % over folds, dots: folds", fontsize=9)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out)
    return out
