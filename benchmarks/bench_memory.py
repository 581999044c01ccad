"""Resident memory of 10^6 stored events, measured in a fresh subprocess.

``rss_ratio_1e6``: RSS growth (``/proc/self/statm``) from an empty interpreter with everything
imported and the kernels compiled, to an ``EpisodicMemory`` holding one episode of 10^6 events
(m = 32) *and* an ``EventMatcher`` (numba) tracking it after one update, divided by the raw arrays'
bytes (observations 8 m + behavior 4 + reward 8 bytes per event). The readings are written straight
into the memory (the episode's input arrays are freed before the measure).
"""

from __future__ import annotations

import json
import subprocess
import sys

__all__ = ["run"]

_CHILD = r"""
import gc, json, os
import numpy as np
from episodic_air.config import MatchingConfig
from episodic_air.episodic.matching import Chain, EventMatcher
from episodic_air.memory import Episode, EpisodicMemory

PAGE = os.sysconf("SC_PAGE_SIZE")
def rss():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * PAGE

M, N = 32, 1_000_000
warm = EventMatcher(MatchingConfig(), np.full(M, 0.5))  # compile/load the kernels first
warm.track([Chain(0, np.zeros((3, M)), np.zeros(3, np.int32))])
warm.update(np.zeros(M), 0)
gc.collect()
base = rss()
mem = EpisodicMemory(M)
rng = np.random.default_rng(0)
ep = Episode(observations=rng.uniform(0, 5, (N, M)), behaviors=rng.integers(0, 3, N).astype(np.int32),
             rewards=np.zeros(N), goal=np.zeros(M))
mem.append_episode(ep)
del ep
gc.collect()
sl = mem.episode_slice(0)
mt = EventMatcher(MatchingConfig(), np.full(M, 0.5))
mt.track([Chain(1, mem.observations[sl], mem.behaviors[sl])])
mt.update(mem.observations[5], 1)
gc.collect()
grown = rss() - base
raw = N * (8 * M + 4 + 8)
print(json.dumps({"rss_growth_mb": grown / 2**20, "raw_mb": raw / 2**20, "rss_ratio_1e6": grown / raw}))
"""


def run() -> dict[str, float]:
    res = subprocess.run([sys.executable, "-c", _CHILD], capture_output=True, text=True, check=True)
    out: dict[str, float] = json.loads(res.stdout.strip().splitlines()[-1])
    print(f"10^6 events: RSS +{out['rss_growth_mb']:.0f} MB for {out['raw_mb']:.0f} MB of raw arrays "
          f"(ratio {out['rss_ratio_1e6']:.2f})")
    return out


if __name__ == "__main__":
    print(run())
