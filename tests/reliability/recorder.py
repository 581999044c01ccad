"""A recording process for the crash tests: appends deterministic episodes to a memory file forever.

Run as ``python recorder.py PATH [MAX_EVENTS [PAUSE_S]]``. The episode at position p of the file is always
``expected_episode(p)``, so a reader can check any episode it finds, acknowledged or not. After each
append commits, one line ``<episode id> <position> <checksum>`` is printed and flushed: the parent
kills this process at random moments and then checks that every acknowledged episode survived.
"""

from __future__ import annotations

import hashlib
import sys
import time

import numpy as np

from episodic_air.memory import Episode, EpisodicMemory

M = 32


def expected_episode(position: int, max_events: int = 100) -> Episode:
    """The episode the recorder stores at ``position`` (0-based): sizes 1..max_events, mixed."""
    rng = np.random.default_rng([7919, position])
    n = int(rng.integers(1, max_events + 1))
    return Episode(
        observations=rng.uniform(0.0, 5.0, size=(n, M)),
        behaviors=rng.integers(0, 6, size=n),
        rewards=rng.normal(size=n),
        goal=rng.uniform(0.0, 5.0, size=M),
        goal_name=f"goal{position % 3}",
        reached=bool(position % 2),
    )


def checksum(observations: np.ndarray, behaviors: np.ndarray, rewards: np.ndarray, goal: np.ndarray) -> str:
    """sha256 over the exact bytes of an episode's arrays (little-endian float64 / int32)."""
    h = hashlib.sha256()
    for a, dt in ((observations, "<f8"), (behaviors, "<i4"), (rewards, "<f8"), (goal, "<f8")):
        h.update(np.ascontiguousarray(a, dtype=dt).tobytes())
    return h.hexdigest()


def episode_checksum(ep: Episode) -> str:
    """:func:`checksum` of an :class:`Episode`."""
    return checksum(ep.observations, ep.behaviors, ep.rewards, ep.goal)


def main(argv: list[str]) -> None:
    path = argv[0]
    max_events = int(argv[1]) if len(argv) > 1 else 100
    pause = float(argv[2]) if len(argv) > 2 else 0.0
    with EpisodicMemory.open(path, M) as mem:
        print(f"open {len(mem)}", flush=True)
        while True:
            position = len(mem)
            if position % 5 == 0:  # the behavior registry is written in its own transactions too
                mem.behavior_id(f"behavior-{position}")
            ep = expected_episode(position, max_events)
            ep_id = mem.append_episode(ep)
            print(f"{ep_id} {position} {episode_checksum(ep)}", flush=True)
            if pause:
                time.sleep(pause)


if __name__ == "__main__":
    main(sys.argv[1:])
