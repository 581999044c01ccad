"""What every peer controller shares: the sensors it reads, checking the demonstrations, grouping them by goal.

The peers of AIR (PFoE, behaviour cloning) learn from the same
:class:`~episodic_air.controller.Demonstration` list, one model per goal: ``fit`` groups the
demonstrations by ``goal`` and ``begin(goal)`` picks that goal's model. A set that cannot train a
chooser -- no demonstrations, an empty one, mixed reading widths, a width other than the sensors',
or a goal whose demonstrations show a single behavior (nothing to choose) -- is refused here, with
a one-line ``ValueError`` naming the peer, the goal and the problem.

A peer knows nothing of the Pioneer: :class:`Sensors` says how many readings a tick has, each one's
full scale and which are bumpers (0/1). It comes from the log (``Sensors.from_log``: a CSV's or a
bag's own ranges, its TOML) or, in the simulator, from the robot's description
(``Sensors.pioneer``) -- the same full scales AIR's sensor model uses.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from episodic_air.controller import Demonstration

__all__ = ["FloatArray", "Sensors", "group_by_goal", "pick_goal", "scale_readings"]

FloatArray = NDArray[np.float64]
M = TypeVar("M")


@dataclass(frozen=True)
class Sensors:
    """The readings of one tick: each one's full scale (``sensor_max``) and which are bumpers (0/1)."""

    sensor_max: tuple[float, ...]
    bumpers: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if not self.sensor_max or not all(np.isfinite(v) and v > 0 for v in self.sensor_max):
            raise ValueError(f"sensors: expected one positive full scale per reading, got {self.sensor_max}")
        bad = [i for i in self.bumpers if not 0 <= i < len(self.sensor_max)]
        if bad:
            raise ValueError(f"sensors: bumper reading {bad[0]} is out of range for {len(self.sensor_max)} readings")

    @property
    def m(self) -> int:
        """Readings per tick."""
        return len(self.sensor_max)

    @property
    def ranges(self) -> NDArray[np.bool_]:
        """``(m,)``: True for a range reading, False for a bumper."""
        out = np.ones(self.m, dtype=bool)
        out[list(self.bumpers)] = False
        return out

    @staticmethod
    def pioneer() -> Sensors:
        """The simulated Pioneer 2-DX of :mod:`episodic_air.robot`: its sonars' full scale, then its bumpers."""
        from episodic_air.robot import N_BUMPERS, N_SONARS, SONAR_MAX_RANGE

        return Sensors((SONAR_MAX_RANGE,) * N_SONARS + (1.0,) * N_BUMPERS,
                       tuple(range(N_SONARS, N_SONARS + N_BUMPERS)))

    @staticmethod
    def of(m: int, sensor_max: Sequence[float], bumpers: Sequence[int] = ()) -> Sensors:
        """``m`` readings with full scales ``sensor_max`` (one value: every reading) and bumpers ``bumpers``."""
        scale = tuple(float(v) for v in sensor_max)
        if len(scale) == 1:
            scale = scale * m
        if len(scale) != m:
            raise ValueError(f"sensors: {len(scale)} full scales for {m} readings")
        return Sensors(scale, tuple(int(i) for i in bumpers))


def group_by_goal(peer: str, demonstrations: Sequence[Demonstration],
                  sensors: Sensors | None = None) -> dict[str, list[Demonstration]]:
    """The demonstrations by goal name, in order; raises ``ValueError`` on a set no peer can learn from."""
    if len(demonstrations) == 0:
        raise ValueError(f"{peer}: no demonstrations to learn from (expected at least one per goal)")
    m = demonstrations[0].observations.shape[1] if sensors is None else sensors.m
    groups: dict[str, list[Demonstration]] = {}
    for i, d in enumerate(demonstrations):
        if d.observations.shape[0] == 0:
            raise ValueError(f"{peer}: demonstration {i} toward goal '{d.goal}' has no ticks")
        if d.observations.shape[1] != m:
            what = "the sensors have" if sensors is not None else "demonstration 0 has"
            raise ValueError(f"{peer}: demonstration {i} toward goal '{d.goal}' has {d.observations.shape[1]} "
                             f"readings per tick, {what} {m}")
        if not np.all(np.isfinite(d.observations)):
            raise ValueError(f"{peer}: demonstration {i} toward goal '{d.goal}' has non-finite readings")
        groups.setdefault(d.goal, []).append(d)
    for goal, ds in groups.items():
        shown = np.unique(np.concatenate([d.behaviors for d in ds]))
        if shown.size < 2:
            raise ValueError(f"{peer}: the demonstrations toward goal '{goal}' show a single behavior "
                             f"(id {int(shown[0])}): nothing to choose between")
    return groups


def pick_goal(peer: str, models: Mapping[str, M], goal: str) -> M:
    """The model ``begin(goal)`` uses; a goal without demonstrations is a one-line ``ValueError``."""
    if goal not in models:
        raise ValueError(f"{peer}: no demonstrations toward goal '{goal}' (demonstrated: {', '.join(models)})")
    return models[goal]


def scale_readings(observations: FloatArray, sensors: Sensors) -> FloatArray:
    """Readings in [0, 1]: each divided by its full scale (a bumper's is 1: it stays 0/1).

    The same per-sensor ranges as AIR's sensor model (``sampling.sensor_max``), so a distance in
    this space weighs the sensors as AIR does. Every reading is scaled, whatever the count.
    """
    x = np.asarray(observations, dtype=np.float64)
    if x.shape[-1] != sensors.m:
        raise ValueError(f"expected {sensors.m} readings per tick, got {x.shape[-1]}")
    out: FloatArray = x / np.asarray(sensors.sensor_max)
    return out
