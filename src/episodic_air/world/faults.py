"""Sensor faults: corrupt the 32-reading observation stream of an :class:`OfficeSimulation`.

Three faults of a real Pioneer's sensors, each seeded by an injected :class:`numpy.random.Generator`:

* :class:`DeadSonar` -- one transducer never hears an echo: it reads max range (5 m) forever;
* :class:`DropoutBursts` -- now and then several sonars at once read max range for several
  consecutive ticks (a cable, crosstalk, a soft absorbing surface);
* :class:`StuckBumper` -- one bumper sector reads pressed (1) forever.

:class:`FaultyReadings` applies a list of faults to a stream of readings, re-armed at each run's
start. :class:`FaultySimulation` wraps a simulation with it; it has the simulation's
``reset / step / observation / truth`` API, so a controller (e.g. ``AIRAgent.drive``) drives it
unchanged. The Gymnasium wrapper :class:`episodic_air.envs.wrappers.SensorFaults` applies the same
:class:`FaultyReadings` to an environment. The faults touch the readings only, never the physics or
the ground truth. Same generator seed, same simulation seed, same commands: same corrupted stream.

:data:`FAULTS` names a default instance of each (for command lines): ``make_fault("dead_sonar")``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from episodic_air.world.pioneer import N_BUMPERS, N_SONARS, OBS_DIM, SONAR_MAX_RANGE
from episodic_air.world.simulation import GroundTruth, OfficeSimulation

__all__ = [
    "FAULTS",
    "DeadSonar",
    "DropoutBursts",
    "FaultyReadings",
    "FaultySimulation",
    "SensorFault",
    "StuckBumper",
    "make_fault",
]

FloatArray = NDArray[np.float64]
Pose = tuple[float, float, float]


class SensorFault(Protocol):
    """A fault: re-armed at each reset, then applied to each tick's 32 readings (in place)."""

    def reset(self, rng: np.random.Generator) -> None:
        """Start a new run: draw whatever the fault chooses at random (which sensor, ...)."""

    def apply(self, obs: FloatArray, rng: np.random.Generator) -> None:
        """Corrupt this tick's readings ``obs`` (shape (32,)) in place."""


def _index(name: str, value: int | None, n: int) -> None:
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < n):
        raise ValueError(f"{name}: expected an index in 0..{n - 1} or None (random), got {value!r}")


@dataclass
class DeadSonar:
    """Sonar ``sonar`` (0-15, ARIA order; ``None``: drawn at each reset) reads ``SONAR_MAX_RANGE`` always."""

    sonar: int | None = None

    def __post_init__(self) -> None:
        _index("DeadSonar.sonar", self.sonar, N_SONARS)
        self.current = self.sonar if self.sonar is not None else 0

    def reset(self, rng: np.random.Generator) -> None:
        """Pick the dead transducer (if not fixed)."""
        self.current = self.sonar if self.sonar is not None else int(rng.integers(N_SONARS))

    def apply(self, obs: FloatArray, rng: np.random.Generator) -> None:
        """The dead sonar hears no echo: max range."""
        obs[self.current] = SONAR_MAX_RANGE


@dataclass
class DropoutBursts:
    """Bursts of dropouts: with probability ``rate`` per tick (when none is running) a burst starts;
    it lasts a uniform ``min_ticks..max_ticks`` ticks, during which ``n_sonars`` sonars drawn at the
    burst's start (without replacement) read ``SONAR_MAX_RANGE``."""

    rate: float = 0.02
    min_ticks: int = 3
    max_ticks: int = 10
    n_sonars: int = 4

    def __post_init__(self) -> None:
        if not 0.0 <= self.rate <= 1.0:
            raise ValueError(f"DropoutBursts.rate: expected a probability in [0, 1], got {self.rate!r}")
        if not 1 <= self.min_ticks <= self.max_ticks:
            raise ValueError(
                f"DropoutBursts: expected 1 <= min_ticks <= max_ticks, got {self.min_ticks}, {self.max_ticks}"
            )
        if not 1 <= self.n_sonars <= N_SONARS:
            raise ValueError(f"DropoutBursts.n_sonars: expected 1..{N_SONARS}, got {self.n_sonars!r}")
        self.left = 0  # ticks left in the running burst
        self.sonars: NDArray[np.int64] = np.empty(0, np.int64)

    def reset(self, rng: np.random.Generator) -> None:
        """No burst running at the start of a run."""
        self.left = 0
        self.sonars = np.empty(0, np.int64)

    def apply(self, obs: FloatArray, rng: np.random.Generator) -> None:
        """Continue the running burst, or start one with probability ``rate``."""
        if self.left == 0 and rng.random() < self.rate:
            self.left = int(rng.integers(self.min_ticks, self.max_ticks + 1))
            self.sonars = np.asarray(rng.choice(N_SONARS, size=self.n_sonars, replace=False), dtype=np.int64)
        if self.left > 0:
            obs[self.sonars] = SONAR_MAX_RANGE
            self.left -= 1


@dataclass
class StuckBumper:
    """Bumper sector ``bumper`` (0-15, 0 straight ahead; ``None``: drawn at each reset) reads 1 always."""

    bumper: int | None = None

    def __post_init__(self) -> None:
        _index("StuckBumper.bumper", self.bumper, N_BUMPERS)
        self.current = self.bumper if self.bumper is not None else 0

    def reset(self, rng: np.random.Generator) -> None:
        """Pick the stuck sector (if not fixed)."""
        self.current = self.bumper if self.bumper is not None else int(rng.integers(N_BUMPERS))

    def apply(self, obs: FloatArray, rng: np.random.Generator) -> None:
        """The stuck bumper reads pressed."""
        obs[N_SONARS + self.current] = 1.0


FAULTS: dict[str, Callable[[], SensorFault]] = {
    "dead_sonar": DeadSonar,
    "dropout_bursts": DropoutBursts,
    "stuck_bumper": StuckBumper,
}
"""A default instance of each fault, by name."""


def make_fault(name: str) -> SensorFault:
    """A fresh default fault by name (``ValueError`` naming the known ones otherwise)."""
    try:
        return FAULTS[name]()
    except KeyError:
        raise ValueError(f"unknown sensor fault {name!r} (known: {', '.join(sorted(FAULTS))})") from None


class FaultyReadings:
    """``faults`` applied in order to a stream of 32-reading observations; ``rng`` drives their randomness
    (independent of the simulation's own sonar noise). Armed when built, re-armed at each run's start."""

    def __init__(self, faults: Sequence[SensorFault], rng: np.random.Generator) -> None:
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng: expected a numpy.random.Generator, got {type(rng).__name__}")
        self.faults: tuple[SensorFault, ...] = tuple(faults)
        self.rng = rng
        self.arm()

    def arm(self) -> None:
        """A run starts: each fault draws what it chooses at random (which sensor, ...)."""
        for f in self.faults:
            f.reset(self.rng)

    def corrupt(self, obs: FloatArray) -> FloatArray:
        """A corrupted copy of this tick's readings ``obs``."""
        o = np.array(obs, dtype=np.float64)
        for f in self.faults:
            f.apply(o, self.rng)
        return o


class FaultySimulation:
    """``sim`` seen through faulty sensors (:class:`FaultyReadings`): same ``reset/step/observation/truth`` API.

    Every observation returned (by :meth:`reset`, :meth:`step`, :attr:`observation`) is the wrapped
    simulation's, corrupted by each of ``faults`` in order; ``rng`` drives the faults' randomness.
    Other attributes (``office_map``, ``pose``, ``time``, ...) are the wrapped simulation's.
    """

    def __init__(self, sim: OfficeSimulation, faults: Sequence[SensorFault], rng: np.random.Generator) -> None:
        self.readings = FaultyReadings(faults, rng)
        self.sim = sim
        self._obs = np.zeros(OBS_DIM)

    @property
    def faults(self) -> tuple[SensorFault, ...]:
        """The faults, in the order they are applied."""
        return self.readings.faults

    @property
    def rng(self) -> np.random.Generator:
        """The faults' generator."""
        return self.readings.rng

    def _corrupt(self, obs: FloatArray) -> FloatArray:
        self._obs = self.readings.corrupt(obs)
        return self._obs.copy()

    def reset(self, pose: Pose | FloatArray = (0.0, 0.0, 0.0), seed: int | None = None) -> FloatArray:
        """Reset the simulation (see :meth:`OfficeSimulation.reset`), re-arm the faults, return the faulty reading."""
        obs = self.sim.reset(pose, seed=seed)
        self.readings.arm()
        return self._corrupt(obs)

    def step(self, v: float, omega: float) -> FloatArray:
        """One control tick of the simulation; the faulty reading."""
        return self._corrupt(self.sim.step(v, omega))

    @property
    def observation(self) -> FloatArray:
        """A copy of the last faulty reading (what the controller saw)."""
        return self._obs.copy()

    @property
    def true_observation(self) -> FloatArray:
        """The wrapped simulation's uncorrupted reading (for tests and evaluation)."""
        return self.sim.observation

    @property
    def truth(self) -> GroundTruth:
        """Ground truth of the wrapped simulation (faults never touch it)."""
        return self.sim.truth

    def __getattr__(self, name: str) -> Any:
        if name == "sim":  # not yet set (e.g. during unpickling): no recursion
            raise AttributeError(name)
        return getattr(self.sim, name)
