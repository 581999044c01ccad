"""A log with foreign labels: a 24-sonar robot following the wall on its left, labelled by a reactive rule.

``python -m episodic_air.logs.wall_following [OUT]`` (default ``src/episodic_air/data/logs``) writes
``wall_following_laps1-3.csv`` (three laps, a ``goal_reached`` mark at the end of each),
``wall_following_lap4.csv`` (the fourth lap, held out) and ``wall_following.toml``. It stands in
for the public wall-following datasets (a ring of 24 sonars, labels ``Move-Forward``,
``Slight-Right-Turn``, ``Sharp-Right-Turn``, ``Slight-Left-Turn``), which cannot be downloaded
here: its sensor count, ranges and labels are nobody's defaults in this project.

The world: an L-shaped room (8 m x 6 m, the 4 m x 2 m corner at x > 4, y > 4 cut out), walls as
segments. The robot: a point with a 0.25 m body, 24 sonars every 15 deg clockwise from the front
(as those datasets order them), each one ray cast from the centre against the walls, minus the
body, clamped to [0.05, 5] m, with Gaussian noise (sigma 0.03 m) and 2 % dropouts (read as 5 m).
The rule, on the *noise-free* ranges (so a label is not exactly a function of the logged reading,
as on a real robot):

* the front (the sonars at 0 and +-15 deg) nearer than 0.8 m: ``Sharp-Right-Turn`` (an inner corner);
* else the left (the sonars at 75-105 deg) farther than 1.0 m: ``Slight-Left-Turn`` (losing the wall,
  an outer corner);
* else the left nearer than 0.6 m: ``Slight-Right-Turn``;
* else ``Move-Forward``.

Each label sets (v, omega): forward (0.35 m/s, 0), slight right (0.25, -0.2 rad/s), sharp right
(0.05, -1.0), slight left (0.25, +0.2); a tick is 0.1 s, with Gaussian noise on both (5 %). A lap
ends when the robot is back within 0.4 m of its start after at least 10 m. Seed 23 makes the files.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from episodic_air.logs.csv_log import write_csv

__all__ = ["LABELS", "N_SONARS", "SEED", "WALLS", "rule", "sonar_ranges", "write_wall_following"]

FloatArray = NDArray[np.float64]

N_SONARS = 24
MAX_RANGE = 5.0
BODY = 0.25
DT = 0.1
SEED = 23
LABELS = ("Move-Forward", "Slight-Right-Turn", "Sharp-Right-Turn", "Slight-Left-Turn")
COMMANDS = {"Move-Forward": (0.35, 0.0), "Slight-Right-Turn": (0.25, -0.2), "Sharp-Right-Turn": (0.05, -1.0),
            "Slight-Left-Turn": (0.25, 0.2)}
_CORNERS = [(0.0, 0.0), (8.0, 0.0), (8.0, 4.0), (4.0, 4.0), (4.0, 6.0), (0.0, 6.0)]
WALLS: FloatArray = np.array([[*_CORNERS[i], *_CORNERS[(i + 1) % len(_CORNERS)]] for i in range(len(_CORNERS))])
"""``(n, 4)``: each wall's end points (x0, y0, x1, y1)."""
ANGLES: FloatArray = -np.deg2rad(15.0 * np.arange(N_SONARS))
"""Sonar i points 15 i deg clockwise from the front."""
START = (6.0, 0.7, np.pi)
LAPS = 4


def sonar_ranges(pose: tuple[float, float, float]) -> FloatArray:
    """The 24 noise-free ranges at ``pose`` (x, y, heading): each ray's nearest wall, minus the body."""
    x, y, th = pose
    d = np.stack([np.cos(th + ANGLES), np.sin(th + ANGLES)], axis=1)  # (24, 2)
    p0, p1 = WALLS[:, :2], WALLS[:, 2:]
    e = p1 - p0  # (n, 2)
    w = p0 - np.array([x, y])  # (n, 2)
    den = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]  # cross(d, e)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[None, :, 0] * e[None, :, 1] - w[None, :, 1] * e[None, :, 0]) / den  # along the ray
        u = (w[None, :, 0] * d[:, None, 1] - w[None, :, 1] * d[:, None, 0]) / den  # along the wall
    hit = (np.abs(den) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
    dist = np.where(hit, t, np.inf).min(axis=1)
    out: FloatArray = np.clip(dist - BODY, 0.05, MAX_RANGE)
    return out


def rule(ranges: FloatArray) -> str:
    """The reactive wall-following rule of the module docstring, on 24 ranges."""
    front = min(ranges[0], ranges[1], ranges[-1])
    left = float(np.min(ranges[[17, 18, 19]]))  # 105, 90, 75 deg to the left (15 i deg clockwise)
    if front < 0.8:
        return "Sharp-Right-Turn"
    if left > 1.0:
        return "Slight-Left-Turn"
    if left < 0.6:
        return "Slight-Right-Turn"
    return "Move-Forward"


def simulate(rng: np.random.Generator, laps: int = LAPS, max_ticks: int = 20_000) -> list[tuple[FloatArray, list[str]]]:
    """``laps`` laps from the start pose: per lap the logged (noisy) readings and the labels."""
    x, y, th = START
    out = []
    readings: list[FloatArray] = []
    labels: list[str] = []
    travelled = 0.0
    for _ in range(max_ticks):
        true = sonar_ranges((x, y, th))
        noisy = np.clip(true + rng.normal(0.0, 0.03, N_SONARS), 0.05, MAX_RANGE)
        noisy[rng.random(N_SONARS) < 0.02] = MAX_RANGE
        label = rule(true)
        readings.append(noisy)
        labels.append(label)
        v, w = COMMANDS[label]
        v *= 1.0 + rng.normal(0.0, 0.05)
        w *= 1.0 + rng.normal(0.0, 0.05)
        x, y, th = x + v * DT * np.cos(th), y + v * DT * np.sin(th), th + w * DT
        travelled += abs(v) * DT
        if travelled > 10.0 and np.hypot(x - START[0], y - START[1]) < 0.4:
            out.append((np.array(readings), labels))
            readings, labels, travelled = [], [], 0.0
            if len(out) == laps:
                return out
    raise RuntimeError(f"wall following: {len(out)} of {laps} laps in {max_ticks} ticks")


def write_wall_following(out: Path, seed: int = SEED) -> list[Path]:
    """Simulate the laps and write the two CSV logs and their TOML into ``out``."""
    laps = simulate(np.random.default_rng(seed))
    out.mkdir(parents=True, exist_ok=True)
    columns = [f"US{i + 1}" for i in range(N_SONARS)]
    train = out / "wall_following_laps1-3.csv"
    readings = np.concatenate([r for r, _ in laps[:3]])
    labels = [lb for _, ls in laps[:3] for lb in ls]
    ends = np.cumsum([len(ls) for _, ls in laps[:3]]) - 1
    write_csv(train, readings, labels, reached_at=None, columns=columns, digits=3)
    _mark(train, {int(e) for e in ends})
    held = write_csv(out / "wall_following_lap4.csv", laps[3][0], laps[3][1], reached_at=len(laps[3][1]) - 1,
                     columns=columns, digits=3)
    spec = out / "wall_following.toml"
    spec.write_text("# The columns of wall_following_*.csv (python -m episodic_air.logs.wall_following).\n"
                    f"sensor_max = {MAX_RANGE}   # every reading: a sonar range in m, 0.05-5\n"
                    'goal = "lap"\nconvention = "demonstration"\n')
    return [train, held, spec]


def _mark(path: Path, ends: set[int]) -> None:
    """Set ``goal_reached`` to 1 on the data rows ``ends`` (0-based) of a CSV written by ``write_csv``."""
    lines = path.read_text(encoding="utf-8").splitlines()
    body = [ln[: ln.rindex(",")] + (",1" if k in ends else ",0") for k, ln in enumerate(lines[1:])]
    path.write_text("\n".join([lines[0], *body]) + "\n", encoding="utf-8")


if __name__ == "__main__":  # pragma: no cover
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("src/episodic_air/data/logs")
    print("wrote " + ", ".join(str(p) for p in write_wall_following(target)))
