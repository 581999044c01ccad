"""Pictures of runs: the trajectory PNG and the animated GIF of `episodic-air demo` and `run`.

The GIF has a second panel when the run matched events: for each recalled episode, AIR's belief
over its events (:mod:`episodic_air.belief_view`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import imageio.v2 as imageio
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from episodic_air.belief_view import draw_belief, latest_belief
from episodic_air.episodes import RunRecord
from episodic_air.routes import Route
from episodic_air.world.maps import OfficeMap
from episodic_air.world.render import draw_map, draw_path, draw_robot, new_figure

__all__ = ["belief_frame", "errands_png", "run_gif", "trajectory_png"]

_PANELS = 6  # at most this many small plots for the recalled episodes (K = 5 by default)
_COLUMNS = 2


def _save(fig: Any, ax: Any, path: str | Path, title: str | None, legend_below: bool = False) -> Path:
    """A map picture with room for its title (and a legend under the map), written to ``path``."""
    bottom = 0.1 if legend_below else 0.02
    if title:
        ax.set_position((0.02, bottom, 0.96, 0.88 - bottom))
        ax.set_title(title)
    elif legend_below:
        ax.set_position((0.02, bottom, 0.96, 0.96 - bottom))
    out = Path(path)
    fig.savefig(out)
    return out


def trajectory_png(
    path: str | Path,
    office_map: OfficeMap,
    run: RunRecord,
    names: Mapping[int, str],
    demonstrations: Sequence[RunRecord] = (),
    title: str | None = None,
) -> Path:
    """The map, the demonstrations (grey), AIR's path coloured by behavior (a wide line, its legend under the
    map), its sampled events (small dots on the line's centre, narrower than it, so the colour shows)."""
    fig, ax = new_figure(office_map, 12.0, 110)
    draw_map(ax, office_map)
    for d in demonstrations:
        if len(d.poses) > 1:
            draw_path(ax, np.array(d.poses)[:, :2], color="#9a9a9a", linewidth=1.0)
    if len(run.poses) > 1:
        draw_path(ax, np.array(run.poses)[:, :2], labels=[names.get(b, str(b)) for b in run.behaviors],
                  linewidth=5.0, legend_below=True)
    if run.event_poses:
        ev = np.array(run.event_poses)
        ax.plot(ev[:, 0], ev[:, 1], "o", color="black", markersize=1.3, zorder=5, label="events (Eq 8)")
    if run.poses:
        draw_robot(ax, run.poses[-1])
    return _save(fig, ax, path, title, legend_below=len(run.poses) > 1)


def _frame_figure(office_map: OfficeMap, panels: int) -> tuple[Figure, Any, list[Any]]:
    """The run's map on top and, with ``with_belief``, a grid of small plots for the recalled episodes."""
    x0, y0, x1, y1 = office_map.bounds
    aspect = (y1 - y0 + 1.0) / (x1 - x0 + 1.0)
    width = 10.0
    top_h = width * aspect
    small_h = 1.9
    rows = (panels + _COLUMNS - 1) // _COLUMNS
    height = top_h + 0.45 + rows * small_h
    fig = Figure(figsize=(width, height), dpi=72)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.01, 1.0 - (top_h + 0.35) / height, 0.98, top_h / height))
    ax.set_xlim(x0 - 0.5, x1 + 0.5)
    ax.set_ylim(y0 - 0.5, y1 + 0.5)
    ax.set_aspect("equal")
    ax.set_axis_off()
    small = []
    for k in range(rows * _COLUMNS):
        r, c = divmod(k, _COLUMNS)
        bottom = (rows - 1 - r) * small_h / height
        # 0.35 in below each plot for an event-index axis, 0.25 in above it for its title
        small.append(fig.add_axes((0.03 + c / _COLUMNS, bottom + 0.35 / height, 1 / _COLUMNS - 0.05,
                                   (small_h - 0.6) / height)))
    return fig, ax, small


def _draw_run(ax: Any, run: RunRecord, poses: np.ndarray, t: int) -> None:
    if t > 0:
        draw_path(ax, poses[: t + 1, :2], color="#1f77b4", linewidth=1.5)
    draw_robot(ax, run.poses[t], run.observations[t][:16] if run.observations else None)


def _title(fig: Figure, t: int, seen: Any, names: Mapping[int, str]) -> None:
    if seen is None:
        fig.suptitle(f"t = {0.1 * t:.1f} s: no event matched yet", fontsize=10, y=0.995)
        return
    step, _, matches, chosen = seen
    n_ok = sum(m.matched for m in matches)
    fig.suptitle(f"t = {0.1 * t:.1f} s: belief at the event of t = {0.1 * step:.1f} s, "
                 f"{n_ok}/{len(matches)} episodes matched; AIR chose {names.get(chosen, str(chosen))}",
                 fontsize=10, y=0.995)


class _BeliefFrames:
    """The frames of the belief GIF on one figure: the maps are drawn once, each frame adds and
    then removes only what moves (the robot, the path, the beliefs)."""

    def __init__(self, office_map: OfficeMap, run: RunRecord, names: Mapping[int, str],
                 demonstrations: Mapping[int, RunRecord]) -> None:
        panels = min(_PANELS, max((len(b) for b in run.log.beliefs), default=0))
        self.fig, self.ax, self.small = _frame_figure(office_map, panels)
        draw_map(self.ax, office_map, room_labels=True)
        for a in self.small:
            a.set_visible(False)
        self.map, self.run, self.names, self.demos = office_map, run, names, demonstrations
        self.poses = np.array(run.poses)
        self._recalled: tuple[int, ...] | None = None

    def draw(self, t: int) -> Figure:
        """Draw tick ``t``; :meth:`clear` takes its moving parts away again."""
        seen = latest_belief(self.run, t + 1)
        recalled = tuple(seen[1]) if seen is not None else ()
        if recalled != self._recalled and seen is not None:  # another recalled set: redraw the small maps
            for a in self.small:
                a.cla()
            draw_belief(self.small, self.map, seen[1], seen[2], self.demos, dynamic=False)
            self._recalled = recalled
        self._before = {a: set(a.get_children()) for a in (self.ax, *self.small)}
        _draw_run(self.ax, self.run, self.poses, t)
        if seen is not None:
            draw_belief(self.small, self.map, seen[1], seen[2], self.demos, static=False)
        _title(self.fig, t, seen, self.names)
        return self.fig

    def clear(self) -> None:
        for a, before in self._before.items():
            for child in set(a.get_children()) - before:
                child.remove()


def belief_frame(office_map: OfficeMap, run: RunRecord, t: int, names: Mapping[int, str],
                 demonstrations: Mapping[int, RunRecord]) -> Figure:
    """The run at tick ``t`` with AIR's belief over each recalled episode (one frame of the GIF)."""
    return _BeliefFrames(office_map, run, names, demonstrations).draw(t)


def run_gif(path: str | Path, office_map: OfficeMap, run: RunRecord, every: int = 10, fps: int = 10,
            names: Mapping[int, str] | None = None, demonstrations: Sequence[RunRecord] = ()) -> Path:
    """An animated GIF of a run: the robot, its sonar rays and the path so far, every ``every`` ticks;
    below, when the run matched events, AIR's belief over each recalled episode (see belief_frame).
    ``demonstrations``: the run records of the recalled episodes, to place their events on their paths."""
    frames: list[np.ndarray] = []
    demos = {int(d.log.episode_id): d for d in demonstrations if d.log.episode_id is not None}
    animator = _BeliefFrames(office_map, run, names or {}, demos) if any(run.log.beliefs) else None
    poses = np.array(run.poses)
    for t in range(0, len(run.poses), every):
        if animator is not None:
            fig = animator.draw(t)
        else:
            fig, ax = new_figure(office_map, 8.0, 60)
            draw_map(ax, office_map, room_labels=True)
            _draw_run(ax, run, poses, t)
        fig.canvas.draw()
        frames.append(np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy())  # type: ignore[attr-defined]
        if animator is not None:
            animator.clear()
    out = Path(path)
    imageio.mimsave(out, frames, duration=1000.0 / fps, loop=0)  # type: ignore[arg-type]
    return out


def errands_png(
    path: str | Path,
    office_map: OfficeMap,
    legs: Sequence[Route],
    runs: Sequence[RunRecord],
    title: str | None = None,
) -> Path:
    """Every leg of an errand on the map, one colour each, with its start (circle) and end (cross)."""
    import matplotlib

    fig, ax = new_figure(office_map, 12.0, 110)
    draw_map(ax, office_map, room_labels=True)
    colours = matplotlib.colormaps["tab10"]
    for i, (leg, run) in enumerate(zip(legs, runs, strict=False)):
        c = colours(i % 10)
        pts = np.array([run.start_pose[:2], *[p[:2] for p in run.poses]])
        verdict = "reached" if run.success else "not reached"
        ax.plot(pts[:, 0], pts[:, 1], color=c, linewidth=1.6, label=f"{leg.start_room} -> {leg.goal_room} ({verdict})")
        ax.plot(*pts[0], "o", color=c, markersize=5)
        ax.plot(*pts[-1], "x", color=c, markersize=7)
    if runs:
        ax.legend(loc="upper right", fontsize=7, framealpha=0.9)
    return _save(fig, ax, path, title)
