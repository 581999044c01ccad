"""Offline replay: a held-out robot log fed through AIR, its choices scored against the log's own.

The log's readings drive AIR's episodic subsystem tick by tick, over a copy (in RAM) of the
memory: nothing is stored. **No controller is given the executed label**: the behavior AIR is told
it executed (b_tau of Eq 13) is its own previous choice, as when it drives, and the peers see the
readings alone (``bc-history``'s "previous behavior" is its own previous choice too). Only the
``persistence`` baseline sees the log's previous label: it is that rule.

Every tick is scored: AIR's choice at a tick is the behavior it selected at its last event (held
between events), a peer's its ``act``. The score (:mod:`~episodic_air.logs.replay_score`): accuracy
over all ticks with a Wilson and a bootstrap-over-segments 95 % interval, accuracy on the switch
ticks and within +-k of them, macro-F1; beside AIR and the peers, the baselines ``persistence``
and ``majority`` (the strong memoryless classifier is the peer ``bc-gbt``). With training logs
(``--train``) each peer's tuning grid is run on them (:func:`episodic_air.peers.tuning.tune`:
leave one training episode out) and the winner replays the held-out log; the grid and the winner
are in the report.

With ``anticipate`` (``replay --anticipate``; off by default) AIR's choice between its events follows
the believed episode's own switch ticks (:mod:`~episodic_air.logs.anticipation`) instead of being
held; ``settings.anticipate`` says which rule gave the figures.

Output (``replay.json``)::

    {"log", "memory", "ticks", "events", "switch_ticks", "k", "inputs", "controllers": {NAME: {"kind",
      "all": {"correct", "n", "accuracy", "ci95", "bootstrap_ci95"}, "switch": {...}, "near_switch_kK":
      {...}, "macro_f1", "confusion": {RECORDED: {CHOSEN: count}}}}, "names": {ID: NAME},
     "recorded": [ID per tick], "chosen": {NAME: [ID per tick]}, "tuning": {PEER: {"grid", "winner"}},
     "peers": {PEER: config}, "trace": [{"tick", "chosen", "fallback", "matches"}] (AIR's events),
     "settings": {...}}
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.behavior.subsystem import BehaviorLibrary, BehaviorSubsystem, default_library
from episodic_air.config import AIRConfig
from episodic_air.controller import Controller, Demonstration
from episodic_air.episodic.goals import Goal, GoalRegistry
from episodic_air.episodic.subsystem import EpisodicSubsystem
from episodic_air.logs.anticipation import Plan, plan_at_event
from episodic_air.logs.importer import (
    DEFAULT_GOAL,
    config_for_log,
    label_ids,
    library_behaviors,
    opaque_label,
    require_a_change,
)
from episodic_air.logs.replay_score import SWITCH_K, persistence, score_all, switch_ticks
from episodic_air.logs.robot_log import RobotLog
from episodic_air.logs.topics import LogError
from episodic_air.memory import EpisodicMemory
from episodic_air.policy import AIRPolicy

__all__ = ["AIR", "BASELINES", "log_demonstrations", "replay_log", "replay_png", "sensors_for"]

AIR = "air"
BASELINES = ("persistence", "majority")
FALLBACK = "wander"  # the reactive default AIRAgent falls back to (Gamma+(b) empty for every b)
INPUTS = ("no controller is given the executed label: AIR's b_tau is its own previous choice, the peers see "
          "the readings only; the persistence baseline alone repeats the log's previous label")


def _names(library: BehaviorLibrary, specs: list[str]) -> dict[int, str]:
    """Behavior id -> the library names of its schema set, joined (equal sets share an id)."""
    out: dict[int, str] = {}
    for b in library:
        if b.spec in specs:
            i = specs.index(b.spec)
            out[i] = f"{out[i]}/{b.name}" if i in out else b.name
    for i, spec in enumerate(specs):
        label = opaque_label(spec)
        if label is not None:
            out[i] = label
    return {i: out.get(i, f"behavior {i}") for i in range(len(specs))}


def _goal(log: RobotLog, memory: EpisodicMemory, seg_stop: int) -> Goal:
    name = log.goal_name or DEFAULT_GOAL
    if log.goal_vector is not None and log.goal_vector.shape == (log.m,):
        return Goal(name, log.goal_vector)
    stored = [k for k, g in enumerate(memory.goal_names) if g == name]
    if stored:  # the memory's own goal of that name: recollection (Eq 9-10) compares goals
        return Goal(name, memory.goals[stored[-1]])
    return Goal(name, log.readings[seg_stop])


def log_demonstrations(logs: Sequence[RobotLog], memory: EpisodicMemory, library: BehaviorLibrary | None = None,
                       labels: Mapping[str, str] | None = None) -> list[Demonstration]:
    """The tick-by-tick demonstrations of training logs, for the peers (:mod:`episodic_air.peers`).

    One per episode of each log, its behavior ids numbered as ``memory`` numbers them (so that a
    peer's choice and AIR's are comparable), its goal named as replay names the goal of a log. A
    log in the ``air`` convention (the label of tick t ran up to t) is shifted by one tick so that
    each reading carries the behavior chosen on it.
    """
    library = library or default_library()
    specs = [memory.behavior_spec(i) for i in range(len(memory.behaviors_table()))]
    out = []
    for log in logs:
        ids, _initial = label_ids(log, library, labels or {}, list(specs))
        if log.convention == "air":
            ids = ids[1:] + ids[-1:]
        for seg in log.segments():
            goal = _goal(log, memory, seg.stop).name
            out.append(Demonstration(goal, log.readings[seg.start: seg.stop + 1],
                                     np.asarray(ids[seg.start: seg.stop + 1], dtype=np.int32), seg.reached))
    return out


def sensors_for(log: RobotLog, config: AIRConfig | None = None) -> Any:
    """The peers' :class:`~episodic_air.peers.common.Sensors` of ``log``: its full scales (as AIR's
    ``config_for_log`` puts them) and its bumper readings."""
    from episodic_air.peers.common import Sensors

    return Sensors.of(log.m, config_for_log(log, config).sampling.sensor_max, log.bumpers)


def _majority(train: Sequence[Demonstration] | None, memory: EpisodicMemory) -> int:
    """The most frequent behavior of the training ticks (or, without them, of the memory's events)."""
    ids = np.concatenate([d.behaviors for d in train]) if train else np.asarray(memory.behaviors)
    if ids.size == 0:
        raise LogError("replay: no training ticks and an empty memory: no majority behavior")
    return int(np.argmax(np.bincount(ids.astype(np.int64))))


def replay_log(log: RobotLog, memory: EpisodicMemory, config: AIRConfig | None = None,
               library: BehaviorLibrary | None = None, labels: Mapping[str, str] | None = None,
               peers: Mapping[str, Controller] | None = None, train: Sequence[Demonstration] | None = None,
               k: int = SWITCH_K, seed: int = 0, anticipate: bool = False) -> dict[str, Any]:
    """Feed ``log`` through AIR (and ``peers``) over ``memory`` (not modified); the replay report.

    ``train``: the training ticks the majority baseline counts (default: the memory's events);
    ``k``: the +-k of "near a switch"; ``seed``: the bootstrap's resamples; ``anticipate``: AIR's
    choice between events follows the believed episode's switch ticks
    (:func:`~episodic_air.logs.anticipation.plan_at_event`) instead of being held.
    """
    library = library or default_library()
    peers = dict(peers or {})
    clash = [n for n in peers if n == AIR or n in BASELINES]
    if clash:
        raise ValueError(f"replay: peer name {clash[0]!r} is a column of its own")
    if memory.m != log.m:
        raise LogError(f"{log.source}: the log has {log.m} readings, the memory stores m = {memory.m}")
    specs = [memory.behavior_spec(i) for i in range(len(memory.behaviors_table()))]
    ids, initial = label_ids(log, library, labels or {}, specs)
    require_a_change(log)
    for i in range(len(memory.behaviors_table()), len(specs)):
        memory.behavior_id(specs[i])  # behaviors new to the memory (RAM only)
    names = _names(library, specs)
    cfg = config_for_log(log, config)
    majority = _majority(train, memory)
    fallback = specs.index(library[FALLBACK].spec) if FALLBACK in library and library[FALLBACK].spec in specs \
        else majority  # a log of foreign labels: its most frequent behavior
    cfg = cfg.with_(selection__fallback_behavior=fallback)
    chosen: dict[str, list[int]] = {AIR: [], **{n: [] for n in peers}}
    runnable = library_behaviors(library, specs)
    trace: list[dict[str, Any]] = []
    starts = []
    stored = {int(eid): memory.episode(i) for i, eid in enumerate(memory.episode_ids)} if anticipate else {}
    for seg in log.segments():
        starts.append(seg.start)
        goal = _goal(log, memory, seg.stop)
        air = EpisodicSubsystem(cfg, memory, GoalRegistry(log.m, [goal]), mu={goal.name: 1.0})
        policy = AIRPolicy(air, runnable, fallback)  # AIR's decision, as it drives
        policy.begin(goal.name)
        for peer in peers.values():
            peer.begin(goal.name)
        reactive = BehaviorSubsystem()  # AIR's choices run on the logged readings: its manoeuvres' reports
        plan: tuple[int, Plan] | None = None  # (the event's tick, its plan) with anticipate
        for t in range(seg.start, seg.stop + 1):
            o = log.readings[t]
            for name, peer in peers.items():
                chosen[name].append(int(peer.act(o)))
            if seg.reached and t == seg.stop:  # the arrival: live, the leg ends here without a choice
                chosen[AIR].append(plan[1].behavior(t - plan[0]) if plan else int(policy.behavior))
                continue
            # b_tau: AIR's own previous choice (no label given); the report on it from the reactive layer
            d = policy.step(o, reactive.status)
            b = runnable.get(d.behavior)
            if b is None:
                reactive.begin_leg()
            else:
                reactive.drive(b, np.asarray(o, dtype=np.float64))
            if anticipate and d.selection is not None:
                p = plan_at_event(d.matches, d.selection, int(d.behavior), stored)
                plan = (t, p) if p is not None else None
            chosen[AIR].append(plan[1].behavior(t - plan[0]) if plan else int(d.behavior))
            if d.selection is None:
                continue
            trace.append({
                "tick": t,
                "chosen": {AIR: names[d.behavior]},
                "fallback": d.selection.fallback,
                "matches": [{"episode": m.episode_id, "event": m.event, "entropy": round(m.entropy, 6),
                             "peak": round(m.peak, 6), "matched": m.matched} for m in d.matches],
            })
        air.close_episode(store=False)  # replay remembers nothing
        for peer in peers.values():
            peer.end(seg.reached, log.readings[seg.stop])
    first = initial if log.initial_label else majority
    chosen["persistence"] = [int(v) for v in persistence(ids, starts, first)]
    chosen["majority"] = [majority] * len(ids)
    scores = score_all(ids, chosen, starts, np.random.default_rng(seed), k)
    controllers: dict[str, Any] = {}
    for name, c in chosen.items():
        confusion: dict[str, dict[str, int]] = {}
        for rec, got in zip(ids, c, strict=True):
            row = confusion.setdefault(names[rec], {})
            shown = names.get(got, str(got))
            row[shown] = row.get(shown, 0) + 1
        kind = "AIR" if name == AIR else "baseline" if name in BASELINES else "peer"
        controllers[name] = {"kind": kind, **scores[name], "confusion": confusion}
    return {"log": log.source, "ticks": len(log), "events": len(trace),
            "switch_ticks": int(switch_ticks(ids, starts).sum()), "k": k, "inputs": INPUTS,
            "controllers": controllers, "names": {str(i): n for i, n in names.items()}, "recorded": list(ids),
            "chosen": chosen, "trace": trace,
            "settings": {"convention": log.convention, "sampling_sensors": list(cfg.sampling.sensors),
                         "sensor_max": sorted(set(cfg.sampling.sensor_max)), "readings": log.m,
                         "bumper_readings": list(log.bumpers), "fallback": names[fallback], "anticipate": anticipate,
                         "majority": names[majority], "bootstrap_seed": seed}}


def replay_png(path: str | Path, report: dict[str, Any], log: RobotLog | None = None) -> Path:
    """Top: the recorded behavior by tick and AIR's held choice (red where it differs), AIR's events.
    Middle: each controller's accuracy over all ticks (bootstrap 95 % interval), on switch ticks and
    near them, and its macro-F1. Bottom: the matched event of each recalled episode at each event."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 9), dpi=100)
    FigureCanvasAgg(fig)
    top, mid, bottom = fig.subplots(3, 1, height_ratios=(1.2, 1.4, 1.4))
    names = report["names"]
    recorded = np.array(report["recorded"])
    air = np.array(report["chosen"][AIR])
    kinds = sorted({int(v) for v in recorded} | {int(v) for v in air})
    row = {b: i for i, b in enumerate(kinds)}
    ticks = np.arange(recorded.shape[0])
    top.step(ticks, [row[int(b)] for b in recorded], where="post", color="#555555", lw=2, label="recorded")
    ys = np.array([row[int(b)] for b in air], dtype=np.float64)
    bad = air != recorded
    top.plot(ticks, ys + 0.12, ".", ms=2, color="#1f77b4", label="AIR (held between events)")
    top.plot(ticks[bad], ys[bad] + 0.12, ".", ms=3, color="#d62728", label="AIR differs")
    ev = np.array([r["tick"] for r in report["trace"]], dtype=np.int64)
    if ev.size:
        top.plot(ev, np.full(ev.size, -0.6), "|", ms=6, color="#2ca02c", label="AIR's events")
    top.set_yticks(range(len(kinds)), [names[str(b)] for b in kinds], fontsize=7)
    top.set_xlabel("tick")
    top.legend(loc="upper right", fontsize=7, ncol=4)
    top.set_title(f"replay of {Path(report['log']).name}: {report['ticks']} ticks, {report['switch_ticks']} "
                  f"switch ticks; no controller is given the executed label")
    ctl = report["controllers"]
    cols = list(ctl)
    near_key = f"near_switch_k{report['k']}"
    metrics = [("all", "every tick"), ("switch", "switch ticks"), (near_key, f"within +-{report['k']}"),
               ("macro_f1", "macro-F1")]
    width = 0.8 / len(metrics)
    for j, (key, label) in enumerate(metrics):
        vals = [ctl[c][key] if key == "macro_f1" else (ctl[c][key]["accuracy"] or 0.0) for c in cols]
        x = np.arange(len(cols)) + (j - 1.5) * width
        mid.bar(x, vals, width, label=label)
        if key == "all":
            lo = [ctl[c]["all"].get("bootstrap_ci95", [v, v])[0] for c, v in zip(cols, vals, strict=True)]
            hi = [ctl[c]["all"].get("bootstrap_ci95", [v, v])[1] for c, v in zip(cols, vals, strict=True)]
            mid.errorbar(x, vals, yerr=[np.subtract(vals, lo), np.subtract(hi, vals)], fmt="none", color="k", lw=1)
    mid.set_xticks(range(len(cols)), [f"{c}\n({ctl[c]['kind']})" for c in cols], fontsize=7)
    mid.set_ylim(0, 1.05)
    mid.legend(loc="upper right", fontsize=7, ncol=4)
    mid.set_ylabel("score")
    episodes = sorted({m["episode"] for r in report["trace"] for m in r["matches"]})
    for eid in episodes:
        pts = [(r["tick"], m["event"]) for r in report["trace"] for m in r["matches"] if m["episode"] == eid
               and m["matched"]]
        if pts:
            a = np.array(pts)
            bottom.plot(a[:, 0], a[:, 1], ".", ms=3, label=f"episode {eid}")
    bottom.set_xlabel("tick")
    bottom.set_ylabel("AIR's matched event")
    if episodes:
        bottom.legend(loc="upper left", fontsize=7, ncol=min(len(episodes), 5))
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out)
    return out
