import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from episodic_air.episodic.likelihood import SensorModel, robust_cap, robust_log_kernel, sigma_vector, similarity


def naive_loglik(obs: np.ndarray, o: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    out = np.zeros(obs.shape[0])
    for q in range(obs.shape[0]):
        out[q] = sum(-0.5 * ((obs[q, s] - o[s]) / sigma[s]) ** 2 for s in range(obs.shape[1]))
    return out


def test_sensor_model_matches_naive_sum(rng: np.random.Generator) -> None:
    obs = rng.uniform(0, 5, (40, 32))
    sigma = rng.uniform(0.2, 1.0, 32)
    o = rng.uniform(0, 5, 32)
    np.testing.assert_allclose(SensorModel(obs, sigma).log_likelihood(o), naive_loglik(obs, o, sigma), rtol=1e-11)


def test_sensor_model_mean_and_temperature(rng: np.random.Generator) -> None:
    obs = rng.uniform(0, 5, (10, 8))
    sigma = np.full(8, 0.5)
    o = obs[3] + 0.1
    got = SensorModel(obs, sigma, "mean", 0.1).log_likelihood(o)
    np.testing.assert_allclose(got, naive_loglik(obs, o, sigma) / 8 / 0.1, rtol=1e-11)


def test_robust_sensor_model_matches_a_naive_truncated_sum(rng: np.random.Generator) -> None:
    obs = rng.uniform(0, 5, (30, 16))
    sigma = rng.uniform(0.2, 1.0, 16)
    o = rng.uniform(0, 5, 16)
    w = 0.05
    floor = -math.log(0.95 / 0.05)  # hand-computed: ln(19) = 2.944
    assert robust_cap(w) == pytest.approx(2.9444389791664403)
    want = [sum(max(-0.5 * ((obs[q, s] - o[s]) / sigma[s]) ** 2, floor) for s in range(16)) / 16 / 0.1
            for q in range(30)]
    got = SensorModel(obs, sigma, "mean", 0.1, outlier=w).log_likelihood(o)
    np.testing.assert_allclose(got, want, rtol=1e-12)
    # the per-sensor form agrees, and w = 0 is the Gaussian's
    np.testing.assert_allclose(robust_log_kernel(obs, o, sigma, w).sum(axis=1) / 1.6, want, rtol=1e-12)
    np.testing.assert_allclose(SensorModel(obs, sigma, outlier=0.0).log_likelihood(o), naive_loglik(obs, o, sigma),
                               rtol=1e-11)


def test_one_wild_sensor_costs_at_most_the_cap(rng: np.random.Generator) -> None:
    """The robust model's point: one sensor read 100 m off moves log p(o | e) by at most ln((1 - w) / w),
    where the Gaussian's moves by the square of 100 / sigma."""
    obs = rng.uniform(0, 5, (20, 8))
    o = obs[4].copy()
    wild = o.copy()
    wild[3] += 100.0
    sigma = np.full(8, 0.5)
    robust = SensorModel(obs, sigma, outlier=0.1)
    drop = robust.log_likelihood(o) - robust.log_likelihood(wild)
    assert np.all(drop <= robust_cap(0.1) + 1e-12) and np.all(drop >= -robust_cap(0.1) - 1e-12)
    gauss = SensorModel(obs, sigma)
    assert (gauss.log_likelihood(o) - gauss.log_likelihood(wild))[4] > 1e4


def test_exact_match_is_zero_not_negative_rounding() -> None:
    obs = np.full((3, 32), 4.999)
    got = SensorModel(obs, np.full(32, 0.05)).log_likelihood(obs[0].copy())
    assert np.all(got <= 0.0)
    np.testing.assert_allclose(got, 0.0, atol=1e-9)


def test_similarity_closed_form() -> None:
    # Two sensors, sigma 1: log kernels -0.5 and -2 -> mean -1.25.
    assert math.isclose(similarity([0.0, 0.0], [1.0, 2.0], [1.0, 1.0]), math.exp(-1.25))
    assert similarity([1.0, 2.0], [1.0, 2.0], [1.0, 1.0]) == 1.0


@settings(max_examples=50, deadline=None)
@given(
    arrays(np.float64, 32, elements=st.floats(0, 5)),
    arrays(np.float64, (4, 32), elements=st.floats(0, 5)),
)
def test_similarity_in_unit_interval(a: np.ndarray, b: np.ndarray) -> None:
    s = similarity(a, b, sigma_vector((0.05,), 32))
    assert np.all((s >= 0.0) & (s <= 1.0))
