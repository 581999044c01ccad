"""What AIR believes: for each recalled episode, the belief over its events (Eq 11), drawn.

The second panel of the run animation (:func:`episodic_air.pictures.run_gif`). For an episode
whose demonstration is known (``episodic-air demo`` has the run records), its events are placed
where the demonstrator was when each was sampled, on its path: the dots' size and colour are the
belief, the star is the most probable event. For an episode known only from a memory file
(``episodic-air run``), there are no poses: the belief is drawn over the event index instead.
Each small plot's title gives the entropy test's verdict (Eq 15-16: matched, or novel) and the
figure title the behavior AIR chose (Eq 19-20).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.axes import Axes
from numpy.typing import NDArray

from episodic_air.episodes import RunRecord
from episodic_air.episodic.matching import Match
from episodic_air.world.maps import OfficeMap
from episodic_air.world.render import draw_map

__all__ = ["draw_belief", "episode_event_poses", "latest_belief"]

FloatArray = NDArray[np.float64]


def episode_event_poses(record: RunRecord) -> FloatArray:
    """``(n + 1, 2)``: where the robot was at the virtual event 0 (the start) and at each event of
    the episode ``record`` stored (the sampled events, then the arrival), in order."""
    pts = [record.pose_at_reading(0)[:2]]
    for step, d in record.log.decisions:
        if d.event is not None:
            pts.append(record.pose_at_reading(d.event.tick)[:2])
        if d.closed_episode is not None:
            pts.append(record.pose_at_reading(step)[:2])
    return np.array(pts, dtype=np.float64)


def latest_belief(run: RunRecord, step: int) -> tuple[int, dict[int, FloatArray], list[Match], int] | None:
    """The last matching at or before ``step``: (its step, beliefs, matches, chosen behavior)."""
    best = None
    for (s, d), beliefs in zip(run.log.decisions, run.log.beliefs, strict=True):
        if s > step:
            break
        if beliefs:
            best = (s, beliefs, d.matches, d.behavior)
    return best


def _verdict(m: Match, n: int) -> str:
    state = f"matched e{m.event}" if m.matched else "novel"
    return f"episode {m.episode_id}: {state} of {n}, H/log2 n = {m.entropy:.2f}, peak {m.peak:.2f}"


def draw_belief(
    axes: list[Axes],
    office_map: OfficeMap,
    beliefs: Mapping[int, FloatArray],
    matches: list[Match],
    demonstrations: Mapping[int, RunRecord],
    *,
    static: bool = True,
    dynamic: bool = True,
) -> None:
    """One small plot per recalled episode (in ``axes``; spare axes are hidden).

    ``static`` draws what does not change while the same episodes are recalled (the map and the
    demonstration's path), ``dynamic`` the belief and the verdict: an animation draws the first once.
    """
    by_id = {m.episode_id: m for m in matches}
    for ax, (eid, belief) in zip(axes, beliefs.items(), strict=False):
        m = by_id.get(eid)
        rec = demonstrations.get(eid)
        poses = episode_event_poses(rec) if rec is not None else None
        b = np.asarray(belief, dtype=np.float64)
        top = int(np.argmax(b))
        on_map = poses is not None and poses.shape[0] == b.shape[0]
        if static:
            ax.set_visible(True)
            if on_map and poses is not None:
                draw_map(ax, office_map, room_labels=False, doors=False)
                if rec is not None and len(rec.poses) > 1:
                    path = np.array(rec.poses)[:, :2]
                    ax.plot(path[:, 0], path[:, 1], color="#9a9a9a", linewidth=0.8, zorder=4)
                lo, hi = poses.min(axis=0) - 1.2, poses.max(axis=0) + 1.2  # the demonstration's stretch of map
                ax.set_xlim(lo[0], hi[0])
                ax.set_ylim(lo[1], hi[1])
                ax.set_aspect("equal")
                ax.set_axis_off()
            else:  # no poses for this episode: the belief over its event index
                ax.set_xlim(0, b.shape[0])
                ax.set_ylim(0, 1)
                ax.set_xlabel("event index", fontsize=7)
                ax.tick_params(labelsize=6)
        if not dynamic:
            continue
        if on_map and poses is not None:
            w = b / b.max()
            keep = w > 1e-3
            ax.scatter(poses[keep, 0], poses[keep, 1], s=6 + 90 * w[keep], c=w[keep], cmap="viridis",
                       vmin=0.0, vmax=1.0, zorder=6, linewidths=0)
            ax.plot(*poses[top], marker="*", color="#d62728", markersize=10, zorder=7)
        else:  # the belief over the event index, scaled to its own peak so that the peak can be seen
            idx = np.arange(b.shape[0])
            ax.fill_between(idx, b, step="mid", color="#1f77b4", alpha=0.85, linewidth=0)
            ax.plot(idx, b, drawstyle="steps-mid", color="#0b3d6b", linewidth=1.0)
            ax.plot([top], [b[top]], marker="*", color="#d62728", markersize=10, zorder=7)
            ax.set_ylim(0.0, max(float(b[top]), 1e-12) * 1.25)
        title = _verdict(m, b.shape[0] - 1) if m is not None else f"episode {eid}"
        ax.set_title(title, fontsize=8, color="#222222" if m is None or m.matched else "#d62728")
    if static:
        for ax in axes[len(beliefs):]:
            ax.set_visible(False)
