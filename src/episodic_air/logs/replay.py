"""Offline replay: a held-out robot log fed through AIR, its choices scored against the log's own.

The log's readings drive AIR's episodic subsystem tick by tick, over a copy (in RAM) of the
memory: nothing is stored. The behavior AIR is told it executed (b_tau of Eq 13) is the one the log
ran up to each reading (its label of the previous tick). At each of AIR's events (a sampled event
with matching and selection, Eq 8-20) its chosen behavior is compared with the one recorded next:
the log's label of that tick, what the robot ran from that reading on.

Other controllers (the peers of ``episodic-air evaluate``, anything with the
:class:`~episodic_air.controller.Controller` interface) can be scored beside AIR on the same
events: pass them as ``peers``; each sees every reading (``act``) and is judged at AIR's events.

Output (``replay.json``)::

    {"log", "memory", "events", "controllers": {NAME: {"accuracy", "correct", "confusion":
      {RECORDED: {CHOSEN: count}}}}, "trace": [{"tick", "recorded", "chosen": {NAME: b},
      "matches": [{"episode", "event", "entropy", "peak", "matched"}]}], "settings": {...}}
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from episodic_air.behavior.subsystem import BehaviorLibrary, default_library
from episodic_air.config import AIRConfig, load_air_config
from episodic_air.controller import Controller, Demonstration
from episodic_air.episodic.goals import Goal, GoalRegistry
from episodic_air.episodic.subsystem import EpisodicSubsystem
from episodic_air.logs.importer import DEFAULT_GOAL, add_log_arguments, config_for_log, label_ids
from episodic_air.logs.robot_log import RobotLog
from episodic_air.logs.topics import LogError
from episodic_air.memory import EpisodicMemory, MemoryFileError
from episodic_air.outputs import out_dir

__all__ = ["AIR", "add_parser", "memory_in_ram", "replay_log", "replay_png"]

AIR = "air"
FALLBACK = "wander"  # the reactive default AIRAgent falls back to (Gamma+(b) empty for every b)


def memory_in_ram(path: str | Path) -> EpisodicMemory:
    """A copy of the memory file in RAM (same behavior ids, same episodes): replay never writes."""
    p = Path(path)
    if not p.exists():
        raise MemoryFileError(f"{p}: no such memory file")
    with EpisodicMemory.open(p, readonly=True) as disk:
        ram = EpisodicMemory(disk.m)
        for i in range(len(disk.behaviors_table())):
            ram.behavior_id(disk.behavior_spec(i))
        for e in disk:
            ram.append_episode(e)
    return ram


def _names(library: BehaviorLibrary, specs: list[str]) -> dict[int, str]:
    """Behavior id -> the library names of its schema set, joined (equal sets share an id)."""
    out: dict[int, str] = {}
    for b in library:
        if b.spec in specs:
            i = specs.index(b.spec)
            out[i] = f"{out[i]}/{b.name}" if i in out else b.name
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


def replay_log(log: RobotLog, memory: EpisodicMemory, config: AIRConfig | None = None,
               library: BehaviorLibrary | None = None, labels: Mapping[str, str] | None = None,
               peers: Mapping[str, Controller] | None = None) -> dict[str, Any]:
    """Feed ``log`` through AIR over ``memory`` (not modified); the replay report (see module docstring)."""
    library = library or default_library()
    peers = dict(peers or {})
    if AIR in peers:
        raise ValueError(f"replay: peer name {AIR!r} is AIR's own column")
    if memory.m != log.m:
        raise LogError(f"{log.source}: the log has {log.m} readings, the memory stores m = {memory.m}")
    specs = [memory.behavior_spec(i) for i in range(len(memory.behaviors_table()))]
    ids, initial = label_ids(log, library, labels or {}, specs)
    for i in range(len(memory.behaviors_table()), len(specs)):
        memory.behavior_id(specs[i])  # behaviors new to the memory (RAM only)
    names = _names(library, specs)
    cfg = config_for_log(log, config)
    if FALLBACK in library:
        cfg = cfg.with_(selection__fallback_behavior=specs.index(library[FALLBACK].spec))
    columns = [AIR, *peers]
    trace: list[dict[str, Any]] = []
    for seg in log.segments():
        goal = _goal(log, memory, seg.stop)
        air = EpisodicSubsystem(cfg, memory, GoalRegistry(log.m, [goal]), mu={goal.name: 1.0})
        for peer in peers.values():
            peer.begin(goal.name)
        for t in range(seg.start, seg.stop + 1):
            o = log.readings[t]
            executed = ids[t - 1] if t > seg.start else initial  # what ran up to this reading
            d = air.step(o, executed)
            chosen_peers = {name: int(peer.act(o)) for name, peer in peers.items()}
            if d.selection is None:
                continue
            trace.append({
                "tick": t,
                "recorded": names[ids[t]],
                "chosen": {AIR: names[d.behavior], **{n: names.get(b, str(b)) for n, b in chosen_peers.items()}},
                "fallback": d.selection.fallback,
                "matches": [{"episode": m.episode_id, "event": m.event, "entropy": round(m.entropy, 6),
                             "peak": round(m.peak, 6), "matched": m.matched} for m in d.matches],
            })
        air.close_episode(store=False)  # replay remembers nothing
        for peer in peers.values():
            peer.end(seg.reached, log.readings[seg.stop])
    controllers: dict[str, Any] = {}
    for name in columns:
        confusion: dict[str, dict[str, int]] = {}
        correct = 0
        for row in trace:
            rec, got = row["recorded"], row["chosen"][name]
            confusion.setdefault(rec, {}).setdefault(got, 0)
            confusion[rec][got] += 1
            correct += rec == got
        controllers[name] = {"accuracy": correct / len(trace) if trace else None, "correct": correct,
                             "confusion": confusion}
    return {"log": log.source, "events": len(trace), "ticks": len(log), "controllers": controllers,
            "trace": trace, "settings": {"convention": log.convention, "sampling_sensors": list(cfg.sampling.sensors),
                                         "sensor_max": sorted(set(cfg.sampling.sensor_max))}}


def replay_png(path: str | Path, report: dict[str, Any], log: RobotLog) -> Path:
    """Top: the recorded behavior by tick and AIR's choice at each event (crosses: a mismatch).
    Bottom: the matched event of each recalled episode at each event (the matched-event trace)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 6), dpi=100)
    FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(1, 2))
    trace = report["trace"]
    kinds = sorted({r["recorded"] for r in trace} | {r["chosen"][AIR] for r in trace})
    row = {k: i for i, k in enumerate(kinds)}
    recorded = [r["recorded"] for r in trace]
    ticks = np.array([r["tick"] for r in trace])
    if trace:
        top.step(ticks, [row[k] for k in recorded], where="post", color="#555555", label="recorded next")
        ok = np.array([r["chosen"][AIR] == r["recorded"] for r in trace])
        ys = np.array([row[r["chosen"][AIR]] for r in trace])
        top.plot(ticks[ok], ys[ok], "o", ms=3, color="#1f77b4", label="AIR's choice (agrees)")
        top.plot(ticks[~ok], ys[~ok], "x", ms=6, color="#d62728", label="AIR's choice (differs)")
    top.set_yticks(range(len(kinds)), kinds)
    top.legend(loc="upper left", fontsize=7)
    acc = report["controllers"][AIR]["accuracy"]
    top.set_title(f"replay of {Path(report['log']).name}: AIR agrees with the log at "
                  f"{report['controllers'][AIR]['correct']}/{report['events']} events"
                  + (f" ({acc:.0%})" if acc is not None else ""))
    episodes = sorted({m["episode"] for r in trace for m in r["matches"]})
    for eid in episodes:
        pts = [(r["tick"], m["event"]) for r in trace for m in r["matches"] if m["episode"] == eid and m["matched"]]
        if pts:
            a = np.array(pts)
            bottom.plot(a[:, 0], a[:, 1], ".", ms=3, label=f"episode {eid}")
    bottom.set_xlabel("tick (0.1 s)")
    bottom.set_ylabel("matched event")
    if episodes:
        bottom.legend(loc="upper left", fontsize=7, ncol=min(len(episodes), 5))
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out)
    return out


def _main(args: argparse.Namespace) -> int:
    from episodic_air.logs.importer import read_log
    from episodic_air.logs.topics import load_spec

    log = read_log(args.bag, args.csv, args.topics, args.behavior_column)
    memory = memory_in_ram(args.memory)
    labels = load_spec(args.topics).labels
    peers: dict[str, Controller] = {}
    names = [n for n in (args.peers or "").split(",") if n]
    if names:
        from episodic_air.peers import make_peer

        if not args.train:
            raise ValueError("--peers: the peers learn from tick-by-tick logs: give them with --train LOG [LOG ...]")
        train = [read_log(t if Path(t).is_dir() else None, None if Path(t).is_dir() else t, args.topics,
                          args.behavior_column) for t in args.train]
        demos = log_demonstrations(train, memory, labels=labels)
        peers = {n: make_peer(n, demos, args.seed) for n in names}
    report = replay_log(log, memory, load_air_config(args.config), labels=labels, peers=peers)
    report["memory"] = str(args.memory)
    out = out_dir(args.out)
    (out / "replay.json").write_text(json.dumps(report, indent=1) + "\n")
    png = replay_png(out / "replay.png", report, log)
    air = report["controllers"][AIR]
    acc = "-" if air["accuracy"] is None else f"{air['accuracy']:.3f}"
    print(f"replayed {log.source} ({len(log)} ticks) over {args.memory}: {report['events']} events, "
          f"AIR agrees with the log at {air['correct']} (accuracy {acc})")
    for name in peers:
        r = report["controllers"][name]
        shown = "-" if r["accuracy"] is None else f"{r['accuracy']:.3f}"
        print(f"  {name}: agrees at {r['correct']} (accuracy {shown})")
    print(f"wrote {out / 'replay.json'}, {png}")
    return 0


def add_parser(sub: Any) -> None:
    """Register ``replay`` on the CLI's subparsers."""
    p = sub.add_parser("replay", help="feed a held-out robot log through AIR and score its choices against the log")
    p.add_argument("--memory", required=True, help="the SQLite memory file (read only)")
    add_log_arguments(p)
    p.add_argument("--out", default="runs/replay", help="output folder (default runs/replay)")
    p.add_argument("--config", default=None, help="'paper', 'default' (the default) or an AIR config TOML")
    p.add_argument("--peers", default=None, help="also score these peers (e.g. pfoe,bc-knn,bc-mlp) at AIR's events")
    p.add_argument("--train", nargs="+", default=None, help="the logs (CSV files or bag folders) the peers learn from")
    p.add_argument("--seed", type=int, default=0, help="the peers' seed (particles, initial weights)")
    p.set_defaults(func=_main)
