"""Several processes appending to one memory file at once: every episode is stored, in file order, none refused.

The writers are separate processes (SQLite's locks are between processes), started together and each
opened on the file before any of them appends, so every writer but the first appends to a file that
has grown since it read it: the case that used to be refused.
"""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from memhelpers import make_episode

from episodic_air.memory import Episode, EpisodicMemory, inspect_memory, sqlite_store

SRC = str(Path(__file__).resolve().parents[2] / "src")
M = 6
WRITER = """
import json, sys, time
from pathlib import Path
import numpy as np
from episodic_air.memory import Episode, EpisodicMemory

path, w, count, go = Path(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), Path(sys.argv[4])

def episode(w, j):
    rng = np.random.default_rng([w, j])
    n = int(rng.integers(1, 9))
    return Episode(observations=rng.normal(size=(n, 6)), behaviors=rng.integers(0, 3, size=n),
                   rewards=rng.normal(size=n), goal=rng.uniform(size=6), goal_name=f"w{w}-e{j}")

with EpisodicMemory.open(path, 6) as memory:
    Path(f"{path}.ready-{w}").write_text("")
    while not go.exists():
        time.sleep(0.005)
    behaviors = [memory.behavior_id("shared"), memory.behavior_id(f"own-{w}")]
    ids = []
    with memory.provenance("demonstration", w):
        for j in range(count):
            ids.append(memory.append_episode(episode(w, j)))
    print(json.dumps({"ids": ids, "behaviors": behaviors, "names": memory.goal_names,
                      "episode_ids": [int(i) for i in memory.episode_ids], "table": memory.behaviors_table()}))
"""


def _episode(w: int, j: int) -> Episode:
    """The episode writer ``w`` appends as its ``j``-th (the same draws as the writer script's)."""
    rng = np.random.default_rng([w, j])
    n = int(rng.integers(1, 9))
    return Episode(observations=rng.normal(size=(n, M)), behaviors=rng.integers(0, 3, size=n),
                   rewards=rng.normal(size=n), goal=rng.uniform(size=M), goal_name=f"w{w}-e{j}")


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}


@pytest.mark.parametrize(("writers", "count"), [(4, 5), (2, 12)])
def test_writers_started_together_store_every_episode(tmp_path: Path, writers: int, count: int) -> None:
    path, go = tmp_path / "m.sqlite", tmp_path / "go"
    EpisodicMemory(M, path).close()
    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    procs = [subprocess.Popen([sys.executable, str(script), str(path), str(w), str(count), str(go)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env())
             for w in range(writers)]
    deadline = time.monotonic() + 120
    while not all(Path(f"{path}.ready-{w}").exists() for w in range(writers)):  # every writer has read the file
        assert time.monotonic() < deadline and all(p.poll() is None for p in procs), [p.communicate() for p in procs]
        time.sleep(0.01)
    go.write_text("")
    results = []
    for p in procs:
        out, err = p.communicate(timeout=120)
        assert p.returncode == 0, err
        results.append(json.loads(out.splitlines()[-1]))

    info = inspect_memory(path)
    stored = info["episodes"]
    assert len(stored) == writers * count  # none lost
    assert [e["id"] for e in stored] == list(range(1, writers * count + 1))
    expected = {f"w{w}-e{j}": _episode(w, j) for w in range(writers) for j in range(count)}
    assert sorted(e["goal_name"] for e in stored) == sorted(expected)
    with EpisodicMemory.open(path, readonly=True) as ro:
        for i, e in enumerate(stored):
            assert ro.episode(i) == expected[e["goal_name"]]
            assert e["kind"] == "demonstration" and e["goal_name"].startswith(f"w{e['seed']}-")
        file_names = ro.goal_names
    for w, r in enumerate(results):  # each writer's own episodes, in its order, under the ids it was given
        assert [file_names[i - 1] for i in r["ids"]] == [f"w{w}-e{j}" for j in range(count)]
        k = len(r["names"])  # what the writer holds is the file's first k episodes, in file order
        assert r["names"] == file_names[:k] and r["episode_ids"] == list(range(1, k + 1))
    # the registry: every spec once, ids 0..n-1, the same id in every writer
    assert sorted(info["behaviors"].values()) == sorted(["shared", *(f"own-{w}" for w in range(writers))])
    assert sorted(int(i) for i in info["behaviors"]) == list(range(writers + 1))
    ids = {spec: int(i) for i, spec in info["behaviors"].items()}
    for w, r in enumerate(results):
        assert r["behaviors"] == [ids["shared"], ids[f"own-{w}"]]
    assert not Path(f"{path}-journal").exists()


def test_a_lock_held_too_long_is_waited_for_with_a_message_and_the_episode_kept(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "m.sqlite"
    memory = EpisodicMemory(4, path)
    monkeypatch.setattr(sqlite_store, "LOCK_WAIT_S", 0.2)
    held, hold_s = threading.Event(), 1.5

    def hold() -> None:
        conn = sqlite3.connect(path, isolation_level=None)
        conn.execute("BEGIN IMMEDIATE")  # another writer's lock
        held.set()
        time.sleep(hold_s)
        conn.execute("COMMIT")
        conn.close()

    thread = threading.Thread(target=hold)
    thread.start()
    held.wait(10)
    start = time.monotonic()
    assert memory.append_episode(make_episode(4, seed=7)) == 1
    waited = time.monotonic() - start
    thread.join()
    err = capsys.readouterr().err.strip().splitlines()
    assert waited >= hold_s - 0.3
    assert len(err) >= 3 and all("write lock" in line and "still waiting" in line and str(path) in line
                                 for line in err), err
    memory.close()
    with EpisodicMemory.open(path, readonly=True) as ro:
        assert list(ro) == [make_episode(4, seed=7)]


def test_an_unlocked_append_says_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with EpisodicMemory(4, tmp_path / "m.sqlite") as memory:
        memory.append_episode(make_episode(4, seed=1))
    assert capsys.readouterr().err == ""


def test_behaviors_registered_by_two_connections_get_one_id_each(tmp_path: Path) -> None:
    path = tmp_path / "m.sqlite"
    a, b = EpisodicMemory(3, path), EpisodicMemory.open(path)
    assert a.behavior_id("x") == 0
    assert b.behavior_id("y") == 1  # b had not read x: it learns it while registering y
    assert b.behavior_id("x") == 0 and b.behaviors_table() == {0: "x", 1: "y"}
    assert a.behavior_id("y") == 1 and a.behaviors_table() == {0: "x", 1: "y"}
    a.close()
    b.close()
    assert inspect_memory(path)["behaviors"] == {0: "x", 1: "y"}


def test_four_train_commands_started_together_store_four_demonstrations(tmp_path: Path) -> None:
    """``episodic-air train`` x 4 on one new memory file at once (about 30 s on two busy cores)."""
    memory = tmp_path / "m.sqlite"
    seeds = [1, 2, 3, 4]
    procs = [subprocess.Popen([sys.executable, "-m", "episodic_air.cli", "train", "--memory", str(memory), "--map",
                               "tiny", "--from", "1", "--to", "2", "--seed", str(k)], cwd=tmp_path, env=_env(),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for k in seeds]
    recorded = []
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
        recorded.append(int(out.split("recorded episode ")[1].split()[0]))
    episodes = inspect_memory(memory)["episodes"]
    assert len(episodes) == len(seeds) and sorted(recorded) == [1, 2, 3, 4]
    assert sorted(e["seed"] for e in episodes) == seeds
    assert {e["id"]: e["seed"] for e in episodes} == dict(zip(recorded, seeds, strict=True))
    assert all(e["kind"] == "demonstration" and e["goal_name"] == "room2" for e in episodes)
