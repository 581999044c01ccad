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
sensor model, band, posterior and entropy, reading the readings once); ``backend="numpy"`` is the
vectorised reference above, kept for the tests. The full mode is numpy in both (the O(n^2) baseline).
The kernel keeps each belief unnormalised (its max is 1) with its sum beside it; :meth:`EventMatcher.belief`
returns it normalised.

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
from episodic_air.episodic.likelihood import SensorModel, robust_cap, sensor_scale
from episodic_air.episodic.motion import MotionArrays, MotionModel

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
        # Episodes at least this long are updated on all numba threads (a knob: see kernels).
        self.parallel_min_events = PARALLEL_MIN_EVENTS
        self.sigma = np.asarray(sigma, dtype=np.float64)
        self.window = config.window
        self.motion = MotionModel(config)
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
        self._models: list[SensorModel] = []
        self.relocalisations = 0
        self.last_sensor_s = 0.0
        self.last_motion_s = 0.0
        self._layout(())

    @classmethod
    def from_config(cls, config: AIRConfig, sigma: FloatArray, backend: Backend = "numba") -> EventMatcher:
        """The matcher of a whole configuration: its motion model (``matching``) and sensor model
        (``likelihood``, all of Eq 12)."""
        return cls(config.matching, sigma, backend, sensor=config.likelihood)

    # ------------------------------------------------------------ layout

    @property
    def _kernel(self) -> bool:
        """Does the numba kernel run the update (the limited mode), or the numpy code?"""
        return self.backend == "numba" and self.config.transitions == "limited"

    def _layout(self, chains: Sequence[Chain], carried: dict[int, FloatArray] | None = None) -> None:
        kernel = self._kernel
        self.layout = FilterLayout.build(chains, self._pads, self.sigma.shape[0], masks=self.backend == "numpy",
                                         weights=self._sensor_arrays.weights if kernel else None, carried=carried)
        lay = self.layout
        self._loglik = np.zeros(0 if kernel else lay.belief.shape[0])  # the log-likelihoods of the numpy paths
        k = len(chains)
        # The outputs: (event, argmax) and (entropy, peak, mass): the kernel's beliefs are unnormalised.
        self._out = Outputs(np.zeros((2, k), dtype=np.int64), np.zeros((3, k)))
        self._out.values[2] = 1.0
        self._split: list[tuple[FloatArray, IntArray, IntArray]] = []  # (readings, one-thread, prange) episodes
        self._split_for: int | None = None  # the parallel_min_events the split was made for
        # The kernel's scratch, one episode at a time, sized by the longest.
        longest = int(lay.sizes.max()) if lay.sizes.size else 0
        self._scratch = scratch_for(longest if kernel else 0)
        args = KernelArgs(lay.kernel_arrays(), self._sensor_arrays, self._motion_arrays, self.config.theta_h,
                          self._scratch, self._out)
        self._args = args.packed()  # the update: predict and correct fused
        # The predict step alone: p(o | e) = 1 everywhere (the Gaussian's path times 0: no truncated pass
        # to zero out); the correct step alone: the identity motion.
        no_sensing = self._sensor_arrays._replace(factor=0.0, cap=math.inf)
        self._args_predict = args._replace(sensor=no_sensing).packed()
        self._args_correct = args._replace(motion=self._identity_motion).packed()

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
        self._models = []
        if not self._kernel:
            self._models = [
                SensorModel(c.observations, self.sigma, self.sensor.aggregation, self.sensor.temperature,
                            self.sensor.outlier)
                for c in self._chains
            ]
        self._layout(self._chains, carried)

    def reset(self) -> None:
        """Forget every belief (a new run): all mass back on each virtual event 0."""
        self._layout(self._chains)

    def relocalise(self, weight: float = 1.0, episodes: Sequence[int] | None = None) -> None:
        """Spread belief over the whole episode: ``bel <- (1 - weight) bel + weight U(e_1..e_n)``.

        Global re-localisation (``weight = 1``: where the robot was is forgotten; the next update
        weighs every event by the sensor model alone, through the motion model of a uniform belief).
        ``episodes`` are tracked indices (default: all). The belief stays normalised and >= 0; the
        policy of when to call it is the caller's.
        """
        if not 0.0 <= weight <= 1.0:
            raise ValueError(f"EventMatcher.relocalise: weight: expected a number in [0, 1], got {weight!r}")
        for i in range(len(self._chains)) if episodes is None else episodes:
            mixed = (1.0 - weight) * self.belief(i)
            mixed[1:] += weight / int(self.layout.sizes[i])
            self.set_belief(i, mixed)

    def set_belief(self, i: int, belief: FloatArray) -> None:
        """Replace the belief of the i-th tracked episode over (virtual event 0, e_1..e_n), normalised."""
        b = np.asarray(belief, dtype=np.float64)
        n = int(self.layout.sizes[i])
        if b.shape != (n + 1,) or not np.isfinite(b).all() or (b < 0).any() or not b.sum() > 0.0:
            raise ValueError(f"EventMatcher.set_belief: expected {n + 1} finite values >= 0, not all 0")
        self.layout.belief[self.layout.span(i)] = b / b.sum()
        self._out.values[2, i] = 1.0  # the kernel's belief mass: this belief is normalised

    def condition_on_end(self, behavior: int, weight: float) -> list[Match]:
        """A manoeuvre ``behavior`` has just reported done: multiply the belief of every event that
        is not where one of its runs ends in the episode (the run's last event, +-1) by ``weight``,
        renormalise, and give Eq 15-17 on the result. The likelihood of "its trigger fired here"
        (a departure: a done manoeuvre is an observation too). An episode where ``behavior`` never
        ends keeps its belief; a belief with no mass left on the ends keeps it too (as if weighed by
        ``weight`` everywhere)."""
        if not 0.0 < weight <= 1.0:
            raise ValueError(f"EventMatcher.condition_on_end: weight: expected a number in (0, 1], got {weight!r}")
        for i, c in enumerate(self._chains):
            b = c.behaviors
            ends = (b == behavior) & np.append(b[1:] != behavior, True)
            near = ends | np.append(ends[1:], False) | np.insert(ends[:-1], 0, False)
            if not near.any():
                continue
            weighed = self.belief(i)  # a copy
            weighed[1:] *= np.where(near, 1.0, weight)
            if weighed[1:].sum() > 0.0:
                self.set_belief(i, weighed)
        return self.matches()

    @property
    def episode_ids(self) -> list[int]:
        return [c.episode_id for c in self._chains]

    def belief(self, i: int) -> FloatArray:
        """Belief of the i-th tracked episode over (virtual event 0, e_1..e_n): a copy."""
        # The kernel leaves its beliefs unnormalised with their sum in the outputs' mass (1 elsewhere).
        return self.layout.belief[self.layout.span(i)] / self._out.values[2, i]

    # ------------------------------------------------------------ the filter

    def _predict_limited(self, executed: int) -> FloatArray:
        """sum_j p(e_q | b_tau, e_j) bel(e_j) with d = 1..window (Eq 13, limited), all episodes."""
        lay = self.layout
        return self.motion.predict_banded(lay.belief, lay.behaviors, executed, lay.starts, lay.episode_of,
                                          lay.is_event)

    def _predict_full(self, executed: int) -> FloatArray:
        pred = np.zeros_like(self.layout.belief)
        for i, c in enumerate(self._chains):
            span = self.layout.span(i)
            pred[span] = self.layout.belief[span] @ self.motion.matrix(c.behaviors, executed)
        return pred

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

    def _step(self, o: FloatArray, executed: int, step: Literal["update", "predict", "correct"]) -> list[Match]:
        """One of the three steps over every tracked episode, by the kernel or by numpy."""
        if not self._chains:
            return []
        if self._kernel:
            args = {"update": self._args, "predict": self._args_predict, "correct": self._args_correct}[step]
            return self._update_kernel(o, executed, args)
        if not np.isfinite(o).all():
            raise ValueError("EventMatcher.update: observation: expected finite readings, got NaN or inf")
        t0 = time.perf_counter()
        for i, model in enumerate(self._models):  # sensor model, Eq 12
            ll = self._loglik[self.layout.events(i)]
            if step == "predict":
                ll.fill(0.0)
            else:
                model.log_likelihood(o, out=ll)
        t1 = time.perf_counter()
        if step == "correct":
            pred = np.zeros_like(self.layout.belief)  # the identity motion: the belief over the events
            for i in range(len(self._chains)):
                pred[self.layout.events(i)] = self.layout.belief[self.layout.events(i)]
        elif self.config.transitions == "limited":
            pred = self._predict_limited(executed)
        else:
            pred = self._predict_full(executed)
        t2 = time.perf_counter()
        self._posterior(pred)
        self.last_sensor_s = t1 - t0
        self.last_motion_s = t2 - t1
        return self.matches()

    def _update_kernel(self, o: FloatArray, executed: int, args: tuple) -> list[Match]:  # type: ignore[type-arg]
        """The numba path: one kernel call per readings buffer (one for a memory's episodes)."""
        t0 = time.perf_counter()
        if self._split_for != self.parallel_min_events:
            cut = self.parallel_min_events
            sizes = self.layout.sizes
            self._split = [(obs, eps[sizes[eps] < cut], eps[sizes[eps] >= cut]) for obs, eps in self.layout.groups]
            self._split_for = cut
        for obs, serial, parallel in self._split:
            if serial.size:
                self._count_relocalisations(limited_update(obs, serial, o, executed, args))
            for e in parallel.tolist():  # long episodes on every numba threads (off by default)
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

    def _posterior(self, pred: FloatArray) -> None:
        """eta p(o|e_q) pred(e_q), normalised per episode in log space (Eq 11)."""
        for i in range(len(self._chains)):
            n = int(self.layout.sizes[i])
            events = self.layout.events(i)
            p = pred[events]
            ll = self._loglik[events]
            if not np.any(p > 0.0):
                # Nothing can move forward (epsilon_m = 0, mass at the end): relocalise on the sensor model.
                p = np.ones(n)
                self.relocalisations += 1
            with np.errstate(divide="ignore"):
                logpost = np.log(p) + ll
            y = logpost - logpost.max()
            # Terms under exp(-700) (< 1e-304 of the peak) are 0, as in the numba kernel: no belief
            # goes subnormal, and both backends agree on which events keep any mass at all.
            post = np.where(y > -700.0, np.exp(np.maximum(y, -700.0)), 0.0)
            post /= post.sum()
            self.layout.belief[self.layout.virtual[i]] = 0.0
            self.layout.belief[events] = post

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
