"""The readings' corruptions as Gymnasium wrappers: sensor faults and sonar noise on any environment.

* :class:`SensorFaults` -- the faults of :mod:`episodic_air.world.faults` (a dead sonar, dropout
  bursts, a stuck bumper), re-armed and applied as :class:`~episodic_air.world.faults.FaultySimulation`
  applies them in the evaluation (both through :class:`~episodic_air.world.faults.FaultyReadings`):
  the same generator, the same corrupted stream;
* :class:`SonarNoise` -- the simulator's sonar noise model (:func:`~episodic_air.world.simulation.add_sonar_noise`,
  by default the runs' :data:`~episodic_air.world.noisy.NOISE_SIGMA` and
  :data:`~episodic_air.world.noisy.NOISE_DROPOUT`) on the readings of a noise-free environment.

Each wrapper draws from its own generator (``rng``: a generator or a seed), given when it is built
and drawn on across resets. ``episodic_air/Office-v0``'s own noise (``sonar_noise_sigma``,
``dropout_prob``) is drawn inside the simulation from the run seed's ``noise`` stream, as every
run of the library draws it; :class:`SonarNoise` puts the same model on any environment's readings.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from episodic_air.world.faults import FaultyReadings, SensorFault
from episodic_air.world.noisy import NOISE_DROPOUT, NOISE_SIGMA
from episodic_air.world.pioneer import N_SONARS
from episodic_air.world.simulation import add_sonar_noise

__all__ = ["SensorFaults", "SonarNoise"]


def _generator(rng: np.random.Generator | int | None) -> np.random.Generator:
    return rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)


class SensorFaults(gym.ObservationWrapper[np.ndarray, np.ndarray, np.ndarray]):
    """``env``'s 32 readings seen through ``faults``, in order: re-armed at each reset (which sensor is
    dead, ...), applied to every reading. The physics and the ``info`` (ground truth) are untouched."""

    def __init__(self, env: gym.Env[np.ndarray, np.ndarray], faults: Sequence[SensorFault],
                 rng: np.random.Generator | int | None = None) -> None:
        super().__init__(env)
        self.readings = FaultyReadings(faults, _generator(rng))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset ``env``, re-arm the faults, return the faulty first readings."""
        obs, info = self.env.reset(seed=seed, options=options)
        self.readings.arm()
        return self.observation(obs), info

    def observation(self, observation: np.ndarray) -> np.ndarray:
        """The readings with every fault applied."""
        return self.readings.corrupt(observation)


class SonarNoise(gym.ObservationWrapper[np.ndarray, np.ndarray, np.ndarray]):
    """Gaussian range noise of ``sigma`` m and a ``dropout`` chance per reading of no echo on ``env``'s
    16 sonar readings (the simulator's own model); the bumpers are untouched."""

    def __init__(self, env: gym.Env[np.ndarray, np.ndarray], sigma: float = NOISE_SIGMA,
                 dropout: float = NOISE_DROPOUT, rng: np.random.Generator | int | None = None) -> None:
        if sigma < 0 or not 0.0 <= dropout <= 1.0:
            raise ValueError(f"SonarNoise: need sigma >= 0 and 0 <= dropout <= 1; got {sigma}, {dropout}")
        super().__init__(env)
        self.sigma = float(sigma)
        self.dropout = float(dropout)
        self.rng = _generator(rng)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        """The readings with this tick's noise."""
        obs = np.array(observation, dtype=np.float64)
        add_sonar_noise(obs[:N_SONARS], self.rng, self.sigma, self.dropout)
        return obs
