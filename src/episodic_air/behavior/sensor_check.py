"""Sensor plausibility: masking readings that the other sensors contradict (a stuck or dead sensor).

Two checks, both stateful over consecutive control ticks (call :meth:`SensorCheck.reset` per run):

* **stuck bumper** -- a bumper pressed for ``stuck_ticks`` ticks while every sonar facing its
  sector reads farther than ``stuck_clearance`` cannot be touching anything: it reads 0 until it
  releases. Without this a stuck bumper makes AvoidObstacle push away from nothing forever.
* **dead sonar** -- a sonar that reads max range (no echo) for ``dead_ticks`` ticks while both of
  its neighbours on the ring read closer than ``dead_neighbour_range`` (3.5 m: 1.5 m short of the
  5 m range) is taken as dead: a 15 deg beam between two echoes 20-40 deg away is unlikely to see
  nothing within 5 m for 2 s on end (a view along a hallway is shared by the neighbour looking along
  it too). Until it hears an echo again it reads its two neighbours interpolated by heading
  (:func:`neighbour_weights`): a side sonar beside its twin of the same heading on the other side
  of the axle (7 and 8, 0 and 15) reads what the twin reads; a forward sonar between two 20 deg
  away reads their mean. (The nearer neighbour hides the view along a hallway from the forward
  pair: a turn onto the hallway never sees its axis.) The manoeuvres' triggers see the masked
  readings, so a dead sonar, once masked, is no opening for ``exit_room`` to turn toward (inside
  a 4 m room its neighbours read 2-3 m: the 1.5 m this check once asked for let it stand as an
  opening there).

The check sees only the readings; the cleaned observation feeds both layers of the agent.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from episodic_air.robot import BUMPER_ANGLES, N_SONARS, SONAR_ANGLES, SONAR_MAX_RANGE

__all__ = ["SensorCheck"]

FloatArray = NDArray[np.float64]


def neighbour_weights() -> FloatArray:
    """(16,): the weight of each sonar's left ring neighbour (index - 1) in its stand-in reading,
    1 - weight that of its right neighbour (index + 1): linear in heading between the two."""
    ring = np.arange(N_SONARS)

    def away(other: NDArray[np.int64]) -> FloatArray:
        return np.abs(np.angle(np.exp(1j * (SONAR_ANGLES[other] - SONAR_ANGLES))))

    to_left, to_right = away((ring - 1) % N_SONARS), away((ring + 1) % N_SONARS)
    out: FloatArray = to_right / (to_left + to_right)
    return out


def _bumper_neighbours() -> NDArray[np.bool_]:
    """(16 bumpers, 16 sonars): the sonars whose heading is within 35 deg of a bumper sector."""
    diff = np.angle(np.exp(1j * (BUMPER_ANGLES[:, None] - SONAR_ANGLES[None, :])))
    out: NDArray[np.bool_] = np.abs(diff) <= np.radians(35.0)
    return out


class SensorCheck:
    """Masks stuck bumpers and dead sonars (see the module docstring)."""

    def __init__(
        self,
        stuck_ticks: int = 10,
        stuck_clearance: float = 0.6,
        dead_ticks: int = 20,
        dead_neighbour_range: float = 3.5,
    ) -> None:
        self.stuck_ticks = stuck_ticks
        self.stuck_clearance = stuck_clearance
        self.dead_ticks = dead_ticks
        self.dead_neighbour_range = dead_neighbour_range
        self._facing = _bumper_neighbours()
        ring = np.arange(N_SONARS)
        self._left, self._right = (ring - 1) % N_SONARS, (ring + 1) % N_SONARS
        self._left_weight = neighbour_weights()
        self.reset()

    def reset(self) -> None:
        """Forget the history (a new run)."""
        self._bump_count = np.zeros(N_SONARS, dtype=np.int64)
        self._sonar_count = np.zeros(N_SONARS, dtype=np.int64)
        self.masked_bumpers = np.zeros(N_SONARS, dtype=bool)
        self.masked_sonars = np.zeros(N_SONARS, dtype=bool)

    def __call__(self, observation: FloatArray) -> FloatArray:
        """The 32 readings with implausible ones replaced; ``observation`` itself is not changed."""
        sonar = observation[:N_SONARS]
        bumpers = observation[N_SONARS : 2 * N_SONARS]
        left, right = sonar[self._left], sonar[self._right]
        silent = (sonar >= SONAR_MAX_RANGE - 1e-9) & (np.maximum(left, right) < self.dead_neighbour_range)
        self._sonar_count = np.where(silent, self._sonar_count + 1, 0)
        still_silent = sonar >= SONAR_MAX_RANGE - 1e-9
        self.masked_sonars = (self.masked_sonars & still_silent) | (self._sonar_count >= self.dead_ticks)
        pressed = bumpers > 0.5
        clear = ~np.any(self._facing & (sonar[None, :] < self.stuck_clearance), axis=1)
        self._bump_count = np.where(pressed & clear, self._bump_count + 1, 0)
        self.masked_bumpers = (self.masked_bumpers & pressed) | (self._bump_count >= self.stuck_ticks)
        if not (self.masked_sonars.any() or self.masked_bumpers.any()):
            return observation
        out = observation.copy()
        stand_in = self._left_weight * left + (1.0 - self._left_weight) * right
        out[:N_SONARS] = np.where(self.masked_sonars, stand_in, sonar)
        out[N_SONARS : 2 * N_SONARS] = np.where(self.masked_bumpers, 0.0, bumpers)
        return out
