"""Top-down pictures of the office with matplotlib's Agg canvas (no OpenGL, no pyplot state).

``draw_*`` functions draw on a given :class:`matplotlib.axes.Axes`; :func:`render_png` writes a file
and :func:`render_rgb` returns an ``(H, W, 3)`` uint8 array (the Gymnasium ``rgb_array`` frame).
MuJoCo's own renderer is :meth:`episodic_air.world.simulation.OfficeSimulation.render_mujoco`.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable, Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Polygon, Rectangle

from episodic_air.world.maps import Obstacle, OfficeMap
from episodic_air.world.pioneer import ROBOT_RADIUS, SONAR_MAX_RANGE, SONAR_POSES

__all__ = ["draw_map", "draw_path", "draw_robot", "new_figure", "render_png", "render_rgb"]

Pose = tuple[float, float, float] | np.ndarray


def new_figure(office_map: OfficeMap, width_in: float = 12.0, dpi: int = 100) -> tuple[Figure, Axes]:
    """A figure with one equal-aspect axes framing the map (Agg canvas attached)."""
    x0, y0, x1, y1 = office_map.bounds
    aspect = (y1 - y0 + 1.0) / (x1 - x0 + 1.0)
    fig = Figure(figsize=(width_in, max(2.0, width_in * aspect)), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.02, 0.02, 0.96, 0.96))
    ax.set_xlim(x0 - 0.5, x1 + 0.5)
    ax.set_ylim(y0 - 0.5, y1 + 0.5)
    ax.set_aspect("equal")
    ax.set_axis_off()
    return fig, ax


def draw_map(
    ax: Axes,
    office_map: OfficeMap,
    *,
    room_labels: bool = True,
    doors: bool = True,
    extra_obstacles: Iterable[Obstacle] = (),
) -> None:
    """Floor, walls (with their thickness), doors, obstacles and room numbers."""
    for h in office_map.hallways:
        ax.add_patch(Rectangle((h.xmin, h.ymin), h.xmax - h.xmin, h.ymax - h.ymin, color="#eef2f7", zorder=0))
    for r in office_map.rooms.values():
        ax.add_patch(Rectangle((r.xmin, r.ymin), r.xmax - r.xmin, r.ymax - r.ymin, color="#fbf8ef", zorder=0))
        if room_labels:
            ax.text(*r.center, str(r.number), ha="center", va="center", fontsize=14, color="#555555", zorder=1)
    for x0, y0, x1, y1 in office_map.wall_boxes():
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color="#333344", zorder=3, linewidth=0))
    if doors:
        for d in office_map.doors.values():
            (ax_, ay), (bx, by) = d.jambs
            ax.plot([ax_, bx], [ay, by], color="#4a9a4a", linewidth=2.0, alpha=0.6, zorder=2)
    for o in list(office_map.obstacles) + list(extra_obstacles):
        ax.add_patch(Polygon(o.corners(), closed=True, color="#a0673a", zorder=3))


def draw_robot(ax: Axes, pose: Pose, sonar: np.ndarray | None = None, color: str = "#c0392b") -> None:
    """The hull and heading at ``pose = (x, y, yaw)``; with ``sonar`` (16 ranges, m), its rays."""
    x, y, yaw = float(pose[0]), float(pose[1]), float(pose[2])
    c, s = math.cos(yaw), math.sin(yaw)
    if sonar is not None:
        sonar = np.asarray(sonar)[:16]
        ox = x + c * SONAR_POSES[:, 0] - s * SONAR_POSES[:, 1]
        oy = y + s * SONAR_POSES[:, 0] + c * SONAR_POSES[:, 1]
        hx, hy = np.cos(yaw + SONAR_POSES[:, 2]), np.sin(yaw + SONAR_POSES[:, 2])
        segs = np.stack([np.stack([ox, oy], 1), np.stack([ox + sonar * hx, oy + sonar * hy], 1)], 1)
        hit = sonar < SONAR_MAX_RANGE - 1e-9
        ax.add_collection(
            LineCollection(
                list(segs),
                colors=np.where(hit[:, None], [[1.0, 0.55, 0.0, 0.8]], [[0.6, 0.6, 0.6, 0.5]]),
                linewidths=0.8,
                zorder=4,
            )
        )
        ax.scatter(segs[hit, 1, 0], segs[hit, 1, 1], s=6, color="#ff8c00", zorder=4)
    ax.add_patch(Circle((x, y), ROBOT_RADIUS, facecolor=color, edgecolor="black", linewidth=0.8, zorder=5))
    ax.plot([x, x + ROBOT_RADIUS * c], [y, y + ROBOT_RADIUS * s], color="white", linewidth=1.5, zorder=6)


def draw_path(
    ax: Axes,
    xy: np.ndarray | Sequence[Sequence[float]],
    labels: Sequence[Hashable] | None = None,
    color: str = "#1f77b4",
    linewidth: float = 2.0,
    label: str | None = None,
    legend_below: bool = False,
) -> None:
    """A trajectory ``(T, 2)``; with ``labels`` (one per point), each piece coloured by its label and a legend
    (in the lower right corner, or with ``legend_below`` under the map in one row, off every route)."""
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    if len(pts) < 2:
        return
    if labels is None:
        ax.plot(pts[:, 0], pts[:, 1], color=color, linewidth=linewidth, zorder=4, label=label)
        if label:
            ax.legend(loc="lower right", fontsize=8)
        return
    if len(labels) != len(pts):
        raise ValueError(f"need one label per point: {len(labels)} labels, {len(pts)} points")
    kinds = list(dict.fromkeys(labels))
    palette = [f"C{i % 10}" for i in range(len(kinds))]
    index = {k: i for i, k in enumerate(kinds)}
    segs = np.stack([pts[:-1], pts[1:]], axis=1)
    cols = [palette[index[lab]] for lab in labels[:-1]]
    ax.add_collection(LineCollection(list(segs), colors=cols, linewidths=linewidth, zorder=4))
    handles = [Line2D([0], [0], color=palette[i], linewidth=linewidth, label=str(k)) for i, k in enumerate(kinds)]
    if legend_below:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.01), ncol=len(handles), fontsize=9,
                  frameon=False)
    else:
        ax.legend(handles=handles, loc="lower right", fontsize=8)


def _draw_scene(
    ax: Axes,
    office_map: OfficeMap,
    pose: Pose | None,
    sonar: np.ndarray | None,
    paths: Sequence[np.ndarray],
    labels: Sequence[Hashable] | None,
    title: str | None,
    extra_obstacles: Iterable[Obstacle],
) -> None:
    draw_map(ax, office_map, extra_obstacles=extra_obstacles)
    for k, p in enumerate(paths):
        draw_path(ax, p, labels=labels if k == len(paths) - 1 else None, color=f"C{k % 10}")
    if pose is not None:
        draw_robot(ax, pose, sonar)
    if title:
        ax.set_position((0.02, 0.02, 0.96, 0.86))
        ax.set_title(title)


def render_png(
    path: str | Path,
    office_map: OfficeMap,
    *,
    pose: Pose | None = None,
    sonar: np.ndarray | None = None,
    paths: Sequence[np.ndarray] = (),
    labels: Sequence[Hashable] | None = None,
    title: str | None = None,
    extra_obstacles: Iterable[Obstacle] = (),
    width_in: float = 12.0,
    dpi: int = 120,
) -> Path:
    """Write a top-down PNG: the map, trajectories ``paths`` (the last one coloured by ``labels``), the robot."""
    fig, ax = new_figure(office_map, width_in, dpi)
    _draw_scene(ax, office_map, pose, sonar, paths, labels, title, extra_obstacles)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi)
    return out


def render_rgb(
    office_map: OfficeMap,
    *,
    pose: Pose | None = None,
    sonar: np.ndarray | None = None,
    paths: Sequence[np.ndarray] = (),
    extra_obstacles: Iterable[Obstacle] = (),
    width_in: float = 8.0,
    dpi: int = 80,
) -> np.ndarray:
    """The same picture as an ``(H, W, 3)`` uint8 array."""
    fig, ax = new_figure(office_map, width_in, dpi)
    _draw_scene(ax, office_map, pose, sonar, paths, None, None, extra_obstacles)
    canvas = fig.canvas
    assert isinstance(canvas, FigureCanvasAgg)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def _main() -> None:  # python -m episodic_air.world.render [out.png]: the README's docs/office.png
    import sys

    from episodic_air.world.maps import load_map
    from episodic_air.world.shortest_path import shortest_path

    office = load_map("office")
    path = shortest_path(office, 8, 2)
    out = render_png(
        sys.argv[1] if len(sys.argv) > 1 else "docs/office.png",
        office,
        paths=[path.polyline],
        title=f"office: Room 8 -> Room 2, shortest collision-free path {path.length:.2f} m (robot radius 0.25 m)",
    )
    print(out)


if __name__ == "__main__":
    _main()
