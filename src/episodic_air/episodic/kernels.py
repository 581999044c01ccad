"""Numba kernels of the hot paths: the limited-mode Bayes update (Eq 11-16) and the utilities (Eq 18).

Every kernel has a numpy reference it must equal to ~1e-12 (``tests/episodic/test_kernels.py``):

* :func:`limited_update` -- :meth:`EventMatcher.update <episodic_air.episodic.matching.EventMatcher.update>`
  with ``backend="numpy"``;
* :func:`utilities_backward` -- :func:`episodic_air.episodic.selection.utilities` (the Python loop).

:func:`limited_update` does, per recalled episode, the sensor model (Eq 12), the banded prediction
(Eq 13-14, limited), the log-space posterior (Eq 11) and the entropy (Eq 15) in three passes, of
which only the first reads the (n, m) readings:

1. for each event q: ``d2 = sum_s w_s (x_qs - o_s)^2`` (straight from the stored readings -- no copy,
   no cached norms), the band ``sum_{d=1..w} Poisson(d) bel(q - d)`` (+ the optional stay term),
   the kappa_m weight and the epsilon_m floor, then ``x_q = log pred_q + log p(o | e_q)`` and its max;
2. ``e_q = exp(x_q - max)``, ``S = sum e_q`` and ``T = sum e_q (x_q - max)``;
3. ``bel_q = e_q / S`` and its argmax (terms under ``exp(-700)`` are flushed to 0, see :func:`_pass2`).
   The entropy needs no third log:
   ``H = -sum p ln p = ln S - T / S`` (nats), divided by ``ln n`` (Eq 15, normalised).

The prediction sums in the same order as the numpy reference, so it is bitwise the same; the sensor
model sums the squared differences directly (the numpy reference expands the square, which is one
BLAS gemv but loses ~1e-16 * ||x||^2 of accuracy), so the two agree to the rounding of the expansion.

Episodes of at least ``parallel_min`` events (default :data:`PARALLEL_MIN_EVENTS`) run each pass over
chunks in parallel (``prange``); each chunk keeps its own max and sums, merged as a log-sum-exp.
On a loaded machine a parallel region waits for its slowest thread, so the threshold is a knob.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

__all__ = ["HYBRID_MIN_EVENTS", "PARALLEL_MIN_EVENTS", "hybrid_update", "limited_update", "utilities_backward"]

PARALLEL_MIN_EVENTS = 1 << 62
"""Default threshold of the ``prange`` path: off. On the shared 2-core box a parallel region waits for
a thread descheduled by other work (10^6 events: 13 ms idle, 66 ms loaded, vs 24 ms on one thread);
set ``EventMatcher.parallel_min_events`` (e.g. 50_000) on a dedicated machine."""

_CHUNK = 16_384


_FAST = {"reassoc", "contract"}  # lets the compiler reassociate sums into SIMD lanes; no finite-math assumption


@njit(cache=True, fastmath=_FAST)
def _pass1(
    obs: np.ndarray, row0: int, v: int, lo: int, hi: int, belief: np.ndarray, behaviors: np.ndarray,
    scratch: np.ndarray, o: np.ndarray, weights: np.ndarray, factor: float, band: np.ndarray, stay: float,
    executed: int, kappa: float, floor: float,
) -> tuple[float, bool]:
    """x_q = log pred_q + log p(o | e_q) into scratch for events q in [lo, hi); returns (max, any pred > 0)."""
    m = obs.shape[1]
    window = band.shape[0] - 1
    top = -np.inf
    any_pos = False
    for q in range(lo, hi):
        p = v + q
        acc = 0.0
        for d in range(1, window + 1):  # pads before the virtual event are 0: same sum as the reference
            acc += band[d] * belief[p - d]
        if stay > 0.0:
            acc += stay * belief[p]
        acc *= 1.0 if behaviors[p] == executed else kappa
        acc += floor
        row = row0 + q - 1
        d2 = 0.0
        for s in range(m):
            dx = obs[row, s] - o[s]
            d2 += weights[s] * dx * dx
        if acc > 0.0:
            any_pos = True
            x = math.log(acc) + factor * d2
        else:
            x = -np.inf
        scratch[p] = x
        if x > top:
            top = x
    return top, any_pos


@njit(cache=True, fastmath=_FAST)
def _pass1_sensor_only(
    obs: np.ndarray, row0: int, v: int, lo: int, hi: int, scratch: np.ndarray, o: np.ndarray,
    weights: np.ndarray, factor: float,
) -> float:
    """Relocalisation (uniform prediction): x_q = log p(o | e_q); returns the max."""
    m = obs.shape[1]
    top = -np.inf
    for q in range(lo, hi):
        row = row0 + q - 1
        d2 = 0.0
        for s in range(m):
            dx = obs[row, s] - o[s]
            d2 += weights[s] * dx * dx
        x = factor * d2
        scratch[v + q] = x
        if x > top:
            top = x
    return top


@njit(cache=True)
def _pass2(scratch: np.ndarray, lo: int, hi: int, top: float) -> tuple[float, float]:
    """e = exp(x - max) in place over flat positions [lo, hi); returns (sum e, sum e (x - max))."""
    s_sum = 0.0
    t_sum = 0.0
    for p in range(lo, hi):
        y = scratch[p] - top
        # Below -700 the term is < 1e-304 of the peak: flushed to 0 so that no belief goes subnormal
        # (subnormal arithmetic is ~100x slower; the numpy reference keeps them, a 1e-304 difference).
        if y > -700.0:
            e = math.exp(y)
            s_sum += e
            t_sum += e * y
        else:
            e = 0.0
        scratch[p] = e
    return s_sum, t_sum


@njit(cache=True)
def _episode_serial(
    obs: np.ndarray, row0: int, n: int, v: int, belief: np.ndarray, behaviors: np.ndarray, scratch: np.ndarray,
    o: np.ndarray, weights: np.ndarray, factor: float, band: np.ndarray, stay: float,
    executed: int, kappa: float, eps: float,
) -> tuple[float, float, float, bool]:
    """Pass 1 and 2 over one episode: returns (max, S, T, relocalised); exp(x_q - max) left in scratch."""
    mass = 0.0
    for p in range(v, v + 1 + n):
        mass += belief[p]
    top, any_pos = _pass1(
        obs, row0, v, 1, n + 1, belief, behaviors, scratch, o, weights, factor, band, stay, executed, kappa,
        eps * mass,
    )
    if not any_pos:  # nothing can move forward: the prediction is uniform, the sensor model decides
        top = _pass1_sensor_only(obs, row0, v, 1, n + 1, scratch, o, weights, factor)
    s_sum, t_sum = _pass2(scratch, v + 1, v + 1 + n, top)
    return top, s_sum, t_sum, not any_pos


@njit(cache=True, parallel=True)
def _episode_parallel(
    obs: np.ndarray, row0: int, n: int, v: int, belief: np.ndarray, behaviors: np.ndarray, scratch: np.ndarray,
    o: np.ndarray, weights: np.ndarray, factor: float, band: np.ndarray, stay: float,
    executed: int, kappa: float, eps: float,
) -> tuple[float, float, float, bool]:
    """:func:`_episode_serial` with each pass split over chunks of events, one thread per chunk."""
    nchunks = (n + _CHUNK - 1) // _CHUNK
    part = np.zeros(nchunks)
    for c in prange(nchunks):
        lo = v + c * _CHUNK
        hi = min(v + 1 + n, lo + _CHUNK)
        acc = 0.0
        for p in range(lo, hi):
            acc += belief[p]
        part[c] = acc
    floor = eps * part.sum()
    tops = np.full(nchunks, -np.inf)
    pos = np.zeros(nchunks, dtype=np.bool_)
    for c in prange(nchunks):
        lo = 1 + c * _CHUNK
        hi = min(n + 1, lo + _CHUNK)
        t, a = _pass1(
            obs, row0, v, lo, hi, belief, behaviors, scratch, o, weights, factor, band, stay, executed, kappa, floor
        )
        tops[c] = t
        pos[c] = a
    reloc = not np.any(pos)
    if reloc:
        for c in prange(nchunks):
            lo = 1 + c * _CHUNK
            hi = min(n + 1, lo + _CHUNK)
            tops[c] = _pass1_sensor_only(obs, row0, v, lo, hi, scratch, o, weights, factor)
    top = tops.max()
    ssum = np.zeros(nchunks)
    tsum = np.zeros(nchunks)
    for c in prange(nchunks):
        lo = v + 1 + c * _CHUNK
        hi = min(v + 1 + n, lo + _CHUNK)
        s_c, t_c = _pass2(scratch, lo, hi, top)
        ssum[c] = s_c
        tsum[c] = t_c
    return top, ssum.sum(), tsum.sum(), reloc


@njit(cache=True)
def limited_update(
    obs: np.ndarray,
    episodes: np.ndarray,
    rows: np.ndarray,
    sizes: np.ndarray,
    virtual: np.ndarray,
    belief: np.ndarray,
    behaviors: np.ndarray,
    scratch: np.ndarray,
    o: np.ndarray,
    weights: np.ndarray,
    factor: float,
    band: np.ndarray,
    stay: float,
    executed: int,
    kappa: float,
    eps: float,
    entropy: np.ndarray,
    argmax: np.ndarray,
    peak: np.ndarray,
    parallel_min: int,
) -> int:
    """One limited-mode update of the episodes ``episodes`` whose readings are rows of ``obs``.

    Episode ``e`` has ``sizes[e]`` events in ``obs[rows[e]:rows[e] + sizes[e]]``; its belief is
    ``belief[virtual[e]:virtual[e] + 1 + sizes[e]]`` (virtual event first, ``window`` zero pads
    before it), the behaviors stored in its events are ``behaviors`` at the same flat positions.
    ``band[d]`` is Poisson(d; d_bar) for d = 0..window; ``stay`` is stay_weight * Poisson(0).
    Writes the new beliefs, and per episode the normalised entropy, argmax and peak; returns the
    number of relocalisations (episodes whose prediction was all zero). Episodes of at least
    ``parallel_min`` events use the ``prange`` path (e.g. :data:`PARALLEL_MIN_EVENTS`).
    """
    relocs = 0
    for i in range(episodes.shape[0]):
        e = episodes[i]
        n = sizes[e]
        v = virtual[e]
        if n >= parallel_min:
            top, s_sum, t_sum, reloc = _episode_parallel(
                obs, rows[e], n, v, belief, behaviors, scratch, o, weights, factor, band, stay, executed, kappa, eps,
            )
        else:
            top, s_sum, t_sum, reloc = _episode_serial(
                obs, rows[e], n, v, belief, behaviors, scratch, o, weights, factor, band, stay, executed, kappa, eps,
            )
        if reloc:
            relocs += 1
        belief[v] = 0.0
        best = -1.0
        k = 0
        for q in range(n):
            p = v + 1 + q
            val = scratch[p] / s_sum
            belief[p] = val
            if val > best:
                best = val
                k = q
        argmax[e] = k
        peak[e] = best
        if n <= 1:
            entropy[e] = 0.0
        else:
            h = (math.log(s_sum) - t_sum / s_sum) / math.log(n)
            entropy[e] = min(max(h, 0.0), 1.0)
    return relocs


@njit(cache=True)
def utilities_backward(
    rewards: np.ndarray, behaviors: np.ndarray, pmf: np.ndarray, horizon: int, kappa: float
) -> np.ndarray:
    """U(e_i) of Eq 18 in one backward pass; ``pmf[d]`` is Poisson(d; d_bar) for d = 0..horizon."""
    n = rewards.shape[0]
    u = np.zeros(n)
    for i in range(n - 1, -1, -1):
        hi = min(n, i + 1 + horizon)
        if i + 1 < hi:
            nxt = behaviors[i + 1]
            acc = 0.0
            for k in range(i + 1, hi):
                w = 1.0 if behaviors[k] == nxt else kappa
                acc += pmf[k - i] * w * u[k]
            u[i] = rewards[i] + acc
        else:
            u[i] = rewards[i]
    return u


# ---------------------------------------------------------------- long episodes: numba passes + numpy SIMD
#
# For a long episode the scalar libm log and exp of _pass1/_pass2 (~7 ns each per event) cost more than
# reading the (n, m) readings. :func:`hybrid_update` splits the work: numba computes the prediction and the
# log-likelihood without any transcendental (:func:`_split_pass`), numpy takes the logs and exps with its
# SIMD loops (~1.3 ns per event), and numba finishes. Same semantics as :func:`limited_update` (the same
# relocalisation rule and the same exp(-700) floor); the results agree to the rounding of the two libms.

HYBRID_MIN_EVENTS = 20_000
"""Episodes of at least this many events take :func:`hybrid_update` (a knob on the matcher)."""


@njit(cache=True, fastmath=_FAST)
def _split_pass(
    obs: np.ndarray, row0: int, v: int, n: int, belief: np.ndarray, behaviors: np.ndarray, o: np.ndarray,
    weights: np.ndarray, factor: float, band: np.ndarray, stay: float, executed: int, kappa: float, floor: float,
    pred: np.ndarray, ll: np.ndarray,
) -> bool:
    """pred[q-1] = the prediction of event q (as _pass1), ll[q-1] = log p(o | e_q); True if any pred > 0."""
    m = obs.shape[1]
    window = band.shape[0] - 1
    any_pos = False
    for q in range(1, n + 1):
        p = v + q
        acc = 0.0
        for d in range(1, window + 1):
            acc += band[d] * belief[p - d]
        if stay > 0.0:
            acc += stay * belief[p]
        acc *= 1.0 if behaviors[p] == executed else kappa
        acc += floor
        pred[q - 1] = acc
        if acc > 0.0:
            any_pos = True
        row = row0 + q - 1
        d2 = 0.0
        for s in range(m):
            dx = obs[row, s] - o[s]
            d2 += weights[s] * dx * dx
        ll[q - 1] = factor * d2
    return any_pos


@njit(cache=True)
def _add_max(x: np.ndarray, ll: np.ndarray) -> float:
    """x += ll in place; returns the max."""
    top = -np.inf
    for i in range(x.shape[0]):
        val = x[i] + ll[i]
        x[i] = val
        if val > top:
            top = val
    return top


@njit(cache=True)
def _shift_flush(x: np.ndarray, top: float) -> None:
    """x - top in place, with everything at or under -700 set to -inf (exp gives exactly 0, as _pass2)."""
    for i in range(x.shape[0]):
        y = x[i] - top
        x[i] = y if y > -700.0 else -np.inf


@njit(cache=True)
def _finish(e: np.ndarray, y: np.ndarray, belief: np.ndarray, v: int) -> tuple[float, float, int, float]:
    """S = sum e, T = sum e y (e > 0 only); belief[v+1+q] = e[q] / S; returns (S, T, argmax, peak)."""
    n = e.shape[0]
    s_sum = 0.0
    t_sum = 0.0
    for i in range(n):
        if e[i] > 0.0:
            s_sum += e[i]
            t_sum += e[i] * y[i]
    belief[v] = 0.0
    best = -1.0
    k = 0
    for i in range(n):
        val = e[i] / s_sum
        belief[v + 1 + i] = val
        if val > best:
            best = val
            k = i
    return s_sum, t_sum, k, best


def hybrid_update(
    obs: np.ndarray, row0: int, n: int, v: int, belief: np.ndarray, behaviors: np.ndarray, o: np.ndarray,
    weights: np.ndarray, factor: float, band: np.ndarray, stay: float, executed: int, kappa: float, eps: float,
    pred: np.ndarray, ll: np.ndarray,
) -> tuple[float, int, float, bool]:
    """One limited-mode update of one long episode; returns (normalised entropy, argmax, peak, relocalised).

    ``pred`` and ``ll`` are scratch buffers of at least ``n`` floats.
    """
    pred, ll = pred[:n], ll[:n]
    mass = float(belief[v : v + 1 + n].sum())
    any_pos = _split_pass(obs, row0, v, n, belief, behaviors, o, weights, factor, band, stay, executed, kappa,
                          eps * mass, pred, ll)
    if any_pos:
        with np.errstate(divide="ignore"):
            np.log(pred, out=pred)
    else:  # nothing can move forward: the prediction is uniform, the sensor model decides
        pred[:] = 0.0
    top = _add_max(pred, ll)
    _shift_flush(pred, top)
    np.exp(pred, out=ll)
    s_sum, t_sum, k, best = _finish(ll, pred, belief, v)
    h = 0.0 if n <= 1 else min(max((math.log(s_sum) - t_sum / s_sum) / math.log(n), 0.0), 1.0)
    return h, k, best, not any_pos
