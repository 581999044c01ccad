"""The run pictures: the trajectory PNG and the run GIF, checked on what they must show."""

from __future__ import annotations

import math
from pathlib import Path

import imageio.v2 as imageio
import numpy as np

from episodic_air.agent import RunRecord
from episodic_air.episodes import LegLog
from episodic_air.pictures import run_gif, trajectory_png
from episodic_air.world.maps import load_map

TINY = load_map("tiny")


def run_along(xs: np.ndarray, y: float, behaviors: list[int] | None = None) -> RunRecord:
    rec = RunRecord(True, 0.1 * len(xs), float(xs[-1] - xs[0]), 0, LegLog(events=2, episode_id=1))
    rec.poses = [(float(x), y, 0.0) for x in xs]
    rec.behaviors = behaviors or [0] * len(xs)
    rec.log.event_ticks = [1, len(xs)]  # events at the first and the last pose
    assert rec.event_poses == [(float(xs[0]), y), (float(xs[-1]), y)]
    rec.observations = [np.full(32, 2.0) for _ in xs]
    return rec


def test_trajectory_png_size_and_where_the_path_is(tmp_path: Path) -> None:
    empty = RunRecord(False, 0.0, 0.0, 0)
    base = imageio.imread(trajectory_png(tmp_path / "empty.png", TINY, empty, {}))
    x0, y0, x1, y1 = TINY.bounds
    width_px = 12.0 * 110
    height_px = max(2.0, 12.0 * (y1 - y0 + 1.0) / (x1 - x0 + 1.0)) * 110
    assert base.shape[:2] == (round(height_px), round(width_px))
    names = {0: "wander", 1: "exit_room"}
    for xs, west in ((np.linspace(0.5, 3.0, 30), True), (np.linspace(7.0, 9.5, 30), False)):
        run = run_along(xs, 0.0, [0] * 15 + [1] * 15)
        img = imageio.imread(trajectory_png(tmp_path / "run.png", TINY, run, names))
        assert np.any(img != base)  # the path and its legend are drawn
        # The sampled events are black dots where they were: the same run without them differs only there.
        run.log.event_ticks = []
        plain = imageio.imread(trajectory_png(tmp_path / "plain.png", TINY, run, names))
        cols = np.flatnonzero(np.any(img[:, :, :3] != plain[:, :, :3], axis=2).any(axis=0))
        assert cols.size > 0
        assert (cols.max() < width_px / 2) if west else (cols.min() > width_px / 2)
        assert img[:, cols, :3].min() < 40  # black


def test_run_gif_one_frame_every_k_ticks(tmp_path: Path) -> None:
    run = run_along(np.linspace(1.0, 9.0, 25), 0.0)
    out = run_gif(tmp_path / "run.gif", TINY, run, every=10)
    frames = imageio.mimread(out)
    assert len(frames) == math.ceil(25 / 10) == 3
    assert all(f.shape == frames[0].shape for f in frames)
    assert not np.array_equal(frames[0], frames[-1])  # the robot moved
    again = imageio.mimread(run_gif(tmp_path / "again.gif", TINY, run, every=5))
    assert len(again) == 5
