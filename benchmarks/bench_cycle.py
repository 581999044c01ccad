"""A whole AIR cycle and recollection (issue 7).

* ``air_cycle_k5_n200_us``: ``EpisodicSubsystem.step`` on an event-sampling tick (``force_event``:
  goal, sampling, reward, recollection, matching, selection) with K = 5 recalled episodes of 200
  events, m = 32, numba matcher, utilities cached (episodes are immutable);
* ``recollection_1e5_ms``: ``recall`` (Eq 9-10) over 10^5 stored episode goals, m = 32 (a cold pass);
* ``recollection_1e5_cycle_ms``: the subsystem's incremental :class:`Recollector` at 10^5 episodes,
  one episode appended per call (what a cycle pays).
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_matching import M, median_time, readings
from episodic_air.config import AIRConfig, RecollectionConfig
from episodic_air.episodic.goals import Goal, GoalRegistry
from episodic_air.episodic.recollection import Recollector, recall
from episodic_air.episodic.subsystem import EpisodicSubsystem
from episodic_air.memory import Episode, EpisodicMemory

__all__ = ["run"]


def run() -> dict[str, float]:
    rng = np.random.default_rng(0)
    goal = np.full(M, 0.5)
    mem = EpisodicMemory(M)
    for _ in range(5):
        obs = readings(200, rng)
        beh = (np.arange(200) // 9 % 3).astype(np.int32)
        rew = np.zeros(200)
        rew[-1] = 1.0
        mem.append_episode(Episode(observations=obs, behaviors=beh, rewards=rew, goal=goal, reached=True))
    sub = EpisodicSubsystem(AIRConfig(), mem, GoalRegistry(M, [Goal("g", goal)]), mu={"g": 1.0})
    drive = readings(200, rng)
    sub.step(drive[0], 0)  # the sampler needs a previous observation: from now on every tick samples
    state = {"t": 1, "b": 0}

    def tick() -> object:
        t = 1 + state["t"] % 150
        state["t"] += 1
        d = sub.step(drive[t], state["b"], force_event=True)
        state["b"] = d.behavior
        if d.selection is None or len(d.recalled) != 5:
            raise RuntimeError(f"not a full cycle: {d}")
        return d

    out = {"air_cycle_k5_n200_us": median_time(tick, 3000, warmup=20) * 1e6}
    print(f"AIR cycle, K=5 x n=200: {out['air_cycle_k5_n200_us']:.1f} us")

    goals = rng.uniform(0.0, 5.0, (100_000, M))
    inv_sigma = np.full(M, 2.0)
    cfg = RecollectionConfig(theta_rho=0.5)
    out["recollection_1e5_ms"] = median_time(lambda: recall(goals[-1], goals, inv_sigma, cfg), 50) * 1e3
    print(f"recollection over 1e5 episodes: {out['recollection_1e5_ms']:.2f} ms (one cold pass, stateless recall)")
    # What a cycle pays in the subsystem: the Recollector keeps rho for the current goal and only
    # scores episodes appended since the last cycle (here: one new episode per call).
    more = np.concatenate([goals, rng.uniform(0.0, 5.0, (2_000, M))])
    rec = Recollector(cfg, inv_sigma)
    rec(goals[-1], more[:100_000])
    state2 = {"k": 100_000}

    def cycle() -> object:
        state2["k"] += 1
        return rec(goals[-1], more[: state2["k"]])

    out["recollection_1e5_cycle_ms"] = median_time(cycle, 1_000) * 1e3
    cyc = out["recollection_1e5_cycle_ms"]
    print(f"recollection per cycle at 1e5 episodes (incremental, +1 episode): {cyc:.4f} ms")
    return out


if __name__ == "__main__":
    print(run())
