"""Determinism: one seed, one trajectory and one memory file, in-process, in a spawned pool, via the CLI."""

from __future__ import annotations

import json
import multiprocessing
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from episodic_air.agent import AIRAgent
from episodic_air.cli import main
from episodic_air.config import default_config
from episodic_air.memory import EpisodicMemory
from episodic_air.routes import load_route
from episodic_air.world.maps import load_map
from episodic_air.world.simulation import OfficeSimulation, start_pose
from tests.reliability.crashlib import CLI, ENV

TINY = ["--route", "tiny_room1_to_room2"]
ARRAYS = ("observations", "behaviors", "rewards", "offsets", "goals", "episode_ids", "reached")


def record_and_drive(path: str, seed: int) -> list[tuple[float, float, float]]:
    """``episodic-air train`` (one demonstration) into ``path``, then AIR drives with seed ``seed``:
    returns AIR's ground-truth trajectory. Module-level, so a spawned pool can run it."""
    assert main(["train", "--memory", path, "--seed", str(seed), *TINY]) == 0
    route = load_route("tiny_room1_to_room2")
    office = load_map(route.map)
    with EpisodicMemory.open(path) as mem:
        agent = AIRAgent(mem, office, route.goal_room, default_config())
        sim = OfficeSimulation(office, seed=seed, sonar_noise_sigma=0.05, dropout_prob=0.02)
        run = agent.drive(sim, start_pose(office, route.start_room, np.random.default_rng(seed)), time_limit_s=60.0)
    return run.poses


def contents(path: Path) -> dict[str, Any]:
    """Everything a memory file holds, as bytes (arrays) and plain values."""
    with EpisodicMemory.open(path, readonly=True) as mem:
        out: dict[str, Any] = {a: np.ascontiguousarray(getattr(mem, a)).tobytes() for a in ARRAYS}
        out.update(goal_names=mem.goal_names, table=mem.behaviors_table(), k=len(mem))
    return out


def _assert_same(a: dict[str, Any], b: dict[str, Any]) -> None:
    assert a.keys() == b.keys()
    for key in a:
        assert a[key] == b[key], key


@pytest.mark.parametrize("start", [pytest.param("fork"), pytest.param("spawn", marks=pytest.mark.slow)])
def test_same_seed_same_trajectory_and_memory_in_process_and_in_a_pool(tmp_path: Path, start: str) -> None:
    """A forked worker (fast suite) or a spawned one, which imports everything afresh (slow suite)."""
    here = record_and_drive(str(tmp_path / "here.sqlite"), 3)
    with multiprocessing.get_context(start).Pool(1) as pool:
        there = pool.apply(record_and_drive, (str(tmp_path / "there.sqlite"), 3))
    assert len(here) > 50 and here == there  # bit-identical floats
    a, b = contents(tmp_path / "here.sqlite"), contents(tmp_path / "there.sqlite")
    assert a["k"] == 2  # the demonstration and AIR's run
    _assert_same(a, b)
    # and a different seed really is different (the comparison can fail)
    other = tmp_path / "other.sqlite"
    assert main(["train", "--memory", str(other), "--seed", "4", *TINY]) == 0
    assert contents(other)["observations"] != a["observations"][: len(contents(other)["observations"])]


@pytest.mark.slow
def test_same_seed_same_files_from_separate_cli_processes(tmp_path: Path) -> None:
    for name in ("a", "b"):
        for seed in (1, 2):
            res = subprocess.run([CLI, "train", "--memory", str(tmp_path / f"{name}.sqlite"), "--seed", str(seed),
                                  *TINY], capture_output=True, text=True, env=ENV, timeout=300)
            assert res.returncode == 0, res.stderr
        res = subprocess.run([CLI, "demo", "--out", str(tmp_path / f"demo_{name}"), "--demos", "2", "--seed", "5",
                              "--no-gif", *TINY], capture_output=True, text=True, env=ENV, timeout=600)
        assert res.returncode in (0, 1), res.stderr
    _assert_same(contents(tmp_path / "a.sqlite"), contents(tmp_path / "b.sqlite"))
    _assert_same(contents(tmp_path / "demo_a" / "memory.sqlite"), contents(tmp_path / "demo_b" / "memory.sqlite"))
    sa = json.loads((tmp_path / "demo_a" / "summary.json").read_text())
    sb = json.loads((tmp_path / "demo_b" / "summary.json").read_text())
    assert sa == sb
