"""Checks on what reaches AIR from outside: the Pioneer's 32 readings.

:func:`validate_pioneer_observation` is the gate between a sensor stream (the simulator, a robot,
a log file) and the episodic subsystem: the observation o of Eq 3 must be 16 sonar ranges in
``[0, 5]`` m (ARIA order) followed by 16 bumpers in ``{0, 1}``. A malformed reading raises
:class:`~episodic_air.episodic.subsystem.ObservationError` (a :class:`ValueError`) whose one-line
message names the reading's index, what was expected and what was found.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from episodic_air.episodic.subsystem import ObservationError
from episodic_air.world.pioneer import N_BUMPERS, N_SONARS, OBS_DIM, SONAR_MAX_RANGE

__all__ = ["ObservationError", "validate_pioneer_observation"]


def validate_pioneer_observation(obs: ArrayLike) -> NDArray[np.float64]:
    """Return ``obs`` as a float64 vector of the Pioneer's 32 readings, or raise :class:`ObservationError`.

    Checked, in this order: the length (exactly ``OBS_DIM = 32`` numbers, a flat vector); every
    reading finite (no NaN, no inf); sonar readings ``0..15`` in ``[0, SONAR_MAX_RANGE = 5]`` m;
    bumper readings ``16..31`` exactly 0 or 1. The first violation is reported, e.g.
    ``"observation reading 3 (sonar 3): expected a range in [0, 5] m, got -0.2"``.
    """
    try:
        o = np.asarray(obs, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ObservationError(f"observation: expected {OBS_DIM} numbers, got {type(obs).__name__} ({exc})") from None
    if o.ndim != 1 or o.shape[0] != OBS_DIM:
        raise ObservationError(f"observation: expected {OBS_DIM} readings (a flat vector), got shape {o.shape}")
    bad = np.flatnonzero(~np.isfinite(o))
    if bad.size:
        i = int(bad[0])
        raise ObservationError(f"observation reading {i} ({_name(i)}): expected a finite number, got {o[i]}")
    sonar = o[:N_SONARS]
    bad = np.flatnonzero((sonar < 0.0) | (sonar > SONAR_MAX_RANGE))
    if bad.size:
        i = int(bad[0])
        raise ObservationError(
            f"observation reading {i} ({_name(i)}): expected a range in [0, {SONAR_MAX_RANGE:g}] m, got {o[i]}"
        )
    bump = o[N_SONARS : N_SONARS + N_BUMPERS]
    bad = np.flatnonzero((bump != 0.0) & (bump != 1.0))
    if bad.size:
        i = N_SONARS + int(bad[0])
        raise ObservationError(f"observation reading {i} ({_name(i)}): expected 0 or 1, got {o[i]}")
    return o


def _name(i: int) -> str:
    return f"sonar {i}" if i < N_SONARS else f"bumper {i - N_SONARS}"
