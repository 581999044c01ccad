"""Event matching speed: the limited update against its floor, hmmlearn and the full mode.

* ``matching_k5_n200_us``: one ``EventMatcher.update`` (limited, numba) over K = 5 recalled
  episodes of 200 events, m = 32, the episodes living in one ``EpisodicMemory``;
  ``matching_k5_over_pass``: the same update over one ``obs.sum()`` pass over the same 1000 x 32
  readings, the two called alternately (so that both see the same load; medians of each);
* ``matching_k5_robust_over_gaussian``: the same K = 5 x 200 update with the default's robust sensor
  model (``likelihood.outlier`` = 0.18: a truncated sum per event, no gemv) over the Gaussian's, the
  two called alternately (a figure, not a target);
* ``speedup_vs_hmmlearn_n1000``: hmmlearn's ``_hmmc.forward_scaling`` on a dense 1000-state chain,
  per time step (T = 50 steps in one call, divided by T), over our limited update of one
  1000-event episode, the two timed in alternating blocks; the emission probabilities are given to hmmlearn
  for free (we compute ours);
* ``slope_limited_1e3_1e6``: log-log slope of the limited update, one episode of 10^3..10^6 events,
  m = 32; ``floor_ratio_1e6``: its time at 10^6 over ``obs.sum()`` of the same (10^6, 32) readings,
  the two called alternately 20 times (so that both see the same load; medians of each)
  (the default one-thread kernel; ``limited_1e6_parallel_ms`` is the prange path, beside). The floor
  is one pass over the readings as the user gives them (the memory's float64 array), and the kernel
  reads that same array, no copy of it in another dtype; it prefetches the readings ahead of its loop
  where ``obs.sum()`` does not, so the ratio can come out under 1. These use
  epsilon_m = 1e-3, so every event has a prediction (dense); ``limited_1e6_sparse_ms`` is the same
  10^6-event update with epsilon_m = 0 (the default config) and the belief near the start, where the
  kernel skips the blocks no prediction reaches;
* ``slope_full``: the full mode (the O(n^2) baseline), 100..2000 events;
* ``peer_*``: the issue's comparison, one table from this run: hmmlearn's dense forward step, the
  full mode in numpy, our numpy banded reference and our numba kernel at n = 200, 1,000, 10,000.

All figures are medians, measured in this one process.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from episodic_air.config import LikelihoodConfig, MatchingConfig
from episodic_air.episodic.matching import Chain, EventMatcher
from episodic_air.memory import Episode, EpisodicMemory

__all__ = ["run", "median_time", "readings"]

M = 32


def median_time(fn: Callable[[], object], repeats: int, warmup: int = 3) -> float:
    for _ in range(warmup):
        fn()
    ts = np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts[i] = time.perf_counter() - t0
    return float(np.median(ts))


def readings(n: int, rng: np.random.Generator, m: int = M) -> np.ndarray:
    """Corridor-like sonar readings with look-alike doors (vectorised ``tests/episodic/synthetic``)."""
    i = np.arange(n)[:, None]
    obs = np.ones((n, m))
    q = m // 8
    obs[:, :q] = np.where(i % 7 == 3, 3.0, 1.0)
    obs[:, q : 2 * q] = np.maximum(5.0 - 0.02 * (i % 250), 0.3)
    obs[:, 2 * q : 3 * q] = np.where(i % 11 == 5, 3.0, 1.0)
    obs[:, : m // 2] += rng.normal(0.0, 0.05, (n, m // 2))
    obs[:, m // 2 :] = 0.0  # bumpers
    return np.clip(obs, 0.0, 5.0)


def memory_chains(sizes: list[int], rng: np.random.Generator) -> tuple[EpisodicMemory, list[Chain]]:
    mem = EpisodicMemory(M)
    for n in sizes:
        obs = readings(n, rng)
        beh = (np.arange(n) // 9 % 3).astype(np.int32)
        mem.append_episode(Episode(observations=obs, behaviors=beh, rewards=np.zeros(n), goal=obs[-1]))
    chains = []
    for p in range(len(mem) - 1, -1, -1):
        sl = mem.episode_slice(p)
        chains.append(Chain(int(mem.episode_ids[p]), mem.observations[sl], mem.behaviors[sl]))
    return mem, chains


class _Drive:
    """Observations of a second run along the first episode, fed to the matcher one per call."""

    def __init__(self, matcher: EventMatcher, obs: np.ndarray, behaviors: np.ndarray, rng: np.random.Generator):
        k = min(obs.shape[0], 400)
        self.obs = obs[:k] + rng.normal(0.0, 0.05, (k, obs.shape[1]))
        self.beh = [int(b) for b in behaviors[:k]]
        self.matcher = matcher
        self.t = 0

    def __call__(self) -> object:
        t = self.t % self.obs.shape[0]
        self.t += 1
        return self.matcher.update(self.obs[t], self.beh[t])


def _drive(
    sizes: list[int], mode: str, rng: np.random.Generator, parallel_min: int | None = None, backend: str = "numba",
    epsilon_m: float = 1e-3,
) -> tuple[_Drive, np.ndarray]:
    """A matcher tracking episodes of ``sizes`` (one memory), and the first episode's readings.

    epsilon_m = 1e-3 (the paper's floor) gives every event a prediction: the dense, worst case.
    """
    _, chains = memory_chains(sizes, rng)
    cfg = MatchingConfig(transitions=mode, epsilon_m=epsilon_m)  # type: ignore[arg-type]
    mt = EventMatcher(cfg, np.full(M, 0.5), backend=backend)  # type: ignore[arg-type]
    if parallel_min is not None:
        mt.parallel_min_events = parallel_min
    mt.track(chains)
    return _Drive(mt, chains[0].observations, chains[0].behaviors, rng), chains[0].observations


def _update_time(
    sizes: list[int], mode: str, rng: np.random.Generator, repeats: int, parallel_min: int | None = None,
    backend: str = "numba", epsilon_m: float = 1e-3,
) -> float:
    return median_time(_drive(sizes, mode, rng, parallel_min, backend, epsilon_m)[0], repeats)


def _interleaved(a: Callable[[], object], b: Callable[[], object], repeats: int) -> tuple[float, float]:
    """Median times of ``a`` and ``b`` called alternately, so that both see the same machine load."""
    a(), b()
    ta, tb = np.empty(repeats), np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        a()
        t1 = time.perf_counter()
        b()
        ta[i], tb[i] = t1 - t0, time.perf_counter() - t1
    return float(np.median(ta)), float(np.median(tb))


def _alternating_blocks(
    a: Callable[[], object], b: Callable[[], object], rounds: int, a_calls: int, b_calls: int
) -> tuple[float, float]:
    """Per-call median times of ``a`` and ``b`` timed in alternating blocks (``a_calls`` calls of ``a``,
    then ``b_calls`` of ``b``, ``rounds`` times): both see the same load, and neither runs on the cache
    the other has just evicted (what alternating single calls would do to a 20 us update after a
    100 ms dense forward pass)."""
    a(), b()
    ta, tb = np.empty(rounds), np.empty(rounds)
    for i in range(rounds):
        t0 = time.perf_counter()
        for _ in range(a_calls):
            a()
        t1 = time.perf_counter()
        for _ in range(b_calls):
            b()
        ta[i], tb[i] = (t1 - t0) / a_calls, (time.perf_counter() - t1) / b_calls
    return float(np.median(ta)), float(np.median(tb))


def _update_and_floor(n: int, rng: np.random.Generator) -> tuple[float, float]:
    """(limited update of one n-event episode, ``obs.sum()`` over its readings), timed alternately."""
    drive, obs = _drive([n], "limited", rng)
    return _interleaved(drive, lambda: obs.sum(), 20)


def _k5_and_pass(rng: np.random.Generator, repeats: int = 5000) -> tuple[float, float]:
    """(the K = 5 x 200 update, ``obs.sum()`` over the same 1000 x 32 readings), timed alternately."""
    mem, chains = memory_chains([200] * 5, rng)
    cfg = MatchingConfig(transitions="limited", epsilon_m=1e-3)
    mt = EventMatcher(cfg, np.full(M, 0.5))
    mt.track(chains)
    drive = _Drive(mt, chains[0].observations, chains[0].behaviors, rng)
    readings = mem.observations
    for _ in range(3):
        drive()
    return _interleaved(drive, lambda: readings.sum(), repeats)


def _robust_and_gaussian(rng: np.random.Generator, repeats: int = 3000) -> tuple[float, float]:
    """(the K = 5 x 200 update with the default's robust sensor model, the same with the Gaussian), timed
    alternately: the truncation has no quadratic form to expand, so it is a pass of its own."""
    _, chains = memory_chains([200] * 5, rng)
    cfg = MatchingConfig(transitions="limited", epsilon_m=1e-3)
    drives = []
    for outlier in (0.18, 0.0):
        mt = EventMatcher(cfg, np.full(M, 0.5), sensor=LikelihoodConfig(aggregation="mean", temperature=0.1,
                                                                          outlier=outlier))
        mt.track(chains)
        drives.append(_Drive(mt, chains[0].observations, chains[0].behaviors, np.random.default_rng(1)))
        for _ in range(3):
            drives[-1]()
    return _interleaved(drives[0], drives[1], repeats)


def _slope(sizes: list[int], times: list[float]) -> float:
    return float(np.polyfit(np.log(sizes), np.log(times), 1)[0])


def _hmmlearn_forward(n: int, rng: np.random.Generator, steps: int = 50) -> Callable[[], object]:
    """hmmlearn's dense forward pass of ``steps`` steps over an n-state chain (one call)."""
    from hmmlearn import _hmmc

    trans = rng.uniform(0.0, 1.0, (n, n))
    trans /= trans.sum(axis=1, keepdims=True)
    start = np.full(n, 1.0 / n)
    frames = rng.uniform(0.01, 1.0, (steps, n))
    return lambda: _hmmc.forward_scaling(start, trans, frames)


def _hmmlearn_step(n: int, rng: np.random.Generator, steps: int = 50, repeats: int = 20) -> float:
    return median_time(_hmmlearn_forward(n, rng, steps), repeats, warmup=1) / steps


def _hmmlearn_and_ours(n: int, rng: np.random.Generator, steps: int = 50, rounds: int = 20) -> tuple[float, float]:
    """(hmmlearn per step, our limited update of one n-event episode), in alternating blocks."""
    hmm = _hmmlearn_forward(n, rng, steps)
    ours = _drive([n], "limited", rng)[0]
    for _ in range(3):
        ours()
    t_hmm, t_ours = _alternating_blocks(hmm, ours, rounds, 1, 150)
    return t_hmm / steps, t_ours


PEER_SIZES = (200, 1_000, 10_000)


def _peers(rng: np.random.Generator) -> dict[str, float]:
    """One update of one n-event episode by each method, side by side (the issue's table), in us."""
    def hmm(n: int) -> float:
        return _hmmlearn_step(n, rng, 50 if n <= 1_000 else 3, 20 if n <= 1_000 else 3)

    def full(n: int) -> float | None:  # 10^4 would build an 800 MB matrix per update
        return _update_time([n], "full", rng, max(5, 20_000 // n), backend="numpy") if n <= 1_000 else None

    def banded_numpy(n: int) -> float:
        return _update_time([n], "limited", rng, max(20, 200_000 // n), backend="numpy")

    def banded_numba(n: int) -> float:
        return _update_time([n], "limited", rng, max(20, 2_000_000 // n))

    methods: list[tuple[str, str, Callable[[int], float | None]]] = [
        ("hmmlearn", "hmmlearn forward_scaling (dense, C++)", hmm),
        ("numpy_full", "numpy, transition matrix rebuilt (full)", full),
        ("numpy_banded", "banded, numpy (our reference backend)", banded_numpy),
        ("numba_banded", "banded, numba (ours)", banded_numba),
    ]
    out: dict[str, float] = {}
    print(f"\none update of one n-event episode, m = {M}, us (-: not run, O(n^2) memory per update)")
    print(f"{'method':42s}" + "".join(f"{f'n={n:,}':>14s}" for n in PEER_SIZES) + f"{'slope':>8s}")
    for key, label, timer in methods:
        times = [timer(n) for n in PEER_SIZES]
        done = [(n, t) for n, t in zip(PEER_SIZES, times, strict=True) if t is not None]
        for n, t in done:
            out[f"peer_{key}_n{n}_us"] = t * 1e6
        slope = _slope([n for n, _ in done], [t for _, t in done])
        cells = "".join(f"{'-' if t is None else f'{t * 1e6:,.1f}':>14s}" for t in times)
        print(f"{label:42s}{cells}{slope:8.2f}")
    return out


def run() -> dict[str, float]:
    rng = np.random.default_rng(0)
    out: dict[str, float] = {}
    k5, one_pass = _k5_and_pass(rng)
    out["matching_k5_n200_us"] = k5 * 1e6
    out["readings_pass_k5_n200_us"] = one_pass * 1e6
    out["matching_k5_over_pass"] = k5 / one_pass
    print(f"limited update, K=5 x n=200, m={M}: {k5 * 1e6:.1f} us; one obs.sum() over the same readings "
          f"{one_pass * 1e6:.2f} us: ratio {k5 / one_pass:.1f}")

    robust, gauss = _robust_and_gaussian(rng)
    out["matching_k5_robust_us"] = robust * 1e6
    out["matching_k5_robust_over_gaussian"] = robust / gauss
    print(f"the same with the default's robust sensor model (likelihood.outlier = 0.18): {robust * 1e6:.1f} us, "
          f"the Gaussian {gauss * 1e6:.1f} us: ratio {robust / gauss:.2f}")

    hmm, ours = _hmmlearn_and_ours(1000, rng)
    out["hmmlearn_step_n1000_us"] = hmm * 1e6
    out["limited_n1000_us"] = ours * 1e6
    out["speedup_vs_hmmlearn_n1000"] = hmm / ours
    print(f"n=1000: hmmlearn forward step {hmm * 1e6:.1f} us, ours {ours * 1e6:.1f} us: {hmm / ours:.0f}x")

    sizes = [1_000, 10_000, 100_000]
    times = []
    for n in sizes:
        times.append(_update_time([n], "limited", rng, max(10, min(2000, 20_000_000 // (n * 10)))))
        print(f"limited n={n:>9,}: {times[-1] * 1e3:9.3f} ms")
    # 10^6: the update and one pass over its readings (the floor), timed alternately in the same loop.
    t_update, floor = _update_and_floor(1_000_000, rng)
    sizes.append(1_000_000)
    times.append(t_update)
    print(f"limited n=1,000,000: {t_update * 1e3:9.3f} ms")
    out["limited_1e6_parallel_ms"] = _update_time([sizes[-1]], "limited", rng, 10, parallel_min=50_000) * 1e3
    print(f"limited n=1,000,000 on all numba threads: {out['limited_1e6_parallel_ms']:.3f} ms")
    # epsilon_m = 0 (our default): a belief that started on the virtual event reaches only the first
    # blocks, and the kernel skips every block no prediction reaches (no sensor model, no log, no exp).
    out["limited_1e6_sparse_ms"] = _update_time([sizes[-1]], "limited", rng, 20, epsilon_m=0.0) * 1e3
    print(f"limited n=1,000,000, epsilon_m = 0, belief on the first blocks: {out['limited_1e6_sparse_ms']:.3f} ms")
    out["slope_limited_1e3_1e6"] = _slope(sizes, times)
    out["limited_1e6_ms"] = times[-1] * 1e3
    out["obs_sum_1e6_ms"] = floor * 1e3
    out["floor_ratio_1e6"] = times[-1] / floor
    print(f"slope {out['slope_limited_1e3_1e6']:.3f}; 1e6: {times[-1] * 1e3:.2f} ms vs obs.sum() {floor * 1e3:.2f} ms")

    out.update(_peers(rng))

    fsizes = [100, 200, 500, 1000, 2000]
    ftimes = [_update_time([n], "full", rng, max(5, 20_000 // n)) for n in fsizes]
    out["slope_full"] = _slope(fsizes, ftimes)
    out["full_n2000_ms"] = ftimes[-1] * 1e3
    print(f"full mode slope {out['slope_full']:.3f} (n=2000: {ftimes[-1] * 1e3:.1f} ms)")
    return out


if __name__ == "__main__":
    print(run())
