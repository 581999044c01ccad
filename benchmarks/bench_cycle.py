"""A whole AIR cycle and recollection.

* ``air_cycle_k5_n200_us``: ``EpisodicSubsystem.step`` on an event-sampling tick (``force_event``:
  goal, sampling, reward, recollection, matching, selection) with K = 5 recalled episodes of 200
  events, m = 32, numba matcher, utilities cached (episodes are immutable);
  ``air_cycle_over_matching``: that cycle over the matching alone (a second ``EventMatcher`` tracking
  the same five episodes, fed the same readings), the two called alternately;
* ``recollection_1e5_ms``: ``recall`` (Eq 9-10) over 10^5 stored episode goals, m = 32 (a cold pass);
  ``recollection_over_pass``: it over one ``goals.sum()`` pass over the same (10^5, 32) goals, alternately;
* ``recollection_1e5_cycle_ms``: the subsystem's incremental :class:`Recollector` at 10^5 episodes,
  one episode appended per call (what a cycle pays); ``recollection_cycle_over_cold``: it over the cold pass.
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_matching import M, _interleaved, median_time, readings
from episodic_air.config import AIRConfig, RecollectionConfig
from episodic_air.episodic.goals import Goal, GoalRegistry
from episodic_air.episodic.matching import Chain, EventMatcher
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

    for _ in range(20):
        tick()
    # The matching alone: a second matcher over the same five episodes, fed the same readings.
    alone = EventMatcher.from_config(sub.config, sub.sigma)
    alone.track([Chain(int(mem.episode_ids[p]), mem.observations[mem.episode_slice(p)],
                       mem.behaviors[mem.episode_slice(p)]) for p in range(len(mem) - 1, -1, -1)])
    state_m = {"t": 1}

    def match() -> object:
        t = 1 + state_m["t"] % 150
        state_m["t"] += 1
        return alone.update(drive[t], 0)

    cycle_s, match_s = _interleaved(tick, match, 3000)
    out = {"air_cycle_k5_n200_us": cycle_s * 1e6, "matching_alone_k5_n200_us": match_s * 1e6,
           "air_cycle_over_matching": cycle_s / match_s}
    print(f"AIR cycle, K=5 x n=200: {cycle_s * 1e6:.1f} us; the matching alone {match_s * 1e6:.1f} us: "
          f"ratio {cycle_s / match_s:.2f}")

    goals = rng.uniform(0.0, 5.0, (100_000, M))
    inv_sigma = np.full(M, 2.0)
    cfg = RecollectionConfig(theta_rho=0.5)
    cold, goals_pass = _interleaved(lambda: recall(goals[-1], goals, inv_sigma, cfg), lambda: goals.sum(), 50)
    out["recollection_1e5_ms"] = cold * 1e3
    out["goals_pass_1e5_ms"] = goals_pass * 1e3
    out["recollection_over_pass"] = cold / goals_pass
    print(f"recollection over 1e5 episodes: {cold * 1e3:.2f} ms (one cold pass, stateless recall); "
          f"goals.sum() {goals_pass * 1e3:.2f} ms: ratio {cold / goals_pass:.2f}")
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
    out["recollection_cycle_over_cold"] = cyc / out["recollection_1e5_ms"]
    print(f"recollection per cycle at 1e5 episodes (incremental, +1 episode): {cyc:.4f} ms")
    return out


if __name__ == "__main__":
    print(run())
