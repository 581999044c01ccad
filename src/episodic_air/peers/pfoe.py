"""PFoE: the Particle Filter on Episode (Ueda, Kato, Saito 2019, arXiv 1904.08761), from its paper and replay code.

A particle is a guess of *where in the taught episode* the robot now is: an event index. Each
control tick (10 Hz):

1. **motion** -- a particle is redrawn uniformly over the stored events with probability
   ``redraw_prob`` (the kidnap recovery), then its index stays, advances by 1 or by 2
   (``advance_probs``); a particle pushed past its episode's last event is redrawn uniformly;
2. **weight** -- ``w <- w * prod_s 1 / (1 + |log10 z_s - log10 z*_s|)`` over the sensors s, z* the
   readings stored at the particle's event (computed in log space and normalised by log-sum-exp);
3. **decision** -- the behavior is the weighted vote of the behaviors the particles' events ran;
4. **resampling** -- systematic resampling to equal weights.

Published settings used: 1000 particles at 10 Hz, log10 readings, resampling every tick (the
authors' teach-and-replay ROS node ``pfoe_rpm`` replay); 10 % of the particles redrawn per step
(the ROS nodes; 1 % in the authors' Python module, kato-masahiro/particle_filter_on_episode
``PFoE.py``). The readings are any robot's: :class:`~episodic_air.peers.common.Sensors` says which
are ranges (log10) and which bumpers. Where we chose (the robot differs from the paper's four light
sensors):

* the redraw rate: 10 % of the particles per step, the authors' setting (their ROS replay node draws
  ``randint(0, 10) == 0``, 1 in 11; the ROS 2 port ``rand() % 10``, 1 in 10; DESIGN.md: on a real
  sonar log 10 % scores about 3 points above 1 %). Their Python module ``PFoE.py`` redraws 1 %:
  that is the variant ``pfoe-1pct``. On Room 8 -> Room 2 (seed 100, nominal) 10 % spreads the cloud
  along the 77 s of uniform hallway and the 1.2 s ``turn_right`` at Room 2's door may lose the vote;
  1 % keeps it. Which is better is measured, not assumed (``docs/replay``, ``evaluate``);
* the advance: stay, +1, +2 with equal chance (1/3 each), as DESIGN.md reads the paper; the replay
  node's code draws ``randint(0, 3)`` (0 -> +1, 1 -> +2, else stay: 1/2, 1/4, 1/4), a mean advance
  of 0.75 event per tick, which lags a demonstration recorded at the same 10 Hz;
* several demonstrations: the particles live on (episode, index), i.e. on the pooled events of all
  demonstrations of the goal; a redraw is uniform over those events, and a particle never advances
  from one demonstration into the next;
* a sonar reading below ``sonar_floor_m`` is taken as that floor before the log (the replay code
  maps 0 to log10(1), which for a range in metres would claim 1 m);
* bumpers (0/1) enter the same factor 1 / (1 + |z - z*|) on their raw value: their log carries
  nothing, and a mismatched bumper then halves a particle's weight;
* the vote: the replay code runs the action of the *mode event* (the event with most particles);
  ``vote="behavior"`` (the default, as DESIGN.md reads) sums the particles' weights per behavior, so
  that neighbouring events running the same behavior pool their support; ``vote="mode-event"`` is the
  replay code's rule.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from episodic_air.behavior.status import Status
from episodic_air.controller import Demonstration
from episodic_air.peers.common import FloatArray, Sensors, group_by_goal, pick_goal

__all__ = [
    "REPLAY_NODE", "VARIANTS", "PFoE", "PFoESettings", "log_likelihood", "motion_step", "pfoe_features",
    "systematic_resample", "vote",
]

IntArray = NDArray[np.int64]


def logsumexp(x: FloatArray) -> float:
    """``log sum exp x``, shifted by the maximum (finite for finite ``x``)."""
    m = float(np.max(x))
    return m + float(np.log(np.sum(np.exp(x - m))))


@dataclass(frozen=True)
class PFoESettings:
    """The filter's constants (defaults: the authors' published ones; see the module docstring)."""

    particles: int = 1000
    redraw_prob: float = 0.1
    """The authors' redraw: 1 particle in 10 per step (their ROS nodes; their Python module: 1 in 100)."""
    advance_probs: tuple[float, float, float] = (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0)
    """P(stay), P(+1), P(+2): equal (the paper's rule as DESIGN.md reads it; the replay node: 1/2, 1/4, 1/4)."""
    sonar_floor_m: float = 0.05
    vote: Literal["behavior", "mode-event"] = "behavior"

    def __post_init__(self) -> None:
        p = self.advance_probs
        if self.particles < 1 or not 0.0 <= self.redraw_prob <= 1.0 or len(p) != 3 or min(p) < 0 \
                or abs(sum(p) - 1.0) > 1e-9 or self.sonar_floor_m <= 0 or self.vote not in ("behavior", "mode-event"):
            raise ValueError(f"pfoe settings: need particles >= 1, 0 <= redraw_prob <= 1, three advance "
                             f"probabilities summing to 1, sonar_floor_m > 0, vote behavior|mode-event; got {self}")


def pfoe_features(observations: FloatArray, sonar_floor_m: float, ranges: NDArray[np.bool_]) -> FloatArray:
    """The compared form of the readings: log10 of the range readings (``ranges``, floored), bumpers raw."""
    x = np.array(observations, dtype=np.float64, copy=True)
    x[..., ranges] = np.log10(np.maximum(x[..., ranges], sonar_floor_m))
    return x


def log_likelihood(features: FloatArray, stored: FloatArray) -> FloatArray:
    """``log prod_s 1 / (1 + |f_s - f*_s|)`` for each row of ``stored`` (the weight formula, step 2)."""
    out: FloatArray = -np.log1p(np.abs(stored - features[None, :])).sum(axis=1)
    return out


def motion_step(index: IntArray, last: IntArray, settings: PFoESettings, rng: np.random.Generator) -> IntArray:
    """Step 1: redraw with ``redraw_prob``, then stay / +1 / +2; past the episode's end, redraw.

    ``index`` are global event indices into the pooled events; ``last[g]`` is the index of the last
    event of the episode that event g belongs to.
    """
    n_events = last.shape[0]
    idx = index.copy()
    redraw: NDArray[np.bool_] = np.less(rng.random(idx.shape[0]), settings.redraw_prob)
    idx[redraw] = rng.integers(0, n_events, int(redraw.sum()))
    u = rng.random(idx.shape[0])
    stay, plus1, _ = settings.advance_probs
    moved = idx + np.greater_equal(u, stay).astype(np.int64) + np.greater_equal(u, stay + plus1).astype(np.int64)
    off: NDArray[np.bool_] = np.greater(moved, last[idx])
    moved[off] = rng.integers(0, n_events, int(off.sum()))
    return moved


def vote(codes: IntArray, log_weights: FloatArray, n_codes: int) -> int:
    """Step 3: the behavior code with the largest total (normalised) weight; ties go to the lower code."""
    w = np.exp(log_weights - logsumexp(log_weights))
    return int(np.argmax(np.bincount(codes, weights=w, minlength=n_codes)))


def systematic_resample(log_weights: FloatArray, rng: np.random.Generator) -> IntArray:
    """Step 4: indices of the particles kept, by systematic (low-variance) resampling."""
    n = log_weights.shape[0]
    cdf = np.cumsum(np.exp(log_weights - logsumexp(log_weights)))
    cdf[-1] = 1.0
    points = (rng.random() + np.arange(n)) / n
    out: IntArray = np.searchsorted(cdf, points, side="left").astype(np.int64)
    return out


@dataclass(frozen=True)
class _Episodes:
    """A goal's demonstrations pooled: features, behavior codes and episode ends per event."""

    features: FloatArray
    codes: IntArray
    last: IntArray
    behaviors: NDArray[np.int32]
    """Code -> behavior id."""


def _pool(demos: Sequence[Demonstration], sonar_floor_m: float, ranges: NDArray[np.bool_]) -> _Episodes:
    behaviors = np.unique(np.concatenate([d.behaviors for d in demos])).astype(np.int32)
    feats, codes, last = [], [], []
    start = 0
    for d in demos:
        t = d.observations.shape[0]
        feats.append(pfoe_features(d.observations, sonar_floor_m, ranges))
        codes.append(np.searchsorted(behaviors, d.behaviors).astype(np.int64))
        last.append(np.full(t, start + t - 1, dtype=np.int64))
        start += t
    return _Episodes(np.concatenate(feats), np.concatenate(codes), np.concatenate(last), behaviors)


REPLAY_NODE = PFoESettings(redraw_prob=1.0 / 11.0, advance_probs=(0.5, 0.25, 0.25), vote="mode-event")
"""The authors' ROS replay node as coded (``pfoe-replay``): redraw 1/11, stay 1/2, mode event."""

VARIANTS: dict[str, PFoESettings] = {
    "pfoe": PFoESettings(),
    "pfoe-1pct": PFoESettings(redraw_prob=0.01),
    "pfoe-advance": PFoESettings(advance_probs=(0.5, 0.25, 0.25)),
    "pfoe-mode": PFoESettings(vote="mode-event"),
    "pfoe-replay": REPLAY_NODE,
}
"""The PFoE peers by name: the default, and each one change from it (``pfoe-1pct``: the Python
module's redraw; ``pfoe-advance``: the replay node's stay 1/2, +1 1/4, +2 1/4; ``pfoe-mode``: the
replay node's vote, the mode event's behavior); ``pfoe-replay``: the replay node's three at once."""


class PFoE:
    """The PFoE controller: one pooled episode set per goal, ``settings.particles`` particles."""

    def __init__(self, demonstrations: Sequence[Demonstration], seed: int | np.random.Generator = 0,
                 settings: PFoESettings | None = None, name: str = "pfoe", sensors: Sensors | None = None) -> None:
        self.name = name
        self.settings = settings or PFoESettings()
        self.sensors = sensors or Sensors.pioneer()
        self.rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        groups = group_by_goal(self.name, demonstrations, self.sensors)
        self._ranges = self.sensors.ranges
        self.models = {g: _pool(ds, self.settings.sonar_floor_m, self._ranges) for g, ds in groups.items()}
        self._ep: _Episodes | None = None
        self.index: IntArray = np.zeros(0, dtype=np.int64)
        self.log_weights: FloatArray = np.zeros(0)
        self._first = True

    def config(self) -> dict[str, Any]:
        """The effective configuration (for the record of a comparison)."""
        return {"peer": self.name, **asdict(self.settings), "range_readings": int(self._ranges.sum()),
                "bumper_readings": list(self.sensors.bumpers)}

    def begin(self, goal: str) -> None:
        """Pick ``goal``'s episodes; particles uniform over their events, equal weights."""
        self._ep = pick_goal(self.name, self.models, goal)
        n = self.settings.particles
        self.index = self.rng.integers(0, self._ep.codes.shape[0], n)
        self.log_weights = np.full(n, -np.log(n))
        self._first = True

    def act(self, observation: FloatArray, status: Status = Status.RUNNING) -> int:
        """Steps 1-4 of the module docstring on this tick's readings; returns the behavior id."""
        ep = self._ep
        if ep is None:
            raise ValueError(f"{self.name}: act() before begin(goal)")
        obs = np.asarray(observation, dtype=np.float64)
        if obs.shape != (ep.features.shape[1],) or not np.all(np.isfinite(obs)):
            raise ValueError(f"{self.name}: expected {ep.features.shape[1]} finite readings, got shape {obs.shape}")
        if not self._first:
            self.index = motion_step(self.index, ep.last, self.settings, self.rng)
        self._first = False
        f = pfoe_features(obs, self.settings.sonar_floor_m, self._ranges)
        lw = self.log_weights + log_likelihood(f, ep.features[self.index])
        lw = lw - logsumexp(lw)
        if self.settings.vote == "behavior":
            code = vote(ep.codes[self.index], lw, ep.behaviors.shape[0])
        else:  # the replay node: the action of the event holding the most particles
            code = int(ep.codes[np.argmax(np.bincount(self.index, minlength=ep.codes.shape[0]))])
        keep = systematic_resample(lw, self.rng)
        self.index = self.index[keep]
        self.log_weights = np.full(keep.shape[0], -np.log(keep.shape[0]))
        return int(ep.behaviors[code])

    def end(self, reached: bool, observation: FloatArray | None = None) -> None:
        """PFoE keeps its taught episodes as they are (no learning from its own runs)."""
        self._ep = None
