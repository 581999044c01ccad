"""What recorded an episode: the command line and the episode's number among those of its kind, stored with it."""

from __future__ import annotations

import sqlite3
import threading
from pathlib import Path

from memhelpers import make_episode

from episodic_air.memory import EpisodicMemory, inspect_memory
from episodic_air.memory.file_format import SCHEMA_VERSION, UPGRADES
from episodic_air.memory.origin import next_origin, recorded_by


def _origins(path: Path) -> list[tuple[str | None, str | None]]:
    return [(e["kind"], e["origin"]) for e in inspect_memory(path)["episodes"]]


def test_each_kind_is_numbered_in_the_order_stored(tmp_path: Path) -> None:
    path = tmp_path / "m.sqlite"
    with EpisodicMemory(3, path) as mem, recorded_by("demo --seed 0 --demos 2"):
        for i, kind in enumerate(["demonstration", "demonstration", "own-run"]):
            with mem.provenance(kind, 0):
                mem.append_episode(make_episode(3, seed=i))
        mem.append_episode(make_episode(3, seed=9))  # no provenance kind: no origin
    assert _origins(path) == [("demonstration", "demo --seed 0 --demos 2, demonstration 1"),
                              ("demonstration", "demo --seed 0 --demos 2, demonstration 2"),
                              ("own-run", "demo --seed 0 --demos 2, own-run 1"), (None, None)]


def test_unnumbered_outside_and_nested(tmp_path: Path) -> None:
    path = tmp_path / "m.sqlite"
    with EpisodicMemory(3, path) as mem, mem.provenance("demonstration", 4):
        mem.append_episode(make_episode(3, seed=0))  # outside recorded_by: unknown
        with recorded_by("train --seed 4 --map tiny --from 1 --to 2", numbered=False):
            mem.append_episode(make_episode(3, seed=1))
            with recorded_by("demo --seed 1"):  # the inner block counts on its own
                mem.append_episode(make_episode(3, seed=2))
            mem.append_episode(make_episode(3, seed=3))
    assert [o for _, o in _origins(path)] == [None, "train --seed 4 --map tiny --from 1 --to 2",
                                              "demo --seed 1, demonstration 1",
                                              "train --seed 4 --map tiny --from 1 --to 2"]
    assert next_origin("demonstration") is None


def test_threads_count_on_their_own() -> None:
    got: dict[str, list[str | None]] = {}

    def count(name: str) -> None:
        with recorded_by(name):
            got[name] = [next_origin("own-run") for _ in range(3)]

    threads = [threading.Thread(target=count, args=(f"run{i}",)) for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert got == {f"run{i}": [f"run{i}, own-run {n}" for n in (1, 2, 3)] for i in range(3)}


def test_an_older_file_is_upgraded_with_its_origins_unknown(tmp_path: Path) -> None:
    path = tmp_path / "m.sqlite"
    with EpisodicMemory(3, path) as mem, mem.provenance("demonstration", 2):
        mem.append_episode(make_episode(3, seed=0))
    conn = sqlite3.connect(path)  # back to schema version 3: no origin column
    conn.execute("ALTER TABLE episodes DROP COLUMN origin")
    conn.execute("PRAGMA user_version = 3")
    conn.commit()
    conn.close()
    assert UPGRADES[3] == ("ALTER TABLE episodes ADD COLUMN origin TEXT",) and SCHEMA_VERSION == 4
    assert _origins(path) == [("demonstration", None)]  # read as it is
    with EpisodicMemory.open(path) as mem, recorded_by("run --seed 5", numbered=False), \
            mem.provenance("own-run", 5):
        mem.append_episode(make_episode(3, seed=1))
    assert _origins(path) == [("demonstration", None), ("own-run", "run --seed 5")]
    conn = sqlite3.connect(path)
    assert conn.execute("PRAGMA user_version").fetchone()[0] == 4
    conn.close()
