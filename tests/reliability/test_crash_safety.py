"""Crash-safe memory: SIGKILLed writers, readers in other processes, a read-only file, a full disk."""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import signal
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from episodic_air.cli import main
from episodic_air.memory import EpisodicMemory, MemoryFileError, inspect_memory
from tests.reliability.crashlib import (
    CLI,
    ENV,
    PYTHON,
    RECORDER,
    ROOT,
    check_inspect_snapshot,
    file_checksums,
    inspect_json,
    kill_recorder_repeatedly,
)
from tests.reliability.recorder import episode_checksum, expected_episode

TINY = ["--route", "tiny_room1_to_room2"]


# ---------------------------------------------------------------- SIGKILL at random moments


def test_recorder_killed_a_few_times_loses_nothing(tmp_path: Path) -> None:
    log = kill_recorder_repeatedly(tmp_path / "m.sqlite", kills=4, rng=np.random.default_rng(1))
    assert log.kills == 4 and log.lost == []
    assert log.acknowledged, "the recorder never got to commit: the kills tested nothing"
    assert log.unacknowledged_committed <= log.kills  # at most one commit per kill not yet printed


@pytest.mark.slow
def test_recorder_killed_sixty_times_loses_nothing(tmp_path: Path) -> None:
    log = kill_recorder_repeatedly(tmp_path / "m.sqlite", kills=60, rng=np.random.default_rng(2))
    print(f"\nkills survived: {log.kills}, acknowledged episodes: {len(log.acknowledged)}, "
          f"episodes in file: {log.episodes}, lost: {len(log.lost)}")
    assert log.kills == 60 and log.lost == []
    assert len(log.acknowledged) > 60


def _kill_train(mem: Path, seed: int, delay: float) -> str:
    proc = subprocess.Popen([CLI, "train", "--memory", str(mem), "--seed", str(seed), *TINY],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=ENV, text=True)
    try:
        out, _ = proc.communicate(timeout=delay)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGKILL)
        out, _ = proc.communicate()
    return out


def _train_kill_cycles(tmp_path: Path, delays: list[float]) -> int:
    """``episodic-air train`` killed after each delay: earlier episodes stay bit-identical, at most
    one new complete episode appears, and an acknowledged one ("recorded episode N") is there."""
    mem = tmp_path / "m.sqlite"
    before: list[str] = []
    ids_before: list[int] = []
    for seed, delay in enumerate(delays, start=1):
        out = _kill_train(mem, seed, delay)
        if not mem.exists():  # killed before the file was created
            assert "recorded" not in out
            continue
        ids, sums = _ids_and_sums(mem)
        assert ids[: len(ids_before)] == ids_before and sums[: len(before)] == before
        assert len(ids) - len(ids_before) <= 1
        acked = re.search(r"recorded episode (\d+)", out)
        if acked:
            assert int(acked.group(1)) == ids[-1]
        for e in inspect_memory(mem)["episodes"]:
            assert e["events"] > 0 and e["goal_name"] == "room2"
        ids_before, before = ids, sums
    return len(ids_before)


def _ids_and_sums(path: Path) -> tuple[list[int], list[str]]:
    with EpisodicMemory.open(path, readonly=True) as mem:
        return [int(i) for i in mem.episode_ids], [episode_checksum(mem.episode(p)) for p in range(len(mem))]


def test_train_killed_mid_run_leaves_a_clean_file(tmp_path: Path) -> None:
    kept = _train_kill_cycles(tmp_path, [30.0, 0.9])  # complete, then killed mid-run
    assert kept >= 1


@pytest.mark.slow
def test_train_killed_at_random_moments_leaves_a_clean_file(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    delays = [30.0] + [float(rng.uniform(0.2, 2.0)) for _ in range(14)]
    kept = _train_kill_cycles(tmp_path, delays)
    assert kept >= 1


# ---------------------------------------------------------------- readers while a writer records

READER = """
import sys, time
from episodic_air.memory import inspect_memory
from tests.reliability.crashlib import check_inspect_snapshot
path, until = sys.argv[1], time.time() + float(sys.argv[2])
counts = []
while time.time() < until:
    counts.append(check_inspect_snapshot(inspect_memory(path)))
assert counts == sorted(counts), counts
print(len(counts), counts[0], counts[-1])
"""


def test_readers_in_other_processes_see_consistent_snapshots(tmp_path: Path) -> None:
    path = tmp_path / "m.sqlite"
    writer = subprocess.Popen([PYTHON, str(RECORDER), str(path), "100", "0.01"], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, env=ENV, text=True)
    try:
        assert writer.stdout is not None
        assert writer.stdout.readline().startswith("open")
        reader = subprocess.run([PYTHON, "-c", READER, str(path), "0.6"], capture_output=True, text=True,
                                env=ENV, cwd=ROOT, timeout=60)
        assert reader.returncode == 0, reader.stderr
        n_snapshots, first, last = map(int, reader.stdout.split())
        cli_counts = [check_inspect_snapshot(inspect_json(path)) for _ in range(1)]
        assert writer.poll() is None, "the writer stopped: the readers were not concurrent"
    finally:
        writer.send_signal(signal.SIGKILL)
        writer.communicate()
    assert n_snapshots >= 5 and last > first  # the reader saw the file grow
    assert cli_counts == sorted(cli_counts) and cli_counts[0] >= last


# ---------------------------------------------------------------- read-only file, full disk


def _can_mount() -> bool:
    return os.geteuid() == 0 and shutil.which("mount") is not None


@contextlib.contextmanager
def _mounted(args: list[str], target: Path) -> Iterator[Path]:
    target.mkdir(exist_ok=True)
    res = subprocess.run(["mount", *args, str(target)], capture_output=True, text=True)
    if res.returncode != 0:
        pytest.skip(f"cannot mount ({res.stderr.strip()})")
    try:
        yield target
    finally:
        subprocess.run(["umount", "-l", str(target)], check=False)


def _fill_memory(path: Path, n: int) -> list[str]:
    with EpisodicMemory.open(path, 32) as mem:
        for p in range(n):
            mem.append_episode(expected_episode(p))
    return file_checksums(path)[1]


@pytest.mark.skipif(not _can_mount(), reason="needs root and mount for a read-only bind")
def test_read_only_bind_mount_gives_a_clear_error_and_loses_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = tmp_path / "src"
    src.mkdir()
    with EpisodicMemory.open(src / "m.sqlite", 32) as mem:  # closed cleanly: no -wal or -shm left
        for p in range(3):
            mem.append_episode(expected_episode(p))
    assert sorted(f.name for f in src.iterdir()) == ["m.sqlite"]
    sums = [episode_checksum(expected_episode(p)) for p in range(3)]
    with _mounted(["--bind", str(src)], tmp_path / "ro") as ro:
        subprocess.run(["mount", "-o", "remount,bind,ro", str(ro)], check=True)
        with pytest.raises(OSError):
            (ro / "probe").write_text("x")  # really read-only, even for root
        mem_path = ro / "m.sqlite"
        # reading works (the CLI's inspect), writing fails with one line naming the file
        assert main(["inspect", str(mem_path), "--json"]) == 0
        assert check_inspect_snapshot(json.loads(capsys.readouterr().out)) == 3
        code = main(["train", "--memory", str(mem_path), "--seed", "1", *TINY])
        err = capsys.readouterr().err.strip()
        assert code == 2, err
        assert err.startswith("episodic-air: error:") and len(err.splitlines()) == 1 and "m.sqlite" in err, err
        assert "read-only" in err, err
        with pytest.raises(MemoryFileError, match="m.sqlite"):
            with EpisodicMemory.open(mem_path, 32) as mem:
                mem.append_episode(expected_episode(3))
        # a new memory cannot be created there either
        assert main(["train", "--memory", str(ro / "new.sqlite"), *TINY]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("episodic-air: error:") and len(err.splitlines()) == 1 and "new.sqlite" in err, err
    assert file_checksums(src / "m.sqlite")[1] == sums


def test_memory_opened_readonly_refuses_appends_and_changes_nothing(tmp_path: Path) -> None:
    path = tmp_path / "m.sqlite"
    sums = _fill_memory(path, 2)
    with EpisodicMemory.open(path, readonly=True) as mem:
        with pytest.raises(MemoryFileError, match="read-only"):
            mem.append_episode(expected_episode(2))
        with pytest.raises(MemoryFileError, match="read-only"):
            mem.behavior_id("a new behavior")
    assert file_checksums(path)[1] == sums


@pytest.mark.skipif(not _can_mount(), reason="needs root and mount for a small tmpfs")
def test_full_disk_gives_a_clear_error_and_loses_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with _mounted(["-t", "tmpfs", "-o", "size=400k", "tmpfs"], tmp_path / "small") as small:
        path = small / "m.sqlite"
        filler = small / "filler"
        filler.write_bytes(b"\0" * 120_000)  # freed later, to show that recording resumes
        stored = 0
        with EpisodicMemory.open(path, 32) as mem:
            with pytest.raises(MemoryFileError) as info:
                for p in range(1000):  # ~13 kB per episode: the 400 kB disk fills
                    mem.append_episode(expected_episode(p, 100))
                    stored += 1
            msg = str(info.value)
            assert "m.sqlite" in msg and "full" in msg and "\n" not in msg, msg
            assert len(mem) == stored > 0  # the arrays hold exactly what was committed
        expected = [episode_checksum(expected_episode(p, 100)) for p in range(stored + 1)]
        assert file_checksums(path)[1] == expected[:stored]
        # the CLI on the full disk: one line, exit 2, nothing lost
        code = main(["train", "--memory", str(path), "--seed", "1", *TINY])
        err = capsys.readouterr().err.strip()
        assert code == 2, err
        assert err.startswith("episodic-air: error:") and len(err.splitlines()) == 1 and "full" in err, err
        assert file_checksums(path)[1] == expected[:stored]
        # room again: appending resumes where it stopped
        filler.unlink()
        with EpisodicMemory.open(path) as mem:
            mem.append_episode(expected_episode(stored, 100))
        assert file_checksums(path)[1] == expected


def test_full_disk_simulated_keeps_the_memory_consistent(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Without root: SQLITE_FULL raised inside the write transaction (monkeypatched) is reported and rolled back."""
    import sqlite3

    from episodic_air.memory import sqlite_store

    path = tmp_path / "m.sqlite"
    sums = _fill_memory(path, 2)
    with EpisodicMemory.open(path) as mem:
        real = sqlite_store.SQLiteStore._insert_row

        def full(conn: sqlite3.Connection, row: tuple[object, ...]) -> int:
            real(conn, row)  # the row is written inside the transaction ...
            raise sqlite3.OperationalError("database or disk is full")  # ... then the disk fills

        monkeypatch.setattr(sqlite_store.SQLiteStore, "_insert_row", staticmethod(full))
        with pytest.raises(MemoryFileError, match="full"):
            mem.append_episode(expected_episode(2))
        assert len(mem) == 2
        monkeypatch.undo()
        assert mem.append_episode(expected_episode(2)) == 3
    assert file_checksums(path)[1] == [*sums, episode_checksum(expected_episode(2))]


def test_kill_during_writes_waits_for_no_lock(tmp_path: Path) -> None:
    """After a writer is killed mid-transaction, the next writer appends at once (no stale lock)."""
    path = tmp_path / "m.sqlite"
    kill_recorder_repeatedly(path, kills=1, rng=np.random.default_rng(5))
    t0 = time.perf_counter()
    with EpisodicMemory.open(path) as mem:
        mem.append_episode(expected_episode(len(mem), 100))
    assert time.perf_counter() - t0 < 5.0  # the busy timeout is 10 s: a stale lock would hit it
