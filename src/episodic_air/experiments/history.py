"""The history experiments (Section IV.C, Figures 8-10): capped (K = 5) against full history.

One *repetition* (a pure function of its seed and settings, run by any runner): five
demonstrations of Room 8 -> Room 2 (noisy sonar, own seeds) in a fresh memory, then AIR drives the
route again and again; each run is appended to memory, as the agent always does, so the memory
grows from 5 episodes to ``max_history`` (+1). The capped and the full condition of a repetition
use the same demonstration and drive seeds (a paired design); the first drive is the same in
both (5 episodes, K = 5).

Figures 9 and 10 read the outcomes of the drives made with 5..14 episodes in memory (the paper's
5 -> 15). Figure 8 times the matching step afterwards, in-process (see :func:`replay_timings`):
the wall clock of a pool worker competes with the other workers for the 2 cores.
"""

from __future__ import annotations

import gc
import time
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from episodic_air.agent import AIRAgent, goal_for_room
from episodic_air.config import load_air_config
from episodic_air.episodic.likelihood import sigma_vector
from episodic_air.episodic.matching import Backend, Chain, EventMatcher
from episodic_air.episodic.recollection import recall
from episodic_air.experiments.common import ROUTE, Context, EpisodeData, config_for, derive_seed, make_sim, start_for
from episodic_air.memory import EpisodicMemory
from episodic_air.robot import OBS_DIM
from episodic_air.routes import load_route
from episodic_air.world.maps import load_map

__all__ = [
    "CONDITIONS",
    "HistoryRepetition",
    "HistoryTask",
    "history_repetition",
    "history_runs",
    "replay_timings",
]

History = Literal["capped", "full"]
CONDITIONS: tuple[History, History] = ("capped", "full")
N_DEMOS = 5
PAPER_MAX_HISTORY = 15


@dataclass(frozen=True)
class HistoryTask:
    """One repetition: its index (seeds derive from it and the base seed), the condition, the growth."""

    repeat: int
    history: History
    max_history: int
    base_seed: int = 0
    config: str = "default"  # a preset name or an AIR config TOML
    time_limit_s: float = 300.0


@dataclass(frozen=True)
class HistoryRepetition:
    """The outcome of one repetition: every episode in memory order and each drive's results."""

    task: HistoryTask
    episodes: list[EpisodeData]  # demonstrations first, then AIR's drives
    goals: NDArray[np.float64]  # (k, OBS_DIM) the stored goal of each episode
    drives: list[dict[str, Any]]  # one per drive: history (episodes before it), success, time_s, ...


def history_repetition(task: HistoryTask) -> HistoryRepetition:
    """Record the demonstrations, then let AIR drive until memory holds ``max_history`` + 1 episodes."""
    route = load_route(ROUTE)
    office = load_map(route.map)
    memory = EpisodicMemory(OBS_DIM)
    cfg = load_air_config(task.config).with_(recollection__history=task.history)
    agent = AIRAgent(memory, office, route.goal_room, cfg)
    for k in range(N_DEMOS):
        s = derive_seed(task.base_seed, 8, task.repeat, 0, k)
        agent.demonstrate(make_sim(office, s), route,
                          start_for(office, route.start_room, s), task.time_limit_s)
    drives = []
    j = 0
    while len(memory) <= task.max_history:
        s = derive_seed(task.base_seed, 8, task.repeat, 1, j)
        history = len(memory)
        rec = agent.drive(make_sim(office, s),
                          start_for(office, route.start_room, s), task.time_limit_s)
        stored = memory.behaviors[memory.episode_slice(len(memory) - 1)]  # the drive, as memory keeps it
        drives.append({"drive": j, "seed": s, "history": history, "success": bool(rec.success),
                       "time_s": float(rec.time_s), "path_length_m": float(rec.path_length_m),
                       "events": int(rec.log.events), "collisions": int(rec.collisions),
                       "matching_cycles": len(rec.log.matching_s),
                       "behavior_changes": int(np.count_nonzero(stored[1:] != stored[:-1]))})
        j += 1
    episodes = []
    for i in range(len(memory)):
        ep = memory.episode(i)
        episodes.append(EpisodeData(np.array(ep.observations), np.array(ep.behaviors), bool(ep.reached), 0.0, 0.0,
                                    int(ep.behaviors.size), None if ep.ticks is None else np.array(ep.ticks)))
    goals = np.array(memory.goals)
    return HistoryRepetition(task, episodes, goals, drives)


def history_runs(ctx: Context) -> list[HistoryRepetition]:
    """The repetitions of both conditions for this context, computed once and shared by Figs 8-10."""
    key = "history_runs"
    if key not in ctx.cache:
        repeats = ctx.pick(4, 2, 1)
        max_history = ctx.pick(100, 30, 6)
        tasks = [HistoryTask(r, h, max_history, ctx.seed) for r in range(repeats) for h in CONDITIONS]
        ctx.cache[key] = ctx.runner.map(history_repetition, tasks)
    runs: list[HistoryRepetition] = ctx.cache[key]
    return runs


def replay_timings(
    rep: HistoryRepetition, sizes: list[int], backend: Backend, max_cycles: int | None = None
) -> dict[int, dict[str, list[float]]]:
    """Re-time the real matching cycles of each drive, in this process, one cycle at a time.

    For history size h the matcher tracks what the agent recalled with h episodes in memory
    (Eq 10 on the first h goals: the K = 5 latest, or all) and is fed the events of the drive
    made at that size (episode h: its observations and the behaviors executed up to them), as the
    agent did; the arrival event, which is not matched, is left out.
    """
    cfg = config_for(rep.task.config).with_(recollection__history=rep.task.history)
    sigma = sigma_vector(cfg.likelihood.sigma, OBS_DIM)
    goal = goal_for_room(load_map(load_route(ROUTE).map), load_route(ROUTE).goal_room).vector
    out: dict[int, dict[str, list[float]]] = {}
    enabled = gc.isenabled()
    gc.disable()
    try:
        for h in sizes:
            if h >= len(rep.episodes):
                continue
            positions = recall(goal, rep.goals[:h], 1.0 / sigma, cfg.recollection)
            chains = [Chain(int(p), rep.episodes[int(p)].observations, rep.episodes[int(p)].behaviors)
                      for p in positions]
            matcher = EventMatcher.from_config(cfg, sigma, backend=backend)
            matcher.track(chains)
            stream = rep.episodes[h]
            n = stream.behaviors.size - 1
            if max_cycles is not None:
                n = min(n, max_cycles)
            matcher.update(stream.observations[0], int(stream.behaviors[0]))  # warm-up
            matcher.reset()
            t: dict[str, list[float]] = {"total": [], "sensor": [], "motion": [], "recalled": [float(len(chains))],
                                         "recalled_events": [float(sum(c.behaviors.size for c in chains))]}
            for i in range(n):
                t0 = time.perf_counter()
                matcher.update(stream.observations[i], int(stream.behaviors[i]))
                t["total"].append(time.perf_counter() - t0)
                t["sensor"].append(matcher.last_sensor_s)
                t["motion"].append(matcher.last_motion_s)
            out[h] = t
    finally:
        if enabled:
            gc.enable()
    return out
