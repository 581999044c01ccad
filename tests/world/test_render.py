"""Top-down pictures need no OpenGL."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from episodic_air.world.maps import load_map
from episodic_air.world.render import draw_path, new_figure, render_png, render_rgb
from episodic_air.world.shortest_path import shortest_path
from episodic_air.world.simulation import OfficeSimulation


def test_png_and_rgb(tmp_path: Path) -> None:
    m = load_map("office")
    sim = OfficeSimulation(m, seed=0)
    obs = sim.reset((32.0, 3.0, -1.5))
    xy = shortest_path(m, 8, 2).polyline
    out = render_png(
        tmp_path / "a" / "map.png",
        m,
        pose=sim.pose,
        sonar=obs,
        paths=[xy],
        labels=["room"] * 2 + ["hall"] * (len(xy) - 2),
        title="t",
    )
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = render_rgb(m, pose=sim.pose, sonar=obs, paths=[xy])
    assert img.ndim == 3 and img.shape[2] == 3 and img.dtype == np.uint8 and img.std() > 0


def test_draw_path_checks_labels() -> None:
    fig, ax = new_figure(load_map("tiny"))
    with pytest.raises(ValueError, match="one label per point"):
        draw_path(ax, np.zeros((3, 2)), labels=["a"])


@pytest.mark.skipif(os.environ.get("MUJOCO_GL") != "egl", reason="MuJoCo rendering needs MUJOCO_GL=egl")
def test_mujoco_renderer() -> None:
    sim = OfficeSimulation(load_map("tiny"), seed=0)
    sim.reset((2.0, 3.0, 0.0))
    assert sim.render_mujoco(64, 64).shape == (64, 64, 3)
