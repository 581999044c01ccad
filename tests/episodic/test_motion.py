"""The motion model (Eq 13-14): its banded form, its full matrix and its kernel arrays agree."""

import math

import numpy as np
import pytest
import scipy.stats

from episodic_air.config import MatchingConfig
from episodic_air.episodic.motion import MotionModel, duration_factor, log_gap, motion_model, survival_factor


def flat(belief: np.ndarray, behaviors: np.ndarray, pads: int) -> tuple[np.ndarray, ...]:
    """One episode in the matcher's flat layout: ``pads`` zeros, the virtual event, the events."""
    n = behaviors.shape[0]
    b = np.concatenate([np.zeros(pads), belief])
    beh = np.concatenate([np.full(pads + 1, -1, np.int32), behaviors])
    is_event = np.r_[np.zeros(pads + 1, bool), np.ones(n, bool)]
    return b, beh, np.array([0]), np.zeros(b.shape[0], np.int64), is_event


@pytest.mark.parametrize("stay", [0.0, 2.0])
@pytest.mark.parametrize("eps", [0.0, 0.01])
def test_band_as_wide_as_the_episode_is_the_full_matrix(rng: np.random.Generator, stay: float, eps: float) -> None:
    n = 9
    cfg = MatchingConfig(window=n, kappa_m=0.3, d_bar=1.7, epsilon_m=eps, stay_weight=stay)
    motion = MotionModel(cfg)
    behaviors = rng.integers(0, 3, n).astype(np.int32)
    belief = rng.uniform(0, 1, n + 1)
    b, beh, starts, episode_of, is_event = flat(belief, behaviors, n)
    banded = motion.predict_banded(b, beh, 1, starts, episode_of, is_event)[n + 1 :]
    full = (belief @ motion.matrix(behaviors, 1))[1:]
    np.testing.assert_allclose(banded, full, rtol=1e-12)


def test_matrix_entries_by_hand() -> None:
    cfg = MatchingConfig(kappa_m=0.25, d_bar=2.0, epsilon_m=0.0, stay_weight=1.5)
    t = MotionModel(cfg).matrix(np.array([4, 7], np.int32), executed=7)
    pois = scipy.stats.poisson.pmf
    # rows j = virtual 0, e_1, e_2; columns q; e_1 stores 4 (discounted), e_2 stores 7 (not)
    want = np.array([
        [0.0, 0.25 * pois(1, 2.0), pois(2, 2.0)],
        [0.0, 0.25 * 1.5 * pois(0, 2.0), pois(1, 2.0)],
        [0.0, 0.0, 1.5 * pois(0, 2.0)],
    ])
    np.testing.assert_allclose(t, want, rtol=1e-12)


def test_kernel_arrays_pad_the_band() -> None:
    motion = MotionModel(MatchingConfig(window=3, d_bar=1.0, kappa_m=0.4, epsilon_m=1e-3, stay_weight=2.0))
    band, stay, kappa, eps = motion.arrays(8)
    np.testing.assert_allclose(band[:4], scipy.stats.poisson.pmf(np.arange(4), 1.0), rtol=1e-12)
    assert band.shape == (9,) and np.all(band[4:] == 0.0)
    assert (stay, kappa, eps) == (2.0 * band[0], 0.4, 1e-3)
    with pytest.raises(ValueError, match="band_length"):
        motion.arrays(2)


def test_horizon_and_memo() -> None:
    motion = motion_model(MatchingConfig(d_bar=1.0))
    assert motion is motion_model(MatchingConfig(d_bar=1.0))
    assert motion.horizon(4) == 4 and motion.horizon(4, cap=2) == 2
    h = motion.horizon()
    pmf = scipy.stats.poisson.pmf(np.arange(1, 200), 1.0)
    assert pmf[h - 1] >= 1e-18 * pmf.max() > pmf[h]  # the last d that can still change a float64 sum
    assert motion_model(MatchingConfig(d_bar=3.0)).horizon() > h
    np.testing.assert_array_equal(motion.pmf_table(5), motion.pmf(np.arange(6)))


def tau_by_hand(d_ticks: float, elapsed: float, s: float, c: float) -> float:
    """The duration factor written out: a log-normal kernel on (elapsed + c) / (D + c)."""
    return math.exp(-((math.log(elapsed + c) - math.log(d_ticks + c)) ** 2) / (2 * s * s))


def survival_by_hand(gap: float, elapsed: float, s: float, c: float) -> float:
    """The survival stay written out: P(T > elapsed), ln(T + c) ~ N(ln(gap + c), s^2), by erfc."""
    z = (math.log(elapsed + c) - math.log(gap + c)) / s
    return 0.5 * math.erfc(z / math.sqrt(2.0))


@pytest.mark.parametrize("rule", ["lognormal", "survival"])
@pytest.mark.parametrize("stay", [0.0, 2.0])
def test_timed_matrix_entries_by_hand(stay: float, rule: str) -> None:
    s, c = 0.4, 5.0
    cfg = MatchingConfig(kappa_m=0.5, d_bar=1.0, epsilon_m=0.0, stay_weight=stay, duration_sigma=s,
                         duration_offset=c, duration_stay=rule)
    ticks = np.array([10, 30, 31])
    t = MotionModel(cfg).matrix(np.array([1, 1, 2], np.int32), executed=1, ticks=ticks, elapsed=20.0)
    pois = scipy.stats.poisson.pmf
    stamps = [0, 10, 30, 31]  # the virtual event 0 is at tick 0
    weight = [1.0, 1.0, 1.0, 0.5]
    for j in range(4):
        for q in range(1, 4):
            d = q - j
            if d < 0:
                assert t[j, q] == 0.0
                continue
            base = pois(d, 1.0) if d > 0 else stay * pois(0, 1.0)
            if d == 0 and rule == "survival":  # the gap to the next event; the last event's never runs out
                tau = survival_by_hand(stamps[q + 1] - stamps[q], 20.0, s, c) if q < 3 else 1.0
            else:
                tau = tau_by_hand(stamps[q] - stamps[j], 20.0, s, c)
            want = base * weight[q] * tau
            assert t[j, q] == pytest.approx(want, rel=1e-12, abs=1e-300), (j, q)
    assert np.all(t[:, 0] == 0.0)


def test_unknown_ticks_or_no_elapsed_is_eq13() -> None:
    cfg = MatchingConfig(epsilon_m=1e-3, stay_weight=1.0, duration_sigma=0.3)
    beh = np.array([0, 1, 0, 1], np.int32)
    plain = MotionModel(cfg.__class__(epsilon_m=1e-3, stay_weight=1.0)).matrix(beh, 1)
    motion = MotionModel(cfg)
    np.testing.assert_array_equal(motion.matrix(beh, 1), plain)
    np.testing.assert_array_equal(motion.matrix(beh, 1, ticks=np.full(4, -1), elapsed=12.0), plain)
    # one unknown tick: the moves into and out of that event keep Eq 13's weight
    t = motion.matrix(beh, 1, ticks=np.array([3, -1, 9, 20]), elapsed=12.0)
    np.testing.assert_array_equal(t[:, 2], plain[:, 2])
    np.testing.assert_array_equal(t[2, 3:], plain[2, 3:])
    assert t[1, 3] < plain[1, 3]


@pytest.mark.parametrize("rule", ["lognormal", "survival"])
@pytest.mark.parametrize("stay", [0.0, 2.0])
def test_timed_band_as_wide_as_the_episode_is_the_timed_matrix(rng: np.random.Generator, stay: float,
                                                              rule: str) -> None:
    n = 9
    cfg = MatchingConfig(window=n, kappa_m=0.3, d_bar=1.7, epsilon_m=0.01, stay_weight=stay, duration_sigma=0.5,
                         duration_offset=3.0, duration_floor=0.02, duration_stay=rule)
    motion = MotionModel(cfg)
    behaviors = rng.integers(0, 3, n).astype(np.int32)
    ticks = np.cumsum(rng.integers(0, 15, n))
    ticks[4] = -1
    belief = rng.uniform(0, 1, n + 1)
    b, beh, starts, episode_of, is_event = flat(belief, behaviors, n)
    flat_ticks = np.concatenate([np.zeros(n + 1), np.where(ticks >= 0, ticks, np.nan)])
    last = np.zeros(flat_ticks.shape[0], bool)
    last[-1] = True
    factor = motion.durations(motion.log_durations(flat_ticks, n + 1, last), 17.0)
    banded = motion.predict_banded(b, beh, 1, starts, episode_of, is_event, factor)[n + 1 :]
    full = (belief @ motion.matrix(behaviors, 1, ticks, 17.0))[1:]
    np.testing.assert_allclose(banded, full, rtol=1e-12)


def test_duration_factor_prefers_the_move_whose_stored_gap_matches() -> None:
    """After a short silence the belief stays; after the stored gap it advances; after two gaps it skips."""
    cfg = MatchingConfig(window=5, d_bar=1.0, epsilon_m=0.0, stay_weight=1.0, duration_sigma=0.35)
    ticks = np.array([20, 40, 60, 80, 100])
    motion = MotionModel(cfg)
    beh = np.zeros(5, np.int32)
    at_e2 = np.zeros(6)
    at_e2[2] = 1.0
    for elapsed, want in ((2.0, 2), (20.0, 3), (40.0, 4)):
        pred = at_e2 @ motion.matrix(beh, 0, ticks, elapsed)
        assert int(np.argmax(pred)) == want, elapsed


@pytest.mark.parametrize("rule, want", [("survival", 2), ("lognormal", 3)])
def test_a_spurious_event_half_way_along_a_long_gap(rule: str, want: int) -> None:
    """Half-way to the next stored event the survival stay keeps the belief; a stay of duration 0 does not."""
    cfg = MatchingConfig(window=5, d_bar=1.0, epsilon_m=0.0, stay_weight=1.0, duration_sigma=0.35,
                         duration_floor=0.005, duration_stay=rule)
    ticks = np.array([20, 80, 140, 200])  # doors 60 ticks apart
    at_e2 = np.zeros(5)
    at_e2[2] = 1.0
    pred = at_e2 @ MotionModel(cfg).matrix(np.zeros(4, np.int32), 0, ticks, elapsed=30.0)
    assert int(np.argmax(pred)) == want


def test_survival_stay_odds_on_a_clock() -> None:
    """Events every 5 ticks, 5 ticks since the last: stay : advance is 1 : 2 (survival at the median),
    against exp(-(ln 2)^2 / (2 s^2)) : 1 for a stay of duration 0."""
    s = 0.35
    ticks = np.arange(5, 30, 5)
    at_e2 = np.zeros(6)
    at_e2[2] = 1.0
    for rule, odds in (("survival", 0.5), ("lognormal", math.exp(-math.log(2.0) ** 2 / (2 * s * s)))):
        cfg = MatchingConfig(window=5, d_bar=1.0, epsilon_m=0.0, stay_weight=1.0, duration_sigma=s,
                             duration_stay=rule)
        pred = at_e2 @ MotionModel(cfg).matrix(np.zeros(5, np.int32), 0, ticks, elapsed=5.0)
        assert pred[2] / pred[3] == pytest.approx(odds, rel=1e-12), rule  # f_p(0) = f_p(1) at d_bar = 1


def test_duration_floor_mixes_in_an_outlier_term() -> None:
    log_dur = np.log(np.array([[0.0, 20.0, np.nan]]) + 5.0)
    got = duration_factor(log_dur, 20.0, 0.4, 5.0, floor=0.1)
    want = [0.1 + 0.9 * tau_by_hand(d, 20.0, 0.4, 5.0) for d in (0.0, 20.0)]
    np.testing.assert_allclose(got[0, :2], want, rtol=1e-12)
    assert got[0, 2] == 1.0 and got[0, 1] == pytest.approx(1.0)  # unknown: 1; a perfect fit: 1 with any floor
    assert np.all(duration_factor(log_dur, 5000.0, 0.4, 5.0, floor=0.1)[0, :2] >= 0.1)  # never below the floor


def test_elapsed_factor_weighs_each_target_by_its_own_tick() -> None:
    s, c, rho = 0.3, 5.0, 0.02
    cfg = MatchingConfig(epsilon_m=0.0, stay_weight=2.0, elapsed_sigma=s, elapsed_floor=rho, duration_offset=c)
    beh = np.zeros(3, np.int32)
    ticks = np.array([10, 50, 90])
    plain = MotionModel(MatchingConfig(epsilon_m=0.0, stay_weight=2.0)).matrix(beh, 0)
    got = MotionModel(cfg).matrix(beh, 0, ticks, elapsed=30.0, episode_tick=55.0)  # no duration factor: s = 0
    for q, tq in enumerate(ticks, start=1):
        want = plain[:, q] * (rho + (1 - rho) * tau_by_hand(tq, 55.0, s, c))
        np.testing.assert_allclose(got[:, q], want, rtol=1e-12)
    assert int(np.argmax(got[0])) == 2  # from the start, T = 55 points at the event stored at tick 50


def test_survival_factor_invariants() -> None:
    """In [rho, 1]; 1/2 (of the non-floor part) exactly at the stored gap; non-increasing in Delta; 1 if unknown."""
    gaps = np.array([0.0, 7.0, 40.0, np.nan])
    log_g = log_gap(gaps, 5.0)
    prev = np.full(4, np.inf)
    for elapsed in np.linspace(0.0, 200.0, 81):
        got = survival_factor(log_g, float(elapsed), 0.35, 5.0, floor=0.05)
        assert np.all((got >= 0.05) & (got <= 1.0)) and got[3] == 1.0
        assert np.all(got[:3] <= prev[:3] + 1e-15)
        prev = got
    at_gap = survival_factor(log_g[:3], 40.0, 0.35, 5.0)
    assert at_gap[2] == pytest.approx(0.5, abs=1e-15)
    assert at_gap[0] < at_gap[1] < 0.5  # a shorter stored gap has run out more by Delta = 40
