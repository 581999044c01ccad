"""Helpers for the crash tests: run the recorder (or ``episodic-air train``), SIGKILL it, check the file."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from episodic_air.memory import EpisodicMemory
from tests.reliability.recorder import checksum, episode_checksum, expected_episode

ROOT = Path(__file__).resolve().parents[2]
RECORDER = Path(__file__).with_name("recorder.py")
PYTHON = sys.executable
CLI = str(Path(PYTHON).with_name("episodic-air"))
ENV = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}


@dataclass
class KillLog:
    """What the kill loop saw: kills, acknowledged episodes, and episodes lost (must stay 0)."""

    kills: int = 0
    acknowledged: dict[int, tuple[int, str]] = field(default_factory=dict)  # id -> (position, checksum)
    lost: list[int] = field(default_factory=list)
    unacknowledged_committed: int = 0
    episodes: int = 0


def file_checksums(path: Path) -> tuple[list[int], list[str]]:
    """Ids and per-episode checksums of every episode in the file, read through a fresh read-only open."""
    with EpisodicMemory.open(path, readonly=True) as mem:
        off = mem.offsets
        ids = [int(i) for i in mem.episode_ids]
        sums = [
            checksum(
                mem.observations[off[p] : off[p + 1]],
                mem.behaviors[off[p] : off[p + 1]],
                mem.rewards[off[p] : off[p + 1]],
                mem.goals[p],
            )
            for p in range(len(ids))
        ]
    return ids, sums


def kill_recorder_repeatedly(path: Path, kills: int, rng: np.random.Generator, max_events: int = 100) -> KillLog:
    """Start the recorder on ``path`` ``kills`` times, SIGKILL it at a random moment each time, and
    check after each kill that the file opens, holds exactly the expected episode at every position
    (nothing partial), and holds every acknowledged episode (id, position, checksum)."""
    log = KillLog()
    expected: list[str] = []  # checksum of the expected episode at each position, extended lazily
    for _ in range(kills):
        proc = subprocess.Popen(
            [PYTHON, str(RECORDER), str(path), str(max_events)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=ENV, text=True,
        )
        assert proc.stdout is not None
        # half the kills land anywhere (also while opening), half once recording has begun
        if rng.random() < 0.5:
            time.sleep(float(rng.uniform(0.0, 0.8)))
        else:
            first = proc.stdout.readline()
            assert first.startswith("open"), first + (proc.stderr.read() if proc.stderr else "")
            time.sleep(float(rng.uniform(0.0, 0.25)))
        proc.send_signal(signal.SIGKILL)
        out, err = proc.communicate()
        assert proc.returncode == -signal.SIGKILL, err  # it was still running: killed, not crashed
        log.kills += 1
        for line in out.splitlines():
            if line.startswith("open"):
                continue
            ep_id, pos, digest = line.split()
            log.acknowledged[int(ep_id)] = (int(pos), digest)
        if not path.exists():  # killed before the memory file was created
            assert not log.acknowledged
            continue
        ids, sums = file_checksums(path)
        with EpisodicMemory.open(path, readonly=True) as mem:
            table = set(mem.behaviors_table().values())
        for p in range(0, len(ids), 5):  # the recorder registers one before the episode at p
            assert f"behavior-{p}" in table, p
        while len(expected) < len(ids):
            expected.append(episode_checksum(expected_episode(len(expected), max_events)))
        assert sums == expected[: len(ids)], "an episode in the file is not the one written (partial or corrupt)"
        assert ids == sorted(ids) and len(set(ids)) == len(ids)
        present = dict(zip(ids, range(len(ids)), strict=True))
        for ep_id, (pos, digest) in log.acknowledged.items():
            if present.get(ep_id) != pos or sums[pos] != digest:
                log.lost.append(ep_id)
        acked_positions = {pos for pos, _ in log.acknowledged.values()}
        log.unacknowledged_committed = len(set(range(len(ids))) - acked_positions)
        log.episodes = len(ids)
    return log


def inspect_json(path: Path) -> dict[str, object]:
    """``episodic-air inspect --json PATH`` in another process."""
    res = subprocess.run([CLI, "inspect", str(path), "--json"], capture_output=True, text=True, env=ENV, timeout=60)
    assert res.returncode == 0, res.stderr
    data: dict[str, object] = json.loads(res.stdout)
    return data


def check_inspect_snapshot(info: dict[str, object], max_events: int = 100) -> int:
    """Every episode listed by ``inspect --json`` is exactly the recorder's episode at its position."""
    episodes = info["episodes"]
    assert isinstance(episodes, list)
    for p, e in enumerate(episodes):
        ep = expected_episode(p, max_events)
        assert e["events"] == len(ep), p
        assert e["total_reward"] == float(ep.rewards.sum()), p
        assert e["goal"] == [float(v) for v in ep.goal], p
        assert e["behaviors_used"] == [int(b) for b in np.unique(ep.behaviors)], p
        assert e["goal_name"] == ep.goal_name and e["reached"] == ep.reached, p
    return len(episodes)
