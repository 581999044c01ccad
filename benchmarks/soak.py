"""Soak: 10^5 control cycles of ``EpisodicSubsystem.step`` while the memory grows past 500 episodes.

No MuJoCo: the observations are synthetic corridor readings (16 sonars seeing look-alike doors,
with noise and dropouts, 16 silent bumpers), the same route replayed each episode with a jittered
pace. The first episodes are demonstrations (the behaviors switch at fixed places); AIR then drives
every later episode itself, and every episode is stored in a SQLite memory file, as in a long run.

Printed: CPU time per cycle over the run (median of the first 10 % of cycles vs the last 10 %, for all
cycles and for the cycles that sampled an event and matched), with the capped history (K latest
episodes, the default) that keeps the matching cost independent of the memory's size; and resident
memory (RSS) growth vs. the bytes of the memory's arrays.

    python -m benchmarks.soak [--cycles 100000] [--history capped|full]
"""

from __future__ import annotations

import argparse
import resource
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from episodic_air.agent_config import air_config_for_pioneer
from episodic_air.config import default_config
from episodic_air.episodic.goals import Goal, GoalRegistry
from episodic_air.episodic.subsystem import EpisodicSubsystem
from episodic_air.memory import EpisodicMemory

__all__ = ["SoakResult", "corridor_route", "main", "soak"]

M = 32
DEMOS = 5
BEHAVIORS = 4  # behavior ids 0..3 along the route: exit, turn, follow, enter


def _rss_mb() -> float:
    """Current resident set size (MB), from /proc (falls back to the peak from getrusage)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:  # pragma: no cover - not Linux
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def corridor_route(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Noise-free readings of an ``n``-tick corridor run, and the behavior the operator uses at each tick.

    Left/right side sonars read 1 m of wall or 3 m at a door (doors every 25 / 35 ticks, look-alike);
    the front sonars see the corridor's end come closer; the bumpers stay silent.
    """
    obs = np.zeros((n, M))
    for i in range(n):
        row = np.full(16, 1.0)
        row[0:4] = 3.0 if (i // 5) % 5 == 2 else 1.0
        row[4:8] = max(5.0 - 4.7 * i / n, 0.3)
        row[8:12] = 3.0 if (i // 7) % 5 == 3 else 1.0
        row[12:16] = min(0.3 + 4.7 * i / n, 5.0)
        obs[i, :16] = row
    behaviors = np.minimum((np.arange(n) * BEHAVIORS) // n, BEHAVIORS - 1)
    return obs, behaviors


@dataclass
class SoakResult:
    """Figures of one soak run."""

    cycles: int
    episodes: int
    events: int
    seconds: float
    median_first_us: float
    median_last_us: float
    event_median_first_us: float
    event_median_last_us: float
    rss_start_mb: float
    rss_warm_mb: float
    rss_end_mb: float
    array_mb: float

    @property
    def drift(self) -> float:
        """Median cycle time, last 10 % of cycles over AIR's first 10 % (after the demonstrations)."""
        return self.median_last_us / self.median_first_us

    @property
    def event_drift(self) -> float:
        """The same, for the cycles that sampled an event (recollection, matching, selection ran)."""
        return self.event_median_last_us / self.event_median_first_us


def soak(cycles: int = 100_000, ticks_per_episode: int = 180, history: str = "capped", seed: int = 0,
         path: Path | None = None) -> SoakResult:
    """Run ``cycles`` control cycles; episodes of about ``ticks_per_episode`` ticks each (see the module doc)."""
    rng = np.random.default_rng(seed)
    cfg = air_config_for_pioneer(default_config()).with_(recollection__history=history)
    base, schedule = corridor_route(ticks_per_episode)
    goal = Goal("end", base[-1])
    with tempfile.TemporaryDirectory() as tmp:
        mem = EpisodicMemory.open(path or Path(tmp) / "soak.sqlite", M)
        sub = EpisodicSubsystem(cfg, mem, GoalRegistry(M, [goal]), mu={goal.name: 1.0})
        times = np.empty(cycles, np.int64)
        event = np.zeros(cycles, np.bool_)
        rss_start = rss_warm = _rss_mb()
        tenth = max(cycles // 10, 1)
        t_start = time.perf_counter()
        c = 0
        c_air = cycles  # the first cycle AIR drives (after the demonstrations)
        while c < cycles:
            demo = len(mem) < DEMOS
            c_air = c_air if demo else min(c_air, c)
            n = int(ticks_per_episode * rng.uniform(0.85, 1.15))  # the pace differs each run
            idx = np.minimum((np.arange(n) * ticks_per_episode) // n, ticks_per_episode - 1)
            executed = int(schedule[0])
            for j, i in enumerate(idx):
                if c >= cycles:
                    break
                o = base[i].copy()
                o[:16] += rng.normal(0.0, 0.05, 16)
                o[:16][rng.random(16) < 0.02] = 5.0
                np.clip(o[:16], 0.0, 5.0, out=o[:16])
                last = j == n - 1
                t0 = time.process_time_ns()  # CPU time: other processes on the machine do not count
                if demo:
                    b = int(schedule[i])
                    d = sub.step(o, b, goal_reached=last, force_event=b != executed, select=False)
                    executed = b
                else:
                    d = sub.step(o, executed, goal_reached=last)
                    executed = d.behavior
                times[c] = time.process_time_ns() - t0
                event[c] = bool(d.matches)
                c += 1
                if c == c_air + tenth:  # warmed up (numba compiled, caches filled)
                    rss_warm = _rss_mb()
            if sub.open_events:
                sub.close_episode(reached=False)  # cut by the cycle budget
        seconds = time.perf_counter() - t_start
        rss_end = _rss_mb()
        arrays = sum(a.nbytes for a in (mem.observations, mem.behaviors, mem.rewards, mem.ticks, mem.offsets, mem.goals,
                                         mem.episode_ids, mem.reached))
        episodes, events = len(mem), mem.n_events
        mem.close()
    ev_idx = np.flatnonzero(event)
    ev_first = ev_idx[(ev_idx >= c_air) & (ev_idx < c_air + tenth)]  # AIR's first 10 % of cycles
    ev_last = ev_idx[ev_idx >= cycles - tenth]
    return SoakResult(
        cycles=cycles,
        episodes=episodes,
        events=events,
        seconds=seconds,
        median_first_us=float(np.median(times[c_air : c_air + tenth])) / 1e3,
        median_last_us=float(np.median(times[-tenth:])) / 1e3,
        event_median_first_us=float(np.median(times[ev_first])) / 1e3 if ev_first.size else float("nan"),
        event_median_last_us=float(np.median(times[ev_last])) / 1e3 if ev_last.size else float("nan"),
        rss_start_mb=rss_start,
        rss_warm_mb=rss_warm,
        rss_end_mb=rss_end,
        array_mb=arrays / 2**20,
    )


def report(r: SoakResult, history: str) -> str:
    """The figures, one per line."""
    return "\n".join([
        f"soak ({history} history): {r.cycles} cycles in {r.seconds:.1f} s ({r.cycles / r.seconds:,.0f} cycles/s), "
        f"memory grew to {r.episodes} episodes / {r.events} events",
        f"  cycle time, median: AIR's first 10 % {r.median_first_us:.1f} us, last 10 % {r.median_last_us:.1f} us "
        f"(drift x{r.drift:.2f})",
        f"  event cycles (recall + match + select), median: first 10 % {r.event_median_first_us:.1f} us, "
        f"last 10 % {r.event_median_last_us:.1f} us (drift x{r.event_drift:.2f})",
        f"  RSS: {r.rss_start_mb:.1f} MB at start, {r.rss_warm_mb:.1f} MB after AIR's first 10 % of cycles, "
        f"{r.rss_end_mb:.1f} MB at end (+{r.rss_end_mb - r.rss_warm_mb:.1f} MB while the memory grew); "
        f"the memory's arrays hold {r.array_mb:.2f} MB",
    ])


def main(argv: list[str] | None = None) -> None:
    """Command line: run the soak and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=100_000)
    parser.add_argument("--ticks-per-episode", type=int, default=180)
    parser.add_argument("--history", choices=["capped", "full"], default="capped")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    r = soak(args.cycles, args.ticks_per_episode, args.history, args.seed)
    print(report(r, args.history))


if __name__ == "__main__":
    main()
