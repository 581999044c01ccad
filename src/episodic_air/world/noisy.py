"""The noisy office every run drives in, and where a run starts.

Every command (``demo``, ``train``, ``run``, ``errands``), every trial of ``evaluate`` and the
experiments see the Pioneer's sonar with Gaussian noise of :data:`NOISE_SIGMA` m and a
:data:`NOISE_DROPOUT` chance per reading of no echo (the maximum range). A run's randomness comes
from its :class:`~episodic_air.seeding.Seeds`: the noise from its ``noise`` stream, the start pose's
jitter from its ``start`` stream, so that one seed reproduces the run.
"""

from __future__ import annotations

from typing import Any

from episodic_air.seeding import Seeds
from episodic_air.world.maps import OfficeMap
from episodic_air.world.simulation import OfficeSimulation, Pose, start_pose

__all__ = ["NOISE_DROPOUT", "NOISE_SIGMA", "as_seeds", "noisy_simulation", "seeded_start"]

NOISE_SIGMA = 0.05
"""Standard deviation of each sonar reading's Gaussian noise (m)."""
NOISE_DROPOUT = 0.02
"""Probability that a sonar reading is a dropout (reads the maximum range)."""


def as_seeds(seeds: Seeds | int) -> Seeds:
    """``seeds`` itself, or the :class:`Seeds` of a run seed."""
    return Seeds(seeds) if isinstance(seeds, int) else seeds


def noisy_simulation(office: OfficeMap, seeds: Seeds | int, **kwargs: Any) -> OfficeSimulation:
    """The office with the runs' sonar noise and dropouts, from the run's ``noise`` stream; ``kwargs``
    go to :class:`OfficeSimulation` (e.g. ``speed_scale``, ``extra_obstacles``)."""
    return OfficeSimulation(office, seed=as_seeds(seeds).int_seed("noise"), sonar_noise_sigma=NOISE_SIGMA,
                            dropout_prob=NOISE_DROPOUT, **kwargs)


def seeded_start(office: OfficeMap, room: int, seeds: Seeds | int) -> Pose:
    """A start pose in ``room`` (:func:`start_pose`: its centre, facing its door, jittered) from the run's
    ``start`` stream."""
    return start_pose(office, room, as_seeds(seeds).rng("start"))
