"""The numpy references of event matching (Eq 11-17): the banded and the full transitions.

:class:`~episodic_air.episodic.matching.EventMatcher` runs its limited update as a numba kernel
(:func:`~episodic_air.episodic.kernels.limited_update`); this module is the same filter written
plainly, over the same :class:`~episodic_air.episodic.layout.FilterLayout`, for the tests and for
the O(n^2) baseline:

* the sensor model of Eq 12 per episode (:class:`~episodic_air.episodic.likelihood.SensorModel`);
* the prediction of Eq 11 (the sum over j) with the motion model of Eq 13-14, either ``limited``
  (:func:`predict_banded`: d = 1..window as shifted adds, the epsilon_m floor as
  ``epsilon_m * sum(belief)``, O(n)) or ``full`` (:func:`predict_full`: the (n+1) x (n+1) matrix
  built and multiplied every update, O(n^2), as a naive implementation would);
* the posterior ``eta p(o | e_q) pred(e_q)`` normalised per episode in log space (:func:`posterior`).

:class:`ReferenceFilter` is the three in one object with the interface the matcher calls.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from episodic_air.config import LikelihoodConfig
from episodic_air.episodic.chain import Chain
from episodic_air.episodic.layout import FilterLayout
from episodic_air.episodic.likelihood import SensorModel
from episodic_air.episodic.motion import MotionModel

__all__ = ["ReferenceFilter", "Step", "Transitions", "posterior", "predict_banded", "predict_full"]

FloatArray = NDArray[np.float64]
Step = Literal["update", "predict", "correct"]
"""One cycle of Eq 11 (``update``), its prediction alone or its correction alone."""
Transitions = Literal["limited", "full"]


def predict_banded(layout: FilterLayout, motion: MotionModel, executed: int) -> FloatArray:
    """sum_j p(e_q | b_tau, e_j) bel(e_j) with d = 1..window (Eq 13, limited), every episode at once."""
    return motion.predict_banded(layout.belief, layout.behaviors, executed, layout.starts, layout.episode_of,
                                 layout.is_event)


def predict_full(layout: FilterLayout, chains: Sequence[Chain], motion: MotionModel, executed: int) -> FloatArray:
    """sum_j p(e_q | b_tau, e_j) bel(e_j) over every pair (Eq 13, full): the transition matrix of each
    episode built and multiplied (O(n^2))."""
    pred = np.zeros_like(layout.belief)
    for i, c in enumerate(chains):
        span = layout.span(i)
        pred[span] = layout.belief[span] @ motion.matrix(c.behaviors, executed)
    return pred


def posterior(layout: FilterLayout, pred: FloatArray, loglik: FloatArray) -> int:
    """bel(e_q) <- eta p(o | e_q) pred(e_q) (Eq 11), normalised per episode in log space, in place.

    An episode whose prediction is all zero (epsilon_m = 0, all mass at the end of the chain) is
    weighed by the sensor model alone (a uniform prediction); returns how many were.
    """
    relocalised = 0
    for i in range(layout.sizes.shape[0]):
        n = int(layout.sizes[i])
        events = layout.events(i)
        p = pred[events]
        ll = loglik[events]
        if not np.any(p > 0.0):
            # Nothing can move forward (epsilon_m = 0, mass at the end): relocalise on the sensor model.
            p = np.ones(n)
            relocalised += 1
        with np.errstate(divide="ignore"):
            logpost = np.log(p) + ll
        y = logpost - logpost.max()
        # Terms under exp(-700) (< 1e-304 of the peak) are 0, as in the numba kernel: no belief
        # goes subnormal, and both backends agree on which events keep any mass at all.
        post = np.where(y > -700.0, np.exp(np.maximum(y, -700.0)), 0.0)
        post /= post.sum()
        layout.belief[layout.virtual[i]] = 0.0
        layout.belief[events] = post
    return relocalised


class ReferenceFilter:
    """Eq 11-14 in numpy over a :class:`FilterLayout` (module docstring): ``limited`` or ``full``."""

    def __init__(self, motion: MotionModel, sigma: FloatArray, sensor: LikelihoodConfig,
                 transitions: Transitions) -> None:
        self.motion = motion
        self.sigma = sigma
        self.sensor = sensor
        self.transitions: Transitions = transitions
        self._chains: list[Chain] = []
        self._models: list[SensorModel] = []
        self._loglik = np.zeros(0)
        self.last_sensor_s = 0.0
        self.last_motion_s = 0.0

    def track(self, chains: Sequence[Chain]) -> None:
        """The sensor model of each recalled episode (Eq 12)."""
        self._chains = list(chains)
        s = self.sensor
        self._models = [SensorModel(c.observations, self.sigma, s.aggregation, s.temperature, s.outlier)
                        for c in self._chains]

    def laid_out(self, layout: FilterLayout) -> None:
        """A new layout (tracked episodes, or all beliefs reset): the log-likelihood buffer beside it."""
        self._loglik = np.zeros(layout.belief.shape[0])

    def step(self, layout: FilterLayout, o: FloatArray, executed: int, step: Step) -> int:
        """One of the three steps over every episode of ``layout``, in place; the relocalisations."""
        if not np.isfinite(o).all():
            raise ValueError("EventMatcher.update: observation: expected finite readings, got NaN or inf")
        t0 = time.perf_counter()
        for i, model in enumerate(self._models):  # sensor model, Eq 12
            ll = self._loglik[layout.events(i)]
            if step == "predict":
                ll.fill(0.0)
            else:
                model.log_likelihood(o, out=ll)
        t1 = time.perf_counter()
        if step == "correct":
            pred = np.zeros_like(layout.belief)  # the identity motion: the belief over the events
            for i in range(len(self._chains)):
                pred[layout.events(i)] = layout.belief[layout.events(i)]
        elif self.transitions == "limited":
            pred = predict_banded(layout, self.motion, executed)
        else:
            pred = predict_full(layout, self._chains, self.motion, executed)
        t2 = time.perf_counter()
        relocalised = posterior(layout, pred, self._loglik)
        self.last_sensor_s = t1 - t0
        self.last_motion_s = t2 - t1
        return relocalised
