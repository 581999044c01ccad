"""Numba kernels of the hot paths: the limited-mode Bayes update (Eq 11-16) and the utilities (Eq 18).

Every kernel has a numpy reference it must equal to ~1e-12 (``tests/episodic/test_kernels.py``):

* :func:`limited_update` -- :meth:`EventMatcher.update <episodic_air.episodic.matching.EventMatcher.update>`
  with ``backend="numpy"``;
* :func:`utilities_backward` -- :func:`episodic_air.episodic.selection.utilities` (the Python loop).

:func:`limited_update` does, per recalled episode, the sensor model (Eq 12), the banded prediction
(Eq 13-14, limited), the log-space posterior (Eq 11) and the entropy (Eq 15) in blocks of
:data:`BLOCK` events, in passes of which only the first reads the (n, m) readings and every other one
is a loop LLVM vectorises:

1. :func:`_predict` and :func:`_sense`, for each event q: the band ``pred_q = sum_{d=1..w} Poisson(d) bel(q - d)``
   (+ the optional stay term), the kappa_m weight and the epsilon_m floor (Eq 13-14), with their sum
   (> 0 iff some prediction is); and
   ``ll_q = factor * d2_q`` with ``d2_q = sum_s w_s (x_qs - o_s)^2`` expanded as
   ``|x_q|^2_w - 2 x_q . (w o) + |o|^2_w`` -- one dot product per event, ``|x_q|^2_w`` cached when the
   recalled set changes (as the numpy reference, :class:`~episodic_air.episodic.likelihood.SensorModel`);
2. ``x_q = log pred_q + ll_q`` (Eq 11 in log space; :func:`~episodic_air.episodic.vmath.log_add`;
   ``x_q = ll_q`` if no prediction is > 0: the filter relocalises on the sensor model) and its max, in
   one loop; the first argmax is looked for once, in the first block holding the episode's max;
3. ``e_q = exp(x_q - max)``, ``S = sum e_q`` and ``T = sum e_q (x_q - max)``
   (:func:`~episodic_air.episodic.vmath.exp_shifted`; terms under ``exp(-700)`` are flushed to 0, so no
   belief goes subnormal -- subnormal arithmetic is much slower);
4. the belief is left as ``e_q`` with its sum ``S`` beside it (``bel_q = e_q / S`` is taken when it is
   read): the next prediction is linear in it, so its log only shifts by ``log S``, which the max-shift
   cancels, and the epsilon_m floor uses ``S`` as the mass -- no pass is spent normalising. The entropy
   needs no third log: ``H = -sum p ln p = ln S - T / S`` (nats), divided by ``ln n`` (Eq 15,
   normalised); the peak is ``e_argmax / S``.

Departures from a direct transcription, each for speed, each held to the reference by the tests: the
log and exp are :mod:`~episodic_air.episodic.vmath`'s (within 1 ulp of numpy's; libm's scalar calls
kept the loops scalar); the max is LLVM's ``maxnum`` (:mod:`~episodic_air.episodic.intrinsics`; a
select kept its loop scalar); the band is zero-padded to :data:`BAND_UNROLL` events so that its loop
has a fixed length; sums are reassociated into SIMD lanes; the readings are prefetched
:data:`PREFETCH_BYTES` ahead of the loop that reads them.

Episodes of at least ``EventMatcher.parallel_min_events`` events (default :data:`PARALLEL_MIN_EVENTS`:
off) go to :func:`parallel_episode_update`, which spreads their blocks over the numba threads
(``prange``) and merges the blocks' maxima and sums. A parallel region waits for its slowest
thread, so on a shared machine it can be slower than one thread: the threshold is a knob. The
parallel functions are not cached on disk (see :func:`_episode_parallel`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

from episodic_air.episodic.intrinsics import fmax, prefetch
from episodic_air.episodic.motion import MotionArrays
from episodic_air.episodic.vmath import exp_shifted, log_add

__all__ = [
    "BAND_UNROLL", "BLOCK", "PARALLEL_MIN_EVENTS", "PREFETCH_BYTES", "EpisodeArrays", "KernelArgs", "Outputs",
    "Scratch", "SensorArrays", "limited_update", "parallel_episode_update", "scratch_for", "sq_norms_into",
    "utilities_backward",
]

PARALLEL_MIN_EVENTS = 1 << 62
"""Default threshold of the ``prange`` path: off (a parallel region waits for a thread descheduled by
other work); set ``EventMatcher.parallel_min_events`` (e.g. 50_000) on a dedicated machine."""

BAND_UNROLL = 8
"""A band of up to this many events is zero-padded to it: a fixed-length loop the compiler unrolls."""

BLOCK = 2_048
"""Events per block: each block's scratch (2 rows, 32 KB) stays in cache, so a long
episode streams its readings once and touches each per-event array only a few times."""

PREFETCH_BYTES = 4_096
"""How far ahead of the event it reads :func:`_sense` prefetches the readings: a 4 KB page (16 events of
32 readings); 2-16 KB measured alike on the benchmarks' 2-core VM."""

_LINE = 8  # float64 per 64-byte cache line: one prefetch per line of a row

_FAST = {"reassoc", "contract"}  # lets the compiler reassociate sums into SIMD lanes; no finite-math assumption


class EpisodeArrays(NamedTuple):
    """What the update kernels read and write of the recalled episodes (the matcher's layout).

    Episode ``e`` has ``sizes[e]`` events in rows ``rows[e]:rows[e] + sizes[e]`` of its readings
    buffer; its belief is ``belief[virtual[e]:virtual[e] + 1 + sizes[e]]`` (virtual event first, the
    band's zero pads before it), the behaviors stored in its events are ``behaviors`` at the same flat
    positions, and ``sq_norms`` there holds ``sum_s w_s x_qs^2`` (:func:`sq_norms_into`).
    """

    rows: NDArray[np.int64]
    sizes: NDArray[np.int64]
    virtual: NDArray[np.int64]
    belief: NDArray[np.float64]
    behaviors: NDArray[np.int32]
    sq_norms: NDArray[np.float64]


class SensorArrays(NamedTuple):
    """The sensor model of Eq 12 as the kernels read it: log p(o | e_q) = factor * sum_s w_s (x_qs - o_s)^2,
    ``weights`` = w = 1 / sigma^2 and ``factor`` = -1/2 times the aggregation and temperature scale
    (0: a time update, p(o | e) = 1). With a finite ``cap`` (the robust model, ``likelihood.outlier``;
    :func:`~episodic_air.episodic.likelihood.robust_cap`), each sensor's ``w_s (x_qs - o_s)^2 / 2`` is
    truncated at ``cap`` first."""

    weights: NDArray[np.float64]
    factor: float
    cap: float = math.inf


class Scratch(NamedTuple):
    """Scratch of one kernel call (:func:`scratch_for` the longest episode): two rows of a block
    (prediction, log-likelihood), x_q of the whole episode, each block's max."""

    buf: NDArray[np.float64]
    xs: NDArray[np.float64]
    block_tops: NDArray[np.float64]


class Outputs(NamedTuple):
    """Per episode e: ``events[0, e]`` the matched event (Eq 16; -1: novel), ``events[1, e]`` the argmax;
    ``values[0, e]`` the normalised entropy (Eq 15), ``values[1, e]`` the peak and ``values[2, e]`` the
    belief's mass (the kernels leave each belief unnormalised, its sum here)."""

    events: NDArray[np.int64]
    values: NDArray[np.float64]


class KernelArgs(NamedTuple):
    """Everything an update kernel reads besides the call's readings, observation and behavior, by name.

    The kernels take it as :meth:`packed`, plain nested tuples (numba unboxes a plain tuple in C, a
    NamedTuple through Python, which costs a few microseconds per call); each kernel unpacks the
    group it needs into named variables.
    """

    episodes: EpisodeArrays
    sensor: SensorArrays
    motion: MotionArrays
    theta: float
    """theta_H of Eq 16."""
    scratch: Scratch
    out: Outputs

    def packed(self) -> tuple:  # type: ignore[type-arg]
        """The same groups as plain tuples, what the kernels are called with."""
        return (tuple(self.episodes), tuple(self.sensor), tuple(self.motion), self.theta, tuple(self.scratch),
                tuple(self.out))


@njit(cache=True, inline="always")
def _behavior_weight(stored: int, executed: int, kappa: float) -> float:
    """The kappa_m factor of Eq 13, compiled (the numpy form: ``MotionModel.weight``)."""
    return 1.0 if stored == executed else kappa


@njit(cache=True, fastmath=_FAST)
def _predict(
    v: int, lo: int, hi: int, belief: np.ndarray, behaviors: np.ndarray, motion: tuple,  # type: ignore[type-arg]
    executed: int, floor: float, pred: np.ndarray,
) -> bool:
    """pred[q-lo] = the prediction of event q (Eq 13, limited) for q in [lo, hi); True if any is > 0.

    ``motion`` is :class:`~episodic_air.episodic.motion.MotionArrays` as a plain tuple; ``floor`` is
    epsilon_m times the belief's mass."""
    band, stay, kappa, _ = motion
    window = band.shape[0] - 1
    n = hi - lo
    # The band, vectorised across events: bel[i + window] is the belief of event lo + i; the pads
    # before the virtual event are 0, so no sum reaches into the episode before.
    bel = belief[v + lo - window : v + hi]
    beh = behaviors[v + lo : v + hi]
    out = pred[:n]
    total = 0.0  # every term is >= 0, so the sum is > 0 iff one of them is (a sum vectorises, a max does not)
    if window == BAND_UNROLL:  # a fixed-length inner loop: unrolled, and the loop over events vectorised
        for i in range(n):
            acc = stay * bel[i + BAND_UNROLL]  # stay = 0 unless the (departure) stay term is on
            for d in range(1, BAND_UNROLL + 1):
                acc += band[d] * bel[i + BAND_UNROLL - d]
            p = acc * _behavior_weight(beh[i], executed, kappa) + floor
            out[i] = p
            total += p
        return total > 0.0
    for i in range(n):
        out[i] = stay * bel[i + window]
    for d in range(1, window + 1):
        w_d = band[d]
        for i in range(n):
            out[i] += w_d * bel[i + window - d]
    for i in range(n):
        p = out[i] * _behavior_weight(beh[i], executed, kappa) + floor
        out[i] = p
        total += p
    return total > 0.0


@njit(cache=True, fastmath=_FAST)
def _sense(
    obs: np.ndarray, row0: int, v: int, lo: int, hi: int, sq_norms: np.ndarray, o_terms: tuple,  # type: ignore[type-arg]
    factor: float, ll: np.ndarray,
) -> None:
    """ll[q-lo] = log p(o | e_q) (Eq 12) for q in [lo, hi): one dot product per event, vectorised
    across the m sensors. ``sq_norms`` (at the flat positions of the beliefs) holds ``sum_s w_s x_qs^2``,
    ``wo = w o`` and ``o_norm = o . w o``: ``d2 = sq_norms - 2 x.wo + o_norm``, as in
    :class:`~episodic_air.episodic.likelihood.SensorModel`.

    Each event first prefetches the readings :data:`PREFETCH_BYTES` ahead (``obs`` is C-contiguous, so
    they are the next events' rows, into the next block): with the hardware prefetcher alone, a long
    episode's loop waited on memory, slower than one ``obs.sum()`` over the same readings.

    ``o_terms`` = (w o, o . w o, o, w, cap): with a finite ``cap``, the robust model instead
    (:func:`_sense_robust`)."""
    wo, o_norm, o, weights, cap = o_terms
    m = obs.shape[1]
    n = hi - lo
    lls = ll[:n]
    if cap < math.inf:
        _sense_robust(obs, row0 + lo - 1, n, o, weights, cap, -2.0 * factor, lls)
        return
    sq = sq_norms[v + lo : v + hi]
    ahead = max(1, PREFETCH_BYTES // (8 * m)) * m  # in elements, whole rows
    last = obs.shape[0] * m - 1
    for i in range(n):
        row = row0 + lo - 1 + i
        at = row * m + ahead
        for j in range(0, m, _LINE):
            prefetch(obs, min(at + j, last))
        dot = 0.0
        for s in range(m):
            dot += obs[row, s] * wo[s]
        d2 = sq[i] - 2.0 * dot + o_norm
        lls[i] = factor * (d2 if d2 > 0.0 else 0.0)  # the expansion can round a true 0 below 0


@njit(cache=True, fastmath=_FAST)
def _sense_robust(obs: np.ndarray, row0: int, n: int, o: np.ndarray, weights: np.ndarray, cap: float,
                  scale: float, lls: np.ndarray) -> None:
    """lls[i] = -scale * sum_s min(w_s (x_s - o_s)^2 / 2, cap) for rows row0..row0+n-1: the robust
    sensor model (:func:`~episodic_air.episodic.likelihood.robust_log_kernel`), a truncated sum per
    event (no quadratic form to expand; the min vectorises)."""
    m = obs.shape[1]
    for i in range(n):
        row = row0 + i
        acc = 0.0
        for s in range(m):
            d = obs[row, s] - o[s]
            acc += min(0.5 * weights[s] * d * d, cap)
        lls[i] = -scale * acc


@njit(cache=True, fastmath=_FAST)
def sq_norms_into(obs: np.ndarray, row0: int, n: int, weights: np.ndarray, out: np.ndarray) -> None:
    """out[q] = sum_s w_s obs[row0 + q, s]^2 for q < n (the cached term of the sensor model)."""
    m = obs.shape[1]
    for q in range(n):
        acc = 0.0
        for s in range(m):
            x = obs[row0 + q, s]
            acc += weights[s] * x * x
        out[q] = acc


@njit(cache=True, error_model="numpy")
def _first_argmax(xs: np.ndarray, block_tops: np.ndarray, top: float, n: int) -> int:
    """The first q - 1 with xs[q - 1] == top (the first block whose max is ``top``, then its first event)."""
    for c in range((n + BLOCK - 1) // BLOCK):
        if block_tops[c] == top:
            for i in range(c * BLOCK, min(n, (c + 1) * BLOCK)):
                if xs[i] == top:
                    return i
    return 0


@njit(cache=True, error_model="numpy")
def _copy_max(src: np.ndarray, dst: np.ndarray) -> float:
    """dst = src; returns max(src)."""
    top = -np.inf
    for i in range(src.shape[0]):
        dst[i] = src[i]
        top = fmax(top, src[i])
    return top


@njit(cache=True, error_model="numpy")
def _entropy(s_sum: float, t_sum: float, n: int) -> float:
    """H / ln n of Eq 15 from S = sum e and T = sum e (x - max): H = ln S - T / S."""
    if n <= 1:
        return 0.0
    h = (math.log(s_sum) - t_sum / s_sum) / math.log(n)
    return min(max(h, 0.0), 1.0)


@njit(cache=True, error_model="numpy")
def _block_log_posterior(
    obs: np.ndarray, e: int, lo: int, hi: int, episodes: tuple, o_terms: tuple, factor: float,  # type: ignore[type-arg]
    motion: tuple, executed: int, floor: float, uniform: bool, buf: np.ndarray, xs: np.ndarray,
) -> tuple[bool, float]:
    """Passes 1-2 for events q in [lo, hi) of episode ``e``: xs[q-1] = log pred_q + ll_q (or ll_q if
    ``uniform``); returns (any pred > 0, the block's max). ``buf`` is two rows of scratch.

    A block no prediction reaches (all 0: epsilon_m = 0 and no belief within the band) is skipped --
    no sensor model, no log -- and returns a max of -inf; ``xs`` is then not written for it.
    """
    rows, _sizes, virtual, belief, behaviors, sq_norms = episodes
    v = virtual[e]
    n = hi - lo
    pred, ll = buf[0, :n], buf[1, :n]
    x = xs[lo - 1 : hi - 1]
    any_pos = _predict(v, lo, hi, belief, behaviors, motion, executed, floor, pred)
    if not (any_pos or uniform):
        return False, -np.inf
    _sense(obs, rows[e], v, lo, hi, sq_norms, o_terms, factor, ll)
    if uniform:  # the relocalisation sweep: the prediction is uniform, the sensor model decides
        return any_pos, _copy_max(ll, x)
    return any_pos, log_add(pred, ll, x)


@njit(cache=True, error_model="numpy")
def _episode_serial(
    obs: np.ndarray, e: int, episodes: tuple, o_terms: tuple, factor: float, motion: tuple,  # type: ignore[type-arg]
    executed: int, mass: float, scratch: tuple,  # type: ignore[type-arg]
) -> tuple[float, int, float, bool, float]:
    """One episode, block by block: returns (normalised entropy, argmax, peak, relocalised, new mass).

    ``scratch``'s ``block_tops`` (>= the number of blocks) receives each block's max; -inf marks a
    skipped block.
    """
    _rows, sizes, virtual, belief, _behaviors, _sq = episodes
    buf, xs, block_tops = scratch
    _band, _stay, _kappa, epsilon = motion
    n, v = sizes[e], virtual[e]
    floor = epsilon * mass  # epsilon_m of Eq 13 over the belief's mass
    reloc = False
    top = -np.inf
    for _sweep in range(2):  # a second sweep only if no prediction was > 0 (relocalisation)
        any_pos = False
        for lo in range(1, n + 1, BLOCK):
            pos, t = _block_log_posterior(
                obs, e, lo, min(n + 1, lo + BLOCK), episodes, o_terms, factor, motion, executed, floor, reloc,
                buf, xs,
            )
            block_tops[(lo - 1) // BLOCK] = t
            any_pos = any_pos or pos
            top = fmax(top, t)
        if any_pos or reloc:
            break
        reloc = True
        top = -np.inf
    k = _first_argmax(xs, block_tops, top, n)
    # Pass 3: e_q = exp(x_q - max) straight into the belief (the old one is no longer read). It stays
    # unnormalised (max e = 1): the next prediction is linear in it and its log shifts by the constant
    # log S, which the max-shift cancels; the matcher divides by S when a belief is read.
    s_sum, t_sum = 0.0, 0.0
    for lo in range(0, n, BLOCK):
        hi = min(n, lo + BLOCK)
        if block_tops[lo // BLOCK] == -np.inf:  # a skipped block: every e_q is exactly 0
            belief[v + 1 + lo : v + 1 + hi] = 0.0
            continue
        s_b, t_b = exp_shifted(xs[lo:hi], top, belief[v + 1 + lo : v + 1 + hi])
        s_sum += s_b
        t_sum += t_b
    belief[v] = 0.0
    return _entropy(s_sum, t_sum, n), k, belief[v + 1 + k] / s_sum, reloc, s_sum


# Not cached: numba can segfault loading cached code that calls a parallel function, or a parallel
# function cached by two processes at once (numba issues 8578 and 4807, both open). The matcher calls
# parallel_episode_update from Python, and only when a user turns the prange path on.
@njit(parallel=True, error_model="numpy")
def _episode_parallel(
    obs: np.ndarray, e: int, episodes: tuple, o_terms: tuple, factor: float, motion: tuple,  # type: ignore[type-arg]
    executed: int, mass: float, xs: np.ndarray,
) -> tuple[float, int, float, bool, float]:
    """:func:`_episode_serial` with the blocks spread over the numba threads (each its own scratch)."""
    _rows, sizes, virtual, belief, _behaviors, _sq = episodes
    _band, _stay, _kappa, epsilon = motion
    n, v = sizes[e], virtual[e]
    nblocks = (n + BLOCK - 1) // BLOCK
    floor = epsilon * mass
    tops = np.full(nblocks, -np.inf)
    pos = np.zeros(nblocks, dtype=np.bool_)
    reloc = False
    for _sweep in range(2):
        for c in prange(nblocks):
            lo = 1 + c * BLOCK
            hi = min(n + 1, lo + BLOCK)
            p_c, t_c = _block_log_posterior(
                obs, e, lo, hi, episodes, o_terms, factor, motion, executed, floor, reloc, np.empty((2, hi - lo)),
                xs,
            )
            pos[c] = p_c
            tops[c] = t_c
        if reloc or np.any(pos):
            break
        reloc = True
    top = tops.max()
    k = _first_argmax(xs, tops, top, n)
    ssum = np.zeros(nblocks)
    tsum = np.zeros(nblocks)
    for c in prange(nblocks):
        lo = c * BLOCK
        hi = min(n, lo + BLOCK)
        if tops[c] == -np.inf:  # a skipped block: every e_q is exactly 0
            belief[v + 1 + lo : v + 1 + hi] = 0.0
            continue
        s_c, t_c = exp_shifted(xs[lo:hi], top, belief[v + 1 + lo : v + 1 + hi])
        ssum[c] = s_c
        tsum[c] = t_c
    s_sum = ssum.sum()
    t_sum = tsum.sum()
    belief[v] = 0.0
    return _entropy(s_sum, t_sum, n), k, belief[v + 1 + k] / s_sum, reloc, s_sum


def scratch_for(longest: int) -> Scratch:
    """The scratch :func:`limited_update` needs for episodes of up to ``longest`` events: float
    (2, min(longest, BLOCK)), float (longest,) and float (blocks,)."""
    b = min(longest, BLOCK)
    blocks = (longest + BLOCK - 1) // BLOCK
    return Scratch(np.empty((2, b)), np.empty(longest), np.empty(blocks))


@njit(cache=True)  # no reassociation: the same sum, in the same order, for both entry points
def _observation_terms(o: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, float]:
    """(w o, o . w o): the observation's part of the expanded sensor model; o_norm is not finite iff o is not."""
    wo = o * weights
    o_norm = 0.0
    for s in range(o.shape[0]):
        o_norm += o[s] * wo[s]
    return wo, o_norm


@njit(cache=True)
def _store(
    out_int: np.ndarray, out_float: np.ndarray, e: int, theta: float, h: float, k: int, peak: float, mass: float
) -> None:
    """Episode e's outputs: matched event (Eq 16), argmax, normalised entropy, peak and belief mass."""
    out_int[0, e] = k if h <= theta else -1
    out_int[1, e] = k
    out_float[0, e] = h
    out_float[1, e] = peak
    out_float[2, e] = mass


@njit(cache=True)
def limited_update(obs: np.ndarray, episodes: np.ndarray, o: np.ndarray, executed: int, args: tuple) -> int:  # type: ignore[type-arg]
    """One limited-mode update of the episodes ``episodes`` whose readings are rows of ``obs``.

    ``obs`` is C-contiguous (:func:`~episodic_air.episodic.layout.reading_groups` makes it so; the
    prefetch of :func:`_sense` reads it by flat index); ``o`` is the observation, ``executed`` the
    behavior b_tau, ``args`` the prepared :class:`KernelArgs` (:meth:`KernelArgs.packed`). Writes the
    new beliefs *unnormalised* (their max is 1; the outputs' mass, read before the update as the old
    belief's mass, is written after it) and per episode the matched event (Eq 16: the argmax if the
    normalised entropy is <= theta, else -1), the argmax, the normalised entropy and the peak
    (normalised) into :class:`Outputs`; returns the number of relocalisations (episodes whose
    prediction was all zero), or -1, touching no belief, if the observation is not finite. One thread;
    :func:`parallel_episode_update` is the ``prange`` path for one long episode.
    """
    layout, sensor, motion, theta, scratch, out = args
    weights, factor, cap = sensor
    events, values = out
    wo, o_norm = _observation_terms(o, weights)
    if not math.isfinite(o_norm):  # a NaN or inf reading: refuse before any belief is touched
        return -1
    o_terms = (wo, o_norm, o, weights, cap)
    relocs = 0
    for i in range(episodes.shape[0]):
        e = episodes[i]
        h, k, peak, reloc, mass = _episode_serial(obs, e, layout, o_terms, factor, motion, executed, values[2, e],
                                                  scratch)
        relocs += 1 if reloc else 0
        _store(events, values, e, theta, h, k, peak, mass)
    return relocs


@njit(error_model="numpy")  # not cached (see _episode_parallel); the prange loops are in it
def parallel_episode_update(obs: np.ndarray, e: int, o: np.ndarray, executed: int, args: tuple) -> int:  # type: ignore[type-arg]
    """:func:`limited_update` of the one episode ``e``, its blocks spread over the numba threads.

    Same arguments and outputs (of the scratch only ``xs`` is used: each block allocates its own);
    returns 1 if it relocalised, 0 if not, -1 (touching no belief) if the observation is not finite.
    """
    layout, sensor, motion, theta, scratch, out = args
    weights, factor, cap = sensor
    events, values = out
    wo, o_norm = _observation_terms(o, weights)
    if not math.isfinite(o_norm):
        return -1
    h, k, peak, reloc, mass = _episode_parallel(obs, e, layout, (wo, o_norm, o, weights, cap), factor, motion, executed,
                                                values[2, e], scratch[1])
    _store(events, values, e, theta, h, k, peak, mass)
    return 1 if reloc else 0


@njit(cache=True)
def utilities_backward(
    rewards: np.ndarray, behaviors: np.ndarray, pmf: np.ndarray, horizon: int, kappa: float
) -> np.ndarray:
    """U(e_i) of Eq 18 in one backward pass; ``pmf[d]`` is Poisson(d; d_bar) for d = 0..horizon
    (:meth:`~episodic_air.episodic.motion.MotionModel.pmf`), the weight relative to b_{i+1} (Eq 13)."""
    n = rewards.shape[0]
    u = np.zeros(n)
    for i in range(n - 1, -1, -1):
        hi = min(n, i + 1 + horizon)
        if i + 1 < hi:
            nxt = behaviors[i + 1]
            acc = 0.0
            for k in range(i + 1, hi):
                acc += pmf[k - i] * _behavior_weight(behaviors[k], nxt, kappa) * u[k]
            u[i] = rewards[i] + acc
        else:
            u[i] = rewards[i]
    return u
