"""The belief panel: event poses of a demonstration, the latest matching, the frames it draws."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import imageio.v2 as imageio
import numpy as np

from episodic_air.belief_view import episode_event_poses, latest_belief
from episodic_air.pictures import belief_frame, run_gif
from tests.logs.conftest import episode_of


def test_event_poses_are_where_each_stored_event_was_read(runs: Any) -> None:
    rec = runs.demo
    ep = episode_of(runs, rec)
    poses = episode_event_poses(rec)
    assert poses.shape == (len(ep) + 1, 2)  # virtual event 0, then every stored event
    truth = [rec.start_pose[:2], *(p[:2] for p in rec.poses)]  # pose at reading t
    readings = np.array(rec.readings)
    for k, o in enumerate(ep.observations):
        t = int(np.flatnonzero((readings == o).all(axis=1))[0])  # the tick whose reading event k stored
        np.testing.assert_array_equal(poses[k + 1], truth[t])
    np.testing.assert_array_equal(poses[0], rec.start_pose[:2])


def test_latest_belief_is_the_last_matching_at_or_before_a_step(runs: Any) -> None:
    rec = runs.drive
    steps = [s for (s, _), b in zip(rec.log.decisions, rec.log.beliefs, strict=True) if b]
    assert steps and latest_belief(rec, steps[0] - 1) is None
    mid = steps[len(steps) // 2]
    step, beliefs, matches, chosen = latest_belief(rec, mid + 1)  # type: ignore[misc]
    assert step == mid and set(beliefs) == {m.episode_id for m in matches}
    for eid, b in beliefs.items():
        assert np.all(b >= 0) and abs(b.sum() - 1.0) < 1e-9 and np.isfinite(b).all()
        m = next(m for m in matches if m.episode_id == eid)
        assert int(np.argmax(b)) - 1 == m.argmax and abs(float(b.max()) - m.peak) < 1e-9  # virtual event 0 first


def test_frames_with_and_without_the_demonstrations(runs: Any, tmp_path: Path) -> None:
    rec = runs.drive
    names = {i: b.name for i, b in runs.agent.by_id.items()}
    t = len(rec.poses) // 2
    on_map = belief_frame(runs.office, rec, t, names, {int(runs.demo.log.episode_id): runs.demo})
    by_index = belief_frame(runs.office, rec, t, names, {})
    small_map = [a for a in on_map.axes[1:] if a.get_visible()]
    small_index = [a for a in by_index.axes[1:] if a.get_visible()]
    assert len(small_map) == len(small_index) == 1  # one recalled episode
    assert len(small_map[0].collections) >= 1 and small_map[0].get_xlabel() == ""  # the belief scattered on the map
    assert small_index[0].get_xlabel() == "event index"  # memory only: the belief over the event index
    assert "matched" in small_map[0].get_title() and "AIR chose" in on_map._suptitle.get_text()  # type: ignore[union-attr]
    gif = run_gif(tmp_path / "run.gif", runs.office, rec, every=60, names=names, demonstrations=[runs.demo])
    frames = imageio.mimread(gif)
    assert len(frames) == len(range(0, len(rec.poses), 60))
    plain = imageio.mimread(run_gif(tmp_path / "plain.gif", runs.office, runs.demo, every=60))  # no matching
    assert frames[0].shape[0] > plain[0].shape[0]  # the second panel below the map


def test_the_animation_draws_the_same_pixels_as_a_fresh_frame(runs: Any) -> None:
    from episodic_air.pictures import _BeliefFrames

    rec = runs.drive
    names = {i: b.name for i, b in runs.agent.by_id.items()}
    demos = {int(runs.demo.log.episode_id): runs.demo}
    animator = _BeliefFrames(runs.office, rec, names, demos)
    for t in (0, len(rec.poses) // 2, len(rec.poses) - 1):
        fig = animator.draw(t)
        fig.canvas.draw()
        cached = np.asarray(fig.canvas.buffer_rgba()).copy()  # type: ignore[attr-defined]
        animator.clear()
        fresh = belief_frame(runs.office, rec, t, names, demos)
        fresh.canvas.draw()
        np.testing.assert_array_equal(cached, np.asarray(fresh.canvas.buffer_rgba()))  # type: ignore[attr-defined]
