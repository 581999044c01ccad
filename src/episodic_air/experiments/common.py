"""What the figure modules share: profiles, the run context, results, seeds, fits and real runs.

Profiles scale an experiment without changing its shape: ``full`` (the paper's repeats), ``quick``
(``--quick``: every figure in minutes) and ``tiny`` (the test suite's setting, seconds).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from episodic_air.agent import AIRAgent
from episodic_air.agent_config import air_config_for_pioneer
from episodic_air.config import PRESETS, AIRConfig
from episodic_air.experiments.runner import InProcessRunner, Runner
from episodic_air.memory import EpisodicMemory
from episodic_air.robot import OBS_DIM
from episodic_air.routes import load_route
from episodic_air.world.maps import OfficeMap, load_map
from episodic_air.world.noisy import noisy_simulation, seeded_start
from episodic_air.world.simulation import OfficeSimulation

__all__ = [
    "Claim",
    "Context",
    "EpisodeData",
    "FigureResult",
    "Profile",
    "ROUTE",
    "config_for",
    "derive_seed",
    "dumps_with_rows",
    "parse_variants",
    "write_with_rows",
    "start_for",
    "loglog_slope",
    "make_sim",
    "record_demonstration",
    "t_interval",
    "welch_t_test",
]

Profile = Literal["full", "quick", "tiny"]
ROUTE = "room8_to_room2"

FloatArray = NDArray[np.float64]


@dataclass
class Context:
    """What an experiment gets: the profile, the base seed, the runner, and a cache shared by figures."""

    profile: Profile = "full"
    seed: int = 0
    runner: Runner = field(default_factory=InProcessRunner)
    cache: dict[str, Any] = field(default_factory=dict)

    def pick(self, full: Any, quick: Any, tiny: Any) -> Any:
        """The value of a setting for this profile."""
        return {"full": full, "quick": quick, "tiny": tiny}[self.profile]


@dataclass(frozen=True)
class Claim:
    """One claim of the paper beside our measurement."""

    paper: str
    measured: str
    holds: bool | None  # None: not applicable here (the reason says why)
    reason: str = ""

    @property
    def verdict(self) -> str:
        """'holds', 'does not hold' or 'not applicable'."""
        return {True: "holds", False: "does not hold", None: "not applicable"}[self.holds]

    def to_json(self) -> dict[str, Any]:
        """A JSON-able dict."""
        return {"paper": self.paper, "measured": self.measured, "verdict": self.verdict, "reason": self.reason}


@dataclass
class FigureResult:
    """An experiment's output: JSON-able data and settings, fitted numbers, claims and its figure."""

    name: str
    title: str
    settings: dict[str, Any]
    data: dict[str, Any]
    fitted: dict[str, Any]
    claims: list[Claim]
    figure: Any  # a matplotlib Figure (Agg canvas)
    notes: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class EpisodeData:
    """A recorded episode as plain arrays (picklable across processes) and how its run went."""

    observations: FloatArray  # (n, 32)
    behaviors: NDArray[np.int32]  # (n,)
    success: bool
    time_s: float
    path_length_m: float
    events: int
    ticks: NDArray[np.int64] | None = None  # (n,) each event's tick from the episode's start (None: unknown)


def derive_seed(base: int, *keys: int) -> int:
    """A 31-bit run seed from ``base`` and integer keys (numpy ``SeedSequence``): one per repetition;
    the run's own streams (noise, start) then come from :class:`~episodic_air.seeding.Seeds`."""
    ss = np.random.SeedSequence(entropy=base, spawn_key=tuple(int(k) for k in keys))
    return int(ss.generate_state(1, dtype=np.uint32)[0] >> 1)


def config_for(name: str, **overrides: Any) -> AIRConfig:
    """A preset (``paper`` or ``default``) scaled to the Pioneer's readings, with overrides."""
    cfg = air_config_for_pioneer(PRESETS[name]())
    return cfg.with_(**overrides) if overrides else cfg


def make_sim(office: OfficeMap, seed: int, noisy: bool = True) -> OfficeSimulation:
    """The simulated office with the runs' sonar noise (or none), from run ``seed``'s noise stream."""
    return noisy_simulation(office, seed) if noisy else noisy_simulation(office, seed, sonar_noise_sigma=0.0,
                                                                         dropout_prob=0.0)


def start_for(office: OfficeMap, room: int, seed: int) -> tuple[float, float, float]:
    """Run ``seed``'s start pose in ``room`` (its own stream, independent of the noise)."""
    return seeded_start(office, room, seed)


def record_demonstration(seed: int, config: str = "default", noisy: bool = True) -> EpisodeData:
    """One demonstration of Room 8 -> Room 2 (in a fresh memory): a pure function of its seed."""
    route = load_route(ROUTE)
    office = load_map(route.map)
    memory = EpisodicMemory(OBS_DIM)
    agent = AIRAgent(memory, office, route.goal_room, PRESETS[config]())
    sim = make_sim(office, seed, noisy)
    rec = agent.demonstrate(sim, route, start_for(office, route.start_room, seed))
    ep = memory.episode(0)
    return EpisodeData(np.array(ep.observations), np.array(ep.behaviors), bool(rec.success), float(rec.time_s),
                       float(rec.path_length_m), int(rec.log.events), None if ep.ticks is None else np.array(ep.ticks))


def loglog_slope(x: Any, y: Any) -> float:
    """Least-squares slope of log(y) against log(x) (the exponent of a power law y ~ x^s)."""
    lx, ly = np.log(np.asarray(x, dtype=float)), np.log(np.asarray(y, dtype=float))
    if lx.size < 2:
        return float("nan")
    return float(np.polyfit(lx, ly, 1)[0])


def t_interval(values: Any, confidence: float = 0.95) -> tuple[float, float, float]:
    """(mean, low, high): the Student-t confidence interval of the mean (scipy.stats.t)."""
    v = np.asarray(values, dtype=float)
    mean = float(np.mean(v)) if v.size else float("nan")
    if v.size < 2:
        return mean, float("nan"), float("nan")
    sem = float(stats.sem(v))
    if sem == 0.0:
        return mean, mean, mean
    low, high = stats.t.interval(confidence, v.size - 1, loc=mean, scale=sem)
    return mean, float(low), float(high)


def welch_t_test(a: Any, b: Any) -> float:
    """Two-sided p-value of Welch's t-test (unequal variances); NaN with fewer than 2 values a side."""
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if x.size < 2 or y.size < 2:
        return float("nan")
    if np.allclose(x, x[0]) and np.allclose(y, y[0]):
        return 1.0 if math.isclose(float(x[0]), float(y[0])) else 0.0
    return float(stats.ttest_ind(x, y, equal_var=False).pvalue)


def dumps_with_rows(res: dict[str, Any], rows: str) -> str:
    """An experiment's JSON: everything but ``res[rows]`` indented, then one line per row of it."""
    head = {k: v for k, v in res.items() if k != rows}
    text = json.dumps(head, indent=1)[:-2]
    body = ",\n  ".join(json.dumps(r) for r in res[rows])
    return f'{text},\n "{rows}": [\n  {body}\n ]\n}}\n'


def write_with_rows(path: Path, res: dict[str, Any], rows: str) -> None:
    """Write :func:`dumps_with_rows` of ``res`` to ``path``, its folder made if need be."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dumps_with_rows(res, rows), encoding="utf-8")


def parse_variants(specs: list[str], first: dict[str, str] | None = None) -> dict[str, str]:
    """``--variant NAME=CONFIG`` options as name -> config (a preset name or an AIR config TOML),
    after ``first`` (e.g. ``{"air": "default"}``); a ``ValueError`` names a malformed or unknown one."""
    variants = dict(first or {})
    for spec in specs:
        name, sep, config = spec.partition("=")
        if not sep or not name or not config:
            raise ValueError(f"--variant: expected NAME=CONFIG, got {spec!r}")
        if not (config in PRESETS or Path(config).is_file()):
            raise ValueError(f"--variant {name}: {config!r} is neither a preset nor a file")
        if name in variants:
            raise ValueError(f"--variant {name}: the name is given twice")
        variants[name] = config
    return variants
