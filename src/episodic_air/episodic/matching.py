"""Event matching (Eq 11-17): a recursive Bayes filter over each recalled episode, batched.

For every recalled episode E the belief over its events follows Eq 11,

    p(e_q | o^tau, b^tau) = eta p(o_tau | e_q) sum_j p(e_q | b_tau, e_j) p(e_j | o^{tau-1}, b^{tau-1}),

with the sensor model of Eq 12 (:class:`~episodic_air.episodic.likelihood.SensorModel`) and the
Poisson motion model of Eq 13-14 (:class:`~episodic_air.episodic.motion.MotionModel`): ``d = q - j``;
for ``q > j`` the weight is Poisson(d; d_bar), discounted by kappa_m when the behavior stored in e_q is
not the executed b_tau; epsilon_m is added to every pair.

Two transition modes (Section IV.B):

* ``limited`` evaluates d = 1..window only (a band) and adds the epsilon_m floor as
  ``epsilon_m * sum(belief)`` -- O(n) per episode. All recalled episodes live in one flat array
  (:class:`~episodic_air.episodic.layout.FilterLayout`), so one set of shifted adds serves every
  episode at once.
* ``full`` builds the (n+1) x (n+1) transition matrix every update and multiplies -- the O(n^2)
  baseline of a naive implementation.

Initial belief (the paper is silent): each episode has a *virtual event 0* before e_1 holding all
the mass when the episode is first recalled, so the first update lands on e_1 with Poisson(1).
The virtual event is a source only (no transition ends on it).

Novelty (Eq 15-16): the entropy of a uniform belief is log2(n), so the test compares the
*normalised* entropy H / log2(n) with theta_H; the matched event is the argmax (Eq 16) and the
matched set M^_rel (Eq 17) is the episodes that pass.

The two steps of Eq 11 are separate methods, as in filterpy: :meth:`EventMatcher.predict` (the sum
over j, the motion model) and :meth:`EventMatcher.correct` (eta p(o | e_q), the sensor model);
:meth:`EventMatcher.update` is one cycle, the two fused in one pass over the readings (the same
beliefs as the two steps, to rounding).

Backends: ``backend="numba"`` (the default) runs the limited update as one compiled kernel per
group of episodes sharing a readings buffer (:func:`episodic_air.episodic.kernels.limited_update`:
sensor model, band, posterior and entropy, reading the readings once); ``backend="numpy"`` and the
full mode run the references of :mod:`~episodic_air.episodic.reference_filter` (the vectorised band,
and the O(n^2) matrix of a naive implementation). The kernel keeps each belief unnormalised (its max
is 1) with its sum beside it; :meth:`EventMatcher.belief` returns it normalised.

Beside the filter, not in it: the recovery rules that spread the beliefs
(:mod:`~episodic_air.episodic.recovery`) and a manoeuvre's end as an observation
(:mod:`~episodic_air.episodic.conditioning`) work through :meth:`EventMatcher.belief`,
:meth:`EventMatcher.set_belief`.

Numerics: the update is computed in log space and normalised with a per-episode log-sum-exp, so a
belief is never NaN, negative or all-zero. If the prediction of an episode is all zero (epsilon_m = 0
and all mass at the end of the chain) the prediction is taken as uniform -- the filter relocalises
by the sensor model alone -- and the event is counted in ``relocalisations``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import NDArray

from episodic_air.config import AIRConfig, LikelihoodConfig, MatchingConfig
from episodic_air.episodic.chain import Chain
from episodic_air.episodic.kernels import (
    BAND_UNROLL,
    PARALLEL_MIN_EVENTS,
    KernelArgs,
    Outputs,
    SensorArrays,
    limited_update,
    parallel_episode_update,
    scratch_for,
)
from episodic_air.episodic.layout import FilterLayout
from episodic_air.episodic.likelihood import robust_cap, sensor_scale
from episodic_air.episodic.motion import MotionArrays, MotionModel
from episodic_air.episodic.reference_filter import ReferenceFilter, Step

__all__ = ["Backend", "Chain", "EventMatcher", "Match", "normalised_entropy"]

Backend = Literal["numba", "numpy"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def normalised_entropy(belief: FloatArray) -> float:
    """H(E) / log2(n) of Eq 15, in [0, 1]; 0 for a single-event episode."""
    n = belief.shape[0]
    if n <= 1:
        return 0.0
    p = belief[belief > 0]
    h = float(-np.sum(p * np.log2(p)))
    return min(max(h / np.log2(n), 0.0), 1.0)


class Match(NamedTuple):
    """The outcome of one update for one episode (Eq 15-17); immutable, cheap to build (hot path)."""

    episode_id: int
    event: int  # index of the matched event e^_[E] in the episode (0-based), -1 if novel
    argmax: int  # index of the most probable event, matched or not
    entropy: float  # H(E) / log2(n)
    peak: float  # the highest posterior probability

    @property
    def matched(self) -> bool:
        return self.event >= 0


class EventMatcher:
    """Beliefs over the recalled episodes, carried from one event-matching cycle to the next."""

    def __init__(self, config: MatchingConfig, sigma: FloatArray, backend: Backend = "numba", *,
                 sensor: LikelihoodConfig | None = None) -> None:
        """``config`` is the motion model and the novelty test, ``sigma`` (m,) and ``sensor`` the sensor
        model of Eq 12 (None: the paper's, a sum at temperature 1)."""
        if backend not in ("numba", "numpy"):
            raise ValueError(f"EventMatcher.backend: expected 'numba' or 'numpy', got {backend!r}")
        self.config = config
        self.sensor = LikelihoodConfig() if sensor is None else sensor
        self.backend: Backend = backend
        self.sigma = np.asarray(sigma, dtype=np.float64)
        self.window = config.window
        self.motion = MotionModel(config)
        # The numba kernel runs the limited mode; the numpy references everything else.
        self._reference = None if backend == "numba" and config.transitions == "limited" else \
            ReferenceFilter(self.motion, self.sigma, self.sensor, config.transitions)
        # The kernel's band is zero-padded to BAND_UNROLL so that its loop has a fixed length
        # (vectorised), and as many zero pads stand before each episode's virtual event.
        self._pads = max(self.window, BAND_UNROLL)
        self._motion_arrays = self.motion.arrays(self._pads)
        # The identity motion (pred = bel): the kernel's update with it is the correction step alone.
        self._identity_motion = MotionArrays(np.zeros(self._pads + 1), 1.0, 1.0, 0.0)
        self._sensor_arrays = SensorArrays(
            1.0 / (self.sigma * self.sigma),
            -0.5 * sensor_scale(self.sigma.shape[0], self.sensor.aggregation, self.sensor.temperature),
            robust_cap(self.sensor.outlier),
        )
        self._chains: list[Chain] = []
        self._parallel_min_events = PARALLEL_MIN_EVENTS
        self.relocalisations = 0
        self.last_sensor_s = 0.0
        self.last_motion_s = 0.0
        self._layout(())

    @classmethod
    def from_config(cls, config: AIRConfig, sigma: FloatArray, backend: Backend = "numba") -> EventMatcher:
        """The matcher of a whole configuration: its motion model (``matching``) and sensor model
        (``likelihood``, all of Eq 12)."""
        return cls(config.matching, sigma, backend, sensor=config.likelihood)

    # ------------------------------------------------------------ the tracked episodes

    @property
    def parallel_min_events(self) -> int:
        """Episodes at least this long are updated on all numba threads (a knob, off by default: see kernels)."""
        return self._parallel_min_events

    @parallel_min_events.setter
    def parallel_min_events(self, events: int) -> None:
        self._parallel_min_events = int(events)
        self._split_by_length()

    def _layout(self, chains: Sequence[Chain], carried: dict[int, FloatArray] | None = None) -> None:
        kernel = self._reference is None
        self.layout = FilterLayout.build(chains, self._pads, self.sigma.shape[0], masks=self.backend == "numpy",
                                         weights=self._sensor_arrays.weights if kernel else None, carried=carried)
        lay = self.layout
        if self._reference is not None:
            self._reference.laid_out(lay)
        k = len(chains)
        # The outputs: (event, argmax) and (entropy, peak, mass): the kernel's beliefs are unnormalised.
        self._out = Outputs(np.zeros((2, k), dtype=np.int64), np.zeros((3, k)))
        self._out.values[2] = 1.0
        # The kernel's scratch, one episode at a time, sized by the longest.
        longest = int(lay.sizes.max()) if lay.sizes.size else 0
        self._scratch = scratch_for(longest if kernel else 0)
        args = KernelArgs(lay.kernel_arrays(), self._sensor_arrays, self._motion_arrays, self.config.theta_h,
                          self._scratch, self._out)
        # The predict step alone: p(o | e) = 1 everywhere (the Gaussian's path times 0: no truncated pass
        # to zero out); the correct step alone: the identity motion.
        no_sensing = self._sensor_arrays._replace(factor=0.0, cap=math.inf)
        self._args = {"update": args.packed(), "predict": args._replace(sensor=no_sensing).packed(),
                      "correct": args._replace(motion=self._identity_motion).packed()}
        self._split_by_length()

    def _split_by_length(self) -> None:
        """Each readings buffer's episodes: those the one-thread kernel updates, and those long enough
        for the ``prange`` path (made when the layout or the knob changes, not per update)."""
        cut, sizes = self._parallel_min_events, self.layout.sizes
        self._split = [(obs, eps[sizes[eps] < cut], eps[sizes[eps] >= cut].tolist()) for obs, eps in self.layout.groups]

    def track(self, chains: Sequence[Chain]) -> None:
        """Set the recalled episodes; beliefs of episodes tracked before are carried over."""
        ids = [c.episode_id for c in chains]
        if ids == [c.episode_id for c in self._chains] and all(
            a.observations.shape == b.observations.shape
            for a, b in zip(chains, self._chains, strict=True)
        ):
            return
        carried = {c.episode_id: self.belief(i) for i, c in enumerate(self._chains)}
        self._chains = list(chains)
        if self._reference is not None:
            self._reference.track(self._chains)
        self._layout(self._chains, carried)

    @property
    def chains(self) -> tuple[Chain, ...]:
        """The tracked episodes, in tracking order (belief ``i`` is ``chains[i]``'s)."""
        return tuple(self._chains)

    @property
    def episode_ids(self) -> list[int]:
        return [c.episode_id for c in self._chains]

    # ------------------------------------------------------------ the beliefs

    def reset(self) -> None:
        """Forget every belief (a new run): all mass back on each virtual event 0."""
        self._layout(self._chains)

    def belief(self, i: int) -> FloatArray:
        """Belief of the i-th tracked episode over (virtual event 0, e_1..e_n): a copy."""
        # The kernel leaves its beliefs unnormalised with their sum in the outputs' mass (1 elsewhere).
        return self.layout.belief[self.layout.span(i)] / self._out.values[2, i]

    def set_belief(self, i: int, belief: FloatArray) -> None:
        """Replace the belief of the i-th tracked episode over (virtual event 0, e_1..e_n), normalised."""
        b = np.asarray(belief, dtype=np.float64)
        n = int(self.layout.sizes[i])
        if b.shape != (n + 1,) or not np.isfinite(b).all() or (b < 0).any() or not b.sum() > 0.0:
            raise ValueError(f"EventMatcher.set_belief: expected {n + 1} finite values >= 0, not all 0")
        self.layout.belief[self.layout.span(i)] = b / b.sum()
        self._out.values[2, i] = 1.0  # the kernel's belief mass: this belief is normalised

    # ------------------------------------------------------------ the filter

    def update(self, observation: FloatArray | None, executed_behavior: int) -> list[Match]:
        """One event-matching cycle over every tracked episode (Eq 11-17): :meth:`predict` with the
        executed behavior b_tau, then :meth:`correct` with the observation, in one pass.

        ``observation=None`` is the time update alone (:meth:`predict`).
        """
        if observation is None:
            return self.predict(executed_behavior)
        return self._step(self._checked(observation), int(executed_behavior), "update")

    def predict(self, executed_behavior: int) -> list[Match]:
        """The prediction step of Eq 11: bel(e_q) <- eta sum_j p(e_q | b_tau, e_j) bel(e_j) (Eq 13-14),
        nothing sensed; then Eq 15-17 on the predicted beliefs."""
        return self._step(np.zeros(self.sigma.shape), int(executed_behavior), "predict")

    def correct(self, observation: FloatArray) -> list[Match]:
        """The correction step of Eq 11: bel(e_q) <- eta p(o_tau | e_q) bel(e_q) (Eq 12); then Eq 15-17.

        An episode with no belief on its events (all of it on the virtual event 0, before any
        :meth:`predict`) is weighed by the sensor model alone, as a relocalisation.
        """
        return self._step(self._checked(observation), 0, "correct")

    def _checked(self, observation: FloatArray) -> FloatArray:
        o = np.ascontiguousarray(observation, dtype=np.float64)
        if o.shape != self.sigma.shape:
            raise ValueError(f"EventMatcher.update: observation: expected shape {self.sigma.shape}, got {o.shape}")
        return o

    def _step(self, o: FloatArray, executed: int, step: Step) -> list[Match]:
        """One of the three steps over every tracked episode, by the kernel or by the numpy reference."""
        if not self._chains:
            return []
        ref = self._reference
        if ref is None:
            return self._update_kernel(o, executed, self._args[step])
        self.relocalisations += ref.step(self.layout, o, executed, step)
        self.last_sensor_s, self.last_motion_s = ref.last_sensor_s, ref.last_motion_s
        return self.matches()

    def _update_kernel(self, o: FloatArray, executed: int, args: tuple) -> list[Match]:  # type: ignore[type-arg]
        """The numba path: one kernel call per readings buffer (one for a memory's episodes)."""
        t0 = time.perf_counter()
        for obs, serial, parallel in self._split:
            if serial.size:
                self._count_relocalisations(limited_update(obs, serial, o, executed, args))
            for e in parallel:  # long episodes on every numba threads (off by default)
                self._count_relocalisations(parallel_episode_update(obs, e, o, executed, args))
        self.last_sensor_s = time.perf_counter() - t0  # sensor model and motion model are fused
        self.last_motion_s = 0.0
        event, argmax = self._out.events.tolist()
        entropy, peak, _ = self._out.values.tolist()
        return list(map(Match._make, zip(self.layout.ids, event, argmax, entropy, peak, strict=True)))

    def _count_relocalisations(self, relocs: int) -> None:
        if relocs < 0:  # the kernels check before writing anything, so no belief has changed
            raise ValueError("EventMatcher.update: observation: expected finite readings, got NaN or inf")
        self.relocalisations += relocs

    def matches(self) -> list[Match]:
        """Eq 15-17 on the current beliefs: the matched event of each episode, or -1 if novel."""
        out = []
        for i, c in enumerate(self._chains):
            if self.layout.belief[self.layout.virtual[i]] > 0.0:  # not updated yet: still on the virtual event 0
                out.append(Match(c.episode_id, -1, -1, 1.0, 0.0))
                continue
            post = self.belief(i)[1:]
            h = normalised_entropy(post)
            k = int(np.argmax(post))
            event = k if h <= self.config.theta_h else -1  # Eq 16
            out.append(Match(c.episode_id, event, k, h, float(post[k])))
        return out
