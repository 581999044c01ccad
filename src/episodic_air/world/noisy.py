"""The noisy office every run drives in, and where a run starts.

Every command (``demo``, ``train``, ``run``, ``errands``), every trial of ``evaluate``, the
experiments and the Gymnasium environment see the Pioneer's sonar with Gaussian noise of
:data:`NOISE_SIGMA` m and a :data:`NOISE_DROPOUT` chance per reading of no echo (the maximum range),
and build their simulation here. A run's randomness comes from its :class:`~episodic_air.seeding.Seeds`:
the noise from its ``noise`` stream, the start pose's jitter from its ``start`` stream, so that one
seed reproduces the run.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from episodic_air.seeding import Seeds
from episodic_air.world.maps import Obstacle, OfficeMap
from episodic_air.world.simulation import OfficeSimulation, Pose, start_pose

__all__ = ["NOISE_DROPOUT", "NOISE_SIGMA", "as_seeds", "noisy_simulation", "seeded_start", "simulation_with_noise"]

NOISE_SIGMA = 0.05
"""Standard deviation of each sonar reading's Gaussian noise (m)."""
NOISE_DROPOUT = 0.02
"""Probability that a sonar reading is a dropout (reads the maximum range)."""


def as_seeds(seeds: Seeds | int) -> Seeds:
    """``seeds`` itself, or the :class:`Seeds` of a run seed."""
    return Seeds(seeds) if isinstance(seeds, int) else seeds


def simulation_with_noise(
    office: OfficeMap,
    noise_seed: int | None,
    *,
    sonar_noise_sigma: float = NOISE_SIGMA,
    dropout_prob: float = NOISE_DROPOUT,
    speed_scale: float = 1.0,
    extra_obstacles: Iterable[Obstacle] = (),
) -> OfficeSimulation:
    """The office with the runs' sonar noise and dropouts (or the ones given), drawn from a generator
    seeded with ``noise_seed``; ``speed_scale`` and ``extra_obstacles`` as :class:`OfficeSimulation` takes them."""
    return OfficeSimulation(office, seed=noise_seed, sonar_noise_sigma=sonar_noise_sigma, dropout_prob=dropout_prob,
                            speed_scale=speed_scale, extra_obstacles=extra_obstacles)


def noisy_simulation(office: OfficeMap, seeds: Seeds | int, **world: Any) -> OfficeSimulation:
    """:func:`simulation_with_noise` from the run's ``noise`` stream; ``world`` are its keyword arguments
    (e.g. ``speed_scale``, ``extra_obstacles``)."""
    return simulation_with_noise(office, as_seeds(seeds).int_seed("noise"), **world)


def seeded_start(office: OfficeMap, room: int, seeds: Seeds | int, **jitter: Any) -> Pose:
    """A start pose in ``room`` (:func:`start_pose`: its centre, facing its door, jittered; ``jitter``:
    its ``jitter_xy`` and ``jitter_yaw_deg``) from the run's ``start`` stream."""
    return start_pose(office, room, as_seeds(seeds).rng("start"), **jitter)
