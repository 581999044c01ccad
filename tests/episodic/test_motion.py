"""The motion model (Eq 13-14): its banded form, its full matrix and its kernel arrays agree."""

import numpy as np
import pytest
import scipy.stats

from episodic_air.config import MatchingConfig
from episodic_air.episodic.motion import MotionModel, motion_model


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
